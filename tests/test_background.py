"""Work done beside the model: the markers' step in a thread, the figures in a second process."""
import os

import numpy as np
import pytest

from dumpflow.case import load_case
from dumpflow.case.build import build_fluid
from dumpflow.diagnostics.markers import Markers
from dumpflow.plotting.worker import FigureJobs


def _stirred(seed):
    """The sloshing tank's water with a random velocity, and a model that holds it."""
    fluid = build_fluid(load_case("sloshing"))
    rng = np.random.default_rng(seed)
    for v in fluid.state.vel:
        v[:] = rng.normal(0.0, 0.2, v.shape)
    return fluid, type("M", (), {"fluid": fluid})()


def test_markers_step_in_the_background_on_the_velocity_of_their_step():
    fluid, model = _stirred(3)
    background, here = Markers(fluid, 2000), Markers(fluid, 2000)
    assert np.array_equal(background.pos, here.pos)
    original = tuple(v.copy() for v in fluid.state.vel)
    background(model, 0.01)                       # started, not waited for
    for v in fluid.state.vel:                     # the next step changes the velocity in place
        v *= -3.0
    for v, o in zip(fluid.state.vel, original):
        v[:] = o
    here.advect(fluid, 0.01)                      # the same step, in this thread, on the step's velocity
    assert np.array_equal(background.pos, here.pos) and not np.array_equal(here.pos, Markers(fluid, 2000).pos)
    state = background.checkpoint_state()         # a checkpoint stores finished positions
    assert state["_pending"] is None and np.array_equal(state["_pos"], here.pos)


def test_positions_taken_later_are_those_after_the_running_step_and_before_the_next():
    """A ParaView frame hands the markers' positions to a file written in the background: the
    copy is made in the markers' thread after their running step and before the next one."""
    fluid, model = _stirred(4)
    background, here = Markers(fluid, 5000), Markers(fluid, 5000)
    background(model, 0.01)
    later = background.positions_later()
    background(model, 0.01)                       # the next step, queued behind the copy
    here.advect(fluid, 0.01)
    first = later.result()
    assert np.array_equal(first, here.pos)
    here.advect(fluid, 0.01)
    assert np.array_equal(background.pos, here.pos) and not np.array_equal(first, here.pos)
    assert np.array_equal(background.positions_later().result(), here.pos)     # none running: now


def test_marker_steps_wait_behind_a_busy_thread_up_to_max_lag_each_on_its_own_velocity():
    """The model hands over up to ``MAX_LAG`` steps without waiting; each is carried out, in order,
    on the velocity of its own step."""
    import threading

    from dumpflow.diagnostics import markers

    fluid, model = _stirred(5)
    background, here = Markers(fluid, 3000), Markers(fluid, 3000)
    gate = threading.Event()
    markers._worker().submit(gate.wait, 10.0)     # the markers' thread is busy
    velocities = []
    for _ in range(markers.MAX_LAG):
        for v in fluid.state.vel:                 # each step its own velocity
            v *= -0.9
        velocities.append(tuple(v.copy() for v in fluid.state.vel))
        background(model, 0.01)                   # handed over, not waited for
    assert len(background._pending) == markers.MAX_LAG and not any(j.done() for j in background._pending)
    gate.set()
    for vel in velocities:
        for v, w in zip(fluid.state.vel, vel):
            v[:] = w
        here.advect(fluid, 0.01)
    assert np.array_equal(background.pos, here.pos) and not background._pending


def test_figure_jobs_run_in_a_second_process_and_report_its_errors():
    jobs = FigureJobs()
    jobs.submit(os.getpid, start_worker=True)
    (pid,) = jobs.wait()
    assert pid != os.getpid()
    jobs.submit(int, "not a number")                 # the worker runs: later jobs go there too
    with pytest.raises(ValueError):
        jobs.wait()
    here = FigureJobs(background=False)
    here.submit(os.getpid)
    assert here.wait() == [os.getpid()]
    # a job that would slow the run here (an animation's frame) is not drawn here
    ran = []
    assert not here.submit(ran.append, 1, worker_only=True)
    assert ran == [] and here.wait() == []


@pytest.mark.skipif(not hasattr(os, "getpriority"), reason="no thread priorities here")
def test_the_files_thread_and_the_figure_process_yield_to_the_run_and_the_run_keeps_its_priority():
    from dumpflow.output.background import BESIDE_NICE, FileQueue
    mine = os.getpriority(os.PRIO_PROCESS, 0)
    files, seen = FileQueue(), []
    files.submit(lambda: seen.append(os.getpriority(os.PRIO_PROCESS, 0)))
    files.close()
    jobs = FigureJobs()
    jobs.submit(os.getpriority, os.PRIO_PROCESS, 0, start_worker=True)
    assert seen == jobs.wait() == [max(mine, BESIDE_NICE)]
    assert os.getpriority(os.PRIO_PROCESS, 0) == mine


def _slow_pid(seconds):
    import time
    time.sleep(seconds)
    return os.getpid()


def test_jobs_beside_a_busy_worker_are_drawn_here_and_an_idle_worker_ends_at_once():
    from dumpflow.plotting import worker
    jobs = FigureJobs()
    jobs.submit(os.getpid, start_worker=True)
    (pid,) = jobs.wait()
    jobs.submit(os.getpid, beside=True)              # the worker idles: the job goes there
    assert jobs.wait() == [pid]
    jobs.submit(_slow_pid, 1.0)
    jobs.submit(os.getpid, beside=True)              # the worker is busy: drawn here meanwhile
    assert jobs.wait() == [pid, os.getpid()]
    late = FigureJobs()
    late.submit(_slow_pid, 0.5)
    assert not worker.stop()                         # a job still running is waited for, not lost
    assert late.wait() == [pid]
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)
    jobs.submit(os.getpid, start_worker=True)        # a later run starts a new worker
    (again,) = jobs.wait()
    assert again not in (pid, os.getpid())
    assert worker.stop()                             # idle: ended at once, without its teardown
    with pytest.raises(ProcessLookupError):
        os.kill(again, 0)
    assert not worker.stop()                         # none left to end


UNGUARDED = """\
import os, sys
open(sys.argv[1], "a").write("imported\\n")
from dumpflow.plotting import worker
jobs = worker.FigureJobs()
jobs.submit(os.getpid, start_worker=True)
print(jobs.wait()[0] != os.getpid())
worker.stop()
"""


@pytest.mark.parametrize("how", ["script", "module"])
def test_a_script_without_a_main_guard_is_not_run_again_in_the_worker(tmp_path, how):
    """``spawn`` imports the caller's script (``python x.py``) or module (``python -m x``) in the
    worker; an unguarded one that runs a case would run it twice (the worker broke, the
    script's lines ran twice, before the fix)."""
    import subprocess
    import sys
    script, mark = tmp_path / "unguarded.py", tmp_path / "mark.txt"
    script.write_text(UNGUARDED)
    what = [str(script)] if how == "script" else ["-m", "unguarded"]
    r = subprocess.run([sys.executable, *what, str(mark)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["True"]
    assert mark.read_text() == "imported\n"


KILLED = """\
import os, signal, sys
from dumpflow.plotting import worker
jobs = worker.FigureJobs()
jobs.submit(os.getpid, start_worker=True)
open(sys.argv[1], "w").write(str(jobs.wait()[0]))
os.kill(os.getpid(), signal.SIGKILL)
"""


def _alive(pid: int) -> bool:
    """pid is a process that has not ended (an ended one that no parent has reaped yet, a zombie,
    has ended)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True


def test_the_worker_ends_when_the_process_it_draws_for_is_killed(tmp_path):
    """``kill -9`` of a run (a scheduler's, the OOM killer's) left its figure process asleep for
    good; it now ends at once (``worker._exit_with_parent``)."""
    import subprocess
    import sys
    import time
    script, pid_file = tmp_path / "killed.py", tmp_path / "pid.txt"
    script.write_text(KILLED)
    # no pipes: the worker inherits this process's standard streams, and a pipe it held open
    # would keep subprocess.run waiting
    r = subprocess.run([sys.executable, str(script), str(pid_file)], stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL, timeout=120, cwd=tmp_path)
    assert r.returncode == -9
    pid = int(pid_file.read_text())
    for _ in range(200):
        if not _alive(pid):
            break
        time.sleep(0.05)
    else:
        os.kill(pid, 9)
        raise AssertionError(f"the figure process {pid} outlived its killed parent by 10 s")


def test_the_worker_starts_at_a_run_start_only_beside_an_idle_core(monkeypatch):
    from dumpflow.plotting import worker
    worker.stop()
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1})
    monkeypatch.setattr(worker, "_runnable_now", lambda: 2)     # this process and one other: no core idles
    assert not worker.start_beside(1) and worker._pool is None
    monkeypatch.setattr(worker, "_runnable_now", lambda: 1)     # only this process
    assert not worker.start_beside(2) and worker._pool is None  # its two threads take both cores
    assert worker.start_beside(1) and worker._pool is not None
    jobs = FigureJobs()
    jobs.submit(os.getpid)                                      # later jobs go to the started worker
    assert jobs.wait()[0] != os.getpid()
    assert worker.stop()


def _long_warm_up():
    import time
    time.sleep(20.0)


def test_a_worker_still_starting_is_ended_at_once(monkeypatch):
    """A run refused after its worker was started (particles that do not fit): the worker is
    ended while it still imports, not after its warm-up (before, the PID was asked of a job
    queued behind it: here that wait timed out and stop said it had not ended it at once)."""
    from dumpflow.plotting import worker
    worker.stop()
    monkeypatch.setattr(worker, "_warm", _long_warm_up)        # a warm-up that outlasts the test's wait
    pool = worker._executor(True)
    (pid,) = list(pool._processes)
    assert worker.stop()
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_a_run_takes_the_short_switch_interval_for_its_steps_and_gives_the_old_one_back():
    import sys

    from dumpflow.case.build import build_simulation
    from dumpflow.simulation import run

    sim = build_simulation(load_case("still-water", ["time.end=0.02"]), None, progress=False)
    seen = []
    sim.model.on_step_end.append(lambda model, dt: seen.append(sys.getswitchinterval()))
    before = sys.getswitchinterval()
    sim.run()
    assert seen and set(seen) == {run.SWITCH_INTERVAL_S} != {before} and sys.getswitchinterval() == before
