"""Figures drawn in a second process while the run goes on.

Drawing is Python-heavy (matplotlib's text layout) and needs no result of the run: a
snapshot's figures can be drawn as soon as the snapshot is taken.  In the 2D hopper the
figures were ~3 s after a ~7 s run on one core while the second core idled.  A process,
not a thread: a thread drawing would hold the GIL the model's thread needs back after
each compiled kernel.

One worker process per Python process, started on first use by ``spawn`` (not ``fork``:
the model's OpenMP and marker threads do not survive a fork) and kept for later runs of
the same process (the test suite, the API).  It ignores SIGINT: a terminal's Ctrl-C
reaches the whole process group, and the run decides what an interrupt means.  Where a
process cannot start one (a daemonic process, such as a Dask worker running a sweep
member) the figures are drawn in the calling process, as before.
"""
from __future__ import annotations

import multiprocessing as mp
from concurrent.futures import Future, ProcessPoolExecutor

_pool: ProcessPoolExecutor | None = None


def _ignore_sigint() -> None:
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _warm() -> None:
    from . import dump, figures  # noqa: F401  (imports matplotlib before the first figure is due)
    figures._pyplot()


def _executor(start: bool) -> ProcessPoolExecutor | None:
    """The worker; started only when ``start`` (and this process may have children)."""
    global _pool
    if _pool is None and start and not mp.current_process().daemon:
        try:
            _pool = ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn"),
                                        initializer=_ignore_sigint)
            _pool.submit(_warm)
        except (OSError, RuntimeError):
            _pool = None
    return _pool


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

    def submit(self, fn, *args, start_worker: bool = False) -> None:
        pool = _executor(start_worker) if self.background else None
        if pool is not None:
            try:
                self.jobs.append(pool.submit(fn, *args))
                return
            except RuntimeError:                      # the worker broke: draw here
                pass
        done: Future = Future()
        done.set_result(fn(*args))
        self.jobs.append(done)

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
