"""Files written in a background thread while the run goes on, in the order they were handed over.

A writer takes what it writes at its instant in the run's thread (copies of the arrays: the
model changes its own in place at the next step) and hands the encoding and the writing to
``FileQueue.submit``; one thread writes the files one after the other, so a ParaView frame
is on disk before the ``.pvd`` that names it, and a checkpoint replaces the one before it
whole (``files.write_atomic``).  Measured in the 2D hopper (markers on): the ParaView frames
(0.57 s) and the checkpoints (0.50 s) had been a fifth of its run in the run's thread, while
the second core held only the markers' step.

An error of a file (a full disk) is raised in the run's thread at the next ``submit`` or at
``drain``, which the run calls (through ``close``) before its report and however it ended: no
file a writer handed over is dropped, and none is half-written (each is written to a temporary name and
renamed).  At most ``MAX_PENDING`` jobs wait: a writer that hands them over faster than the
disk takes them waits, so the copies held in memory stay bounded (the hopper's ParaView frames,
~2.5 MB and 4 jobs each: a few frames; with 8 the run's thread had waited for the queue).
"""
from __future__ import annotations

import os
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor

MAX_PENDING = 32

BESIDE_NICE = 10
"""The nice value of the work beside the run that the run does not wait for, the files' thread
and the figure process (``yield_to_the_run``); the markers' thread, which the run does wait for
when it falls ``markers.MAX_LAG`` steps behind, keeps the run's."""


def yield_to_the_run() -> None:
    """Lower the calling thread's priority to ``BESIDE_NICE`` (on Linux a thread has its own nice
    value; elsewhere, or where it is refused, nothing changes).

    Why: on 2 cores the run's thread shared a core with the markers' thread, the files' thread
    and the figure process, which together asked for more CPU than the run is long; at equal
    priority it waited on the run queue for 1.8 s of the 2D hopper's ~10 s (its schedstat), with
    these two at nice 10 for 0.8-1.1 s.  A lower priority only orders who runs first when the
    cores are full; on an idle core the work beside runs at once."""
    try:
        os.setpriority(os.PRIO_PROCESS, 0, max(os.getpriority(os.PRIO_PROCESS, 0), BESIDE_NICE))
    except (AttributeError, OSError):
        pass


class FileQueue:
    """One background thread that runs the jobs handed to it in order (``submit``)."""

    def __init__(self, max_pending: int = MAX_PENDING):
        self.max_pending = int(max_pending)
        self._pool: ThreadPoolExecutor | None = None
        self._jobs: deque[Future] = deque()

    def submit(self, fn, *args) -> None:
        """Run ``fn(*args)`` in the background after the jobs before it; raises here the error of a
        job already done (the first), and waits while ``max_pending`` jobs are still to run."""
        while self._jobs and (self._jobs[0].done() or len(self._jobs) >= self.max_pending):
            self._jobs.popleft().result()
        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="dumpflow-files",
                                            initializer=yield_to_the_run)
        self._jobs.append(self._pool.submit(fn, *args))

    def drain(self) -> None:
        """Wait for every job; the first error is raised (after the later jobs ran)."""
        first = None
        while self._jobs:
            try:
                self._jobs.popleft().result()
            except Exception as e:           # the others are still written
                first = first or e
        if first is not None:
            raise first

    def close(self) -> None:
        """Drain, then end the thread."""
        try:
            self.drain()
        finally:
            if self._pool is not None:
                self._pool.shutdown(wait=True)
                self._pool = None


class Now:
    """The same interface, run at once in the caller's thread (a writer used outside a run)."""

    def submit(self, fn, *args) -> None:
        fn(*args)

    def drain(self) -> None:
        pass

    def close(self) -> None:
        pass
