"""The background file queue (``output.background``): order, errors, bounded memory, and a run's
files all on disk when it ends."""
import threading
import time

import numpy as np
import pytest

from dumpflow.output.background import FileQueue, Now
from dumpflow.output.checkpoint import save, unpack


def test_jobs_run_in_the_order_they_were_handed_over():
    q, seen = FileQueue(), []
    for i in range(50):
        q.submit(lambda i=i: (time.sleep(0.001 * (i % 3)), seen.append(i)))
    q.drain()
    assert seen == list(range(50))
    q.close()


def test_an_error_is_raised_at_the_next_submit_and_the_later_files_are_still_written():
    q, seen = FileQueue(), []

    def full_disk():
        raise OSError(28, "No space left on device")
    gate0 = threading.Event()
    q.submit(gate0.wait)
    q.submit(full_disk)
    q.submit(seen.append, 1)
    gate0.set()
    time.sleep(0.2)
    with pytest.raises(OSError, match="No space"):
        q.submit(seen.append, 2)
    q.drain()
    assert seen == [1]
    gate = threading.Event()
    q.submit(gate.wait)               # held: the failure comes after both are handed over
    q.submit(full_disk)
    q.submit(seen.append, 3)
    gate.set()
    with pytest.raises(OSError, match="No space"):
        q.drain()
    assert seen == [1, 3]            # the job after the failed one ran all the same
    q.close()


def test_at_most_max_pending_jobs_wait():
    q = FileQueue(max_pending=2)
    gate = threading.Event()
    q.submit(gate.wait)
    q.submit(lambda: None)
    t = threading.Timer(0.3, gate.set)
    t.start()
    t0 = time.perf_counter()
    q.submit(lambda: None)            # two are waiting: this one waits for the first
    assert time.perf_counter() - t0 > 0.25
    q.close()


def test_a_checkpoint_handed_over_keeps_the_state_of_its_instant(tmp_path):
    """The arrays are copied when the checkpoint is taken: the model's next step, which changes
    them in place, must not reach the file."""
    q = FileQueue()
    gate = threading.Event()
    q.submit(gate.wait)               # the queue is busy: the checkpoint is written later
    a = np.arange(6.0)
    save(tmp_path, {"x": a}, {"name": "c"}, "0", 1.0, 3, queue=q)
    a[:] = -1.0
    gate.set()
    q.close()
    manifest, arrays, intact = unpack(tmp_path / "checkpoint.npz")
    assert intact and manifest["time_s"] == 1.0
    assert np.array_equal(next(iter(arrays.values())), np.arange(6.0))


def test_now_runs_at_once():
    seen = []
    Now().submit(seen.append, 1)
    assert seen == [1]


def test_a_file_that_fails_in_the_background_fails_the_run_with_its_reason(tmp_path, monkeypatch):
    import json

    import dumpflow
    import dumpflow.output.paraview as pv
    from dumpflow.errors import DumpflowError
    calls = []
    real = pv.write_vtr

    def failing(*args):
        calls.append(1)
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return real(*args)
    monkeypatch.setattr(pv, "write_vtr", failing)
    out = tmp_path / "full"
    with pytest.raises(DumpflowError, match="No space left on device"):
        dumpflow.run("dam-break", out, ["time.end=0.1", "output.paraview_interval=0.01", "output.figures=false"])
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "failed" and "No space" in s["message"]
    # the frames before the failure are on disk and named by the series' index
    assert (out / "paraview" / "fields_00001.vtr").exists()
    assert "fields_00001.vtr" in (out / "paraview" / "fields.pvd").read_text()
