"""Threads by the work: a few hundred beads run on one thread (a parallel loop over them lost
3.7x beside one busy process), --threads N asks for N."""
import numba
import pytest

from dumpflow import _numba


def test_thread_count_follows_the_work_unless_asked():
    top = numba.config.NUMBA_NUM_THREADS
    assert _numba.threads_for(700) == 1
    assert _numba.threads_for(10 ** 9) == top
    try:
        _numba.request_threads(2)
        assert _numba.threads_for(700) == min(2, top)
    finally:
        _numba.request_threads(None)
    with pytest.raises(Exception, match="at least 1"):
        _numba.request_threads(0)


def test_a_dem_step_sets_the_threads_for_its_particles():
    from dumpflow.case import build_model, load_case
    m = build_model(load_case("settle-slab", ["particles.count=50"]))
    m.step(1)
    assert numba.get_num_threads() == 1
