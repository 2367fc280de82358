"""Figures drawn in a second process while the run goes on.

Drawing is Python-heavy (matplotlib's text layout) and needs no result of the run: a
snapshot's figures can be drawn as soon as the snapshot is taken.  In the 2D hopper the
figures were ~3 s after a ~7 s run on one core while the second core idled.  A process,
not a thread: a thread drawing would hold the GIL the model's thread needs back after
each compiled kernel.

One worker process per Python process, started by ``spawn`` (not ``fork``:
the model's OpenMP and marker threads do not survive a fork) with the run where a core
would idle beside it (``start_beside``), else once the run has taken a second, and kept for
later runs of the same process (the test suite, the API).  It ignores SIGINT: a terminal's Ctrl-C
reaches the whole process group, and the run decides what an interrupt means.  It runs at nice 10
(``output.background.BESIDE_NICE``): where the cores are full, the run goes first.  Where a
process cannot start one (a daemonic process, such as a Dask worker running a sweep
member) the figures are drawn in the calling process, as before.

At the end of a run the worker draws the run's figures while this process would only wait
for them: the jobs a writer marks ``beside`` are then drawn here at the same time (the 2D
hopper's cloud and mound beside its gauges, deposit and animation: summary.json to
report.html 3.0 -> 2.3 s).  ``stop`` ends an idle worker at the command's end without its
interpreter's teardown (~0.4-0.6 s).  With ``cli.console``'s exit the 2D hopper's command
outside its run went 5.3 -> 3.5 s (2026-12-20, four alternated pairs, 2 cores).
"""
from __future__ import annotations

import multiprocessing as mp
import os
import sys
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager

_pool: ProcessPoolExecutor | None = None
_pending: set[Future] = set()       # the worker's jobs, of every FigureJobs, until done


def _busy() -> bool:
    # done(), not membership: a job's done-callback may run just after its result is read
    return any(not job.done() for job in list(_pending))


def _exit_with_parent() -> None:
    """End the worker as soon as the process that started it is gone.  The executor's queue
    would never tell it: the worker holds both ends of its pipes, so a parent killed with
    SIGKILL (a scheduler's kill, the OOM killer, ``kill -9``) left it waiting forever (seen: a
    dam-break run's figure process, ~70 MB, still asleep minutes after the run was killed) and
    free to draw the jobs it had already been sent into a folder that a resume may have taken
    over since.  ``spawn`` gives the worker a sentinel of its parent, a pipe whose other end only
    the parent holds, so this thread waits on it without polling and wakes when the parent's
    end closes.  Its files are written atomically, so leaving mid-figure leaves at most a
    temporary file, which the next run there removes."""
    parent = mp.parent_process()
    if parent is not None:
        parent.join()
        os._exit(0)


def _worker_start() -> None:
    """In the worker as it starts: SIGINT ignored (the run decides what an interrupt means), a
    lower priority than the run's (``output.background.yield_to_the_run``), and a thread that
    ends the worker when its parent is gone (``_exit_with_parent``)."""
    import signal
    import threading
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from ..output.background import yield_to_the_run
    yield_to_the_run()
    threading.Thread(target=_exit_with_parent, name="dumpflow-parent-watch", daemon=True).start()


def _warm() -> None:
    """Import matplotlib and draw once (fonts, text layout, mathtext) before the first figure is due:
    a fresh process's first figure took ~0.2 s to save, a later one ~0.05-0.1 s."""
    import io
    from . import dump, figures  # noqa: F401
    plt = figures._pyplot()
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0.0, 1.0], [0.0, 1.0], "ks", label="x")
    ax.set(xlabel="t (2 g / a)$^{1/2}$ [-]", title="warm")
    ax.legend()
    fig.set_layout_engine("tight")
    fig.savefig(io.BytesIO(), format="png", dpi=50)
    plt.close(fig)


@contextmanager
def _main_not_imported():
    """While the worker starts: ``spawn`` would import the caller's script (or a module run
    with ``python -m``) again in it as ``__mp_main__``, and one without an ``if __name__ ==
    "__main__"`` guard (``import dumpflow; dumpflow.run("hopper")``) would run its whole
    simulation a second time there (seen: the hopper run again in the worker, stopped only by
    the run folder's lock).  The worker runs only dumpflow's functions, so it needs nothing
    of the caller's: its path and name are hidden from ``spawn`` for the moment the process is
    started."""
    main = sys.modules.get("__main__")
    names = vars(main) if main is not None else {}
    # spawn imports a module run with -m by its name (its __spec__), a script by its path
    hidden = {k: names[k] for k in ("__spec__", "__file__") if names.get(k) is not None}
    names.update(dict.fromkeys(hidden))
    try:
        yield
    finally:
        names.update(hidden)


def _executor(start: bool) -> ProcessPoolExecutor | None:
    """The worker; started only when ``start`` (and this process may have children)."""
    global _pool
    if _pool is None and start and not mp.current_process().daemon:
        try:
            _pool = ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn"),
                                        initializer=_worker_start)
            with _main_not_imported():
                _pool.submit(_warm)               # the process starts here
        except (OSError, RuntimeError):
            _pool = None
    return _pool


def _runnable_now() -> int | None:
    """Tasks the kernel is running or has ready to run now, this one included (the fourth field
    of /proc/loadavg, sampled: the one-minute load average still counts a run that just ended)."""
    try:
        with open("/proc/loadavg") as f:
            return int(f.read().split()[3].split("/")[0])
    except (OSError, ValueError, IndexError):
        return None


def start_beside(threads: int) -> bool:
    """Start the worker now, at a run's start, where a core would idle beside a run of ``threads``
    threads: it then imports matplotlib while the run goes on, and the figures at the run's end are
    drawn there by a warm process instead of here after a ~0.3-0.4 s import of matplotlib (the run
    chooses when to call this: ``cli``).  On a machine where every core is taken (a busy process
    beside, the test suite's workers) nothing is started: the import would take CPU from the run.
    True when the worker runs (started now or before)."""
    from .._numba import cores
    if _pool is None:
        busy = _runnable_now()
        if busy is None or busy + max(threads, 1) - 1 >= cores():
            return False
    return _executor(True) is not None


class FigureJobs:
    """Figure jobs of one run: ``submit`` starts one (in the worker, or here), ``wait`` returns
    every file drawn and raises the first job's error.

    The worker is started only for a job submitted with ``start_worker`` (the run's writer asks
    for it once the run has taken a few seconds: starting a Python with matplotlib costs ~1.5 s
    of CPU, which a short run, such as most of the test suite's, does not win back); later jobs
    go to a worker that is running, or are drawn here."""

    def __init__(self, background: bool = True):
        self.background = background
        self.jobs: list[Future] = []

    def submit(self, fn, *args, start_worker: bool = False, beside: bool = False,
               worker_only: bool = False) -> bool:
        """Start ``fn(*args)``: in the worker, or here; with ``beside``, here at once while the
        worker is busy with other jobs (both processes draw, neither waits for the other); with
        ``worker_only``, only in the worker (a job that would slow the run if done here, such as
        an animation's frame: ``writers.AnimationWriter``).  False when it was not started."""
        pool = _executor(start_worker) if self.background else None
        if pool is not None and not (beside and _busy()):
            try:
                job = pool.submit(fn, *args)
                _pending.add(job)
                job.add_done_callback(_pending.discard)
                self.jobs.append(job)
                return True
            except RuntimeError:                      # the worker broke: draw here
                pass
        if worker_only:
            return False
        done: Future = Future()
        done.set_result(fn(*args))
        self.jobs.append(done)
        return True

    def wait(self) -> list:
        jobs, self.jobs = self.jobs, []
        written = []
        for job in jobs:
            result = job.result()
            if isinstance(result, (list, tuple)):
                written += list(result)
            elif result is not None:
                written.append(result)
        return written


def stop() -> bool:
    """End the worker: at once when it has no job left (its Python's teardown, matplotlib's
    included, is ~0.4-0.6 s at the end of every command that drew figures, and it holds no
    state: every file it wrote is complete, each written atomically), else after its jobs.
    True when it was ended at once.

    A worker still starting (importing, its warm-up figure: no job of a run) is ended too,
    without waiting for it: a run refused after the worker was started with it (particles
    that do not fit, found while the model is built) exited ~0.5-0.8 s later than before,
    waiting for a job queued behind the warm-up to learn the worker's PID.  The PIDs come
    from the executor's ``_processes`` (CPython's, not a public attribute; without it, the
    wait as before)."""
    global _pool
    pool, _pool = _pool, None
    if pool is None:
        return False
    ended = False
    if not _busy():
        import signal
        try:
            pids = [int(pid) for pid in dict(getattr(pool, "_processes", None) or {})]
            if not pids:
                pids = [pool.submit(os.getpid).result(timeout=10)]
            for pid in pids:
                os.kill(pid, signal.SIGTERM)
            ended = True
        except Exception:                             # gone already, or not answering: shut it down below
            pass
    pool.shutdown(wait=True)
    return ended
