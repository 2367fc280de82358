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


def test_a_limit_caps_the_threads_but_the_work_still_decides_below_it():
    """A sweep member gets at most cores / workers threads (``limit_threads``), and still one for a
    few hundred beads: given the limit as its count, a member of a one-worker sweep ran two OpenMP
    threads over 660 beads and collapsed beside any other busy process."""
    top = numba.config.NUMBA_NUM_THREADS
    try:
        _numba.limit_threads(2)
        assert _numba.threads_for(660) == 1
        assert _numba.threads_for(10 ** 9) == min(2, top)
        _numba.limit_threads(1)
        assert _numba.threads_for(10 ** 9) == 1
        _numba.request_threads(4)                      # asked for: still within the limit
        assert _numba.threads_for(660) == 1
    finally:
        _numba.limit_threads(None)
        _numba.request_threads(None)
    assert _numba.threads_for(10 ** 9) == top


def test_a_sweep_member_of_few_beads_runs_on_one_thread(tmp_path):
    """run_member (the Dask task) with the limit of a one-worker sweep on two cores: its DEM loops
    run on one thread for 50 beads."""
    import json
    from dumpflow.case.loading import load_case
    from dumpflow.sweeps.member import run_member
    table = load_case("settle-slab", ["particles.count=50", "time.end=0.001", "settle.enabled=false"]).model_dump(
        mode="json", exclude_none=True)
    try:
        record = run_member("m", table, "test", str(tmp_path / "m"), 2)
        assert record["status"] == "completed", record["message"]
        assert numba.get_num_threads() == 1
        assert json.loads((tmp_path / "m" / "summary.json").read_text())["n_particles"] == 50
    finally:
        _numba.limit_threads(None)


def test_a_fluid_step_sets_the_threads_for_its_cells():
    """The fluid's loops run at the threads its cells call for (sloshing's 10,800 cells: one),
    whatever the last parallel loop of the process took."""
    from dumpflow.case import build_model, load_case
    m = build_model(load_case("sloshing", ["time.end=0.01"]))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    m.step()
    assert numba.get_num_threads() == _numba.threads_for(m.grid.n_cells) == 1


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="one thread only on this machine")
def test_the_fluid_is_the_same_to_the_bit_on_one_thread_and_two():
    """The fluid's parallel loops (the momentum predictor, k-epsilon's transport) split their
    cells between threads; each cell writes only itself, so two threads give the flow of one to the
    bit: a 3D dam break with k-epsilon, 12 steps."""
    import numpy as np
    from dumpflow.case import build_model, load_case
    over = ["dimension=3", "dam_break.tank_depth=0.04", "dam_break.tank_length=0.4", "fluid.grid.cell_size=0.01",
            "fluid.turbulence.type=k-epsilon"]
    states = []
    for n in (1, 2):
        try:
            _numba.request_threads(n)
            m = build_model(load_case("dam-break", over))
            for _ in range(12):
                m.step()
            assert numba.get_num_threads() == n
            s = m.state
            states.append([a.copy() for a in (*s.vel, s.F, s.k, s.eps, m.problem.p)])
        finally:
            _numba.request_threads(None)
    for a, b in zip(*states):
        assert np.array_equal(a, b)
    assert np.abs(states[0][0]).max() > 0.01        # the water moved
