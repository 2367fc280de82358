"""Running a sweep's members on Dask (``dask.distributed``): a LocalCluster by default, or any
running scheduler (``--scheduler tcp://HOST:PORT``).

* **Threads.** A local cluster gets one single-threaded worker process per core (at most one per
  member), and each member's parallel loops get at most cores / workers threads, fewer where its
  work is small (``_numba.threads_for``: a few hundred beads, one): the machine is used without
  oversubscription (OpenMP threads that share cores collapse, see ``_numba``), and a small member
  of a sweep with fewer members than cores does not spread over cores another process may need.
  On a cluster each member gets at most one thread per worker thread slot (``dask worker
  --nthreads 1`` is the advice in README).
* **Restartable.** ``sweep.json`` holds the plan's fingerprint; a member whose ``summary.json``
  says ``completed`` is not run again, an unfinished one is run again from its start.  A folder
  that holds another sweep (another fingerprint) or a single run is refused, nothing run.
* **Failures** are records, not exceptions: a member that fails is reported with its message.
* **Ctrl-C** cancels what has not finished, closes the cluster and leaves every finished member
  (and the table of them) intact; the same command continues.  A local cluster's workers are
  ended at once (SIGKILL: the members they were running are unfinished, run again by the next
  command, their files each complete or absent as after any kill): closing the cluster waited
  ~4 s for a running member's worker before it ended it anyway (3 members of settle-slab,
  Ctrl-C to exit 4.6 s; a sleeping task 4.1 s -> 0.85 s).  An external scheduler's workers are
  not ours: they are only told to cancel.
"""
from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from .._numba import MIN_ITEMS_PER_THREAD, cores
from .._version import __version__
from ..errors import DumpflowError
from ..output.files import write_json, write_toml
from ..output.run_folder import RunFolder, holds_a_run
from .plan import Plan

CONNECT_TIMEOUT_S = 10


class SweepInterrupted(Exception):
    """Ctrl-C or SIGTERM during a sweep: the finished members are kept."""


@dataclass
class Outcome:
    plan: Plan
    out: Path
    records: dict[str, dict] = field(default_factory=dict)     # member name -> record
    skipped: int = 0                                           # finished before, not run again
    wall_time_s: float = 0.0
    workers: int = 0
    where: str = ""

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.records.values() if r["status"] != "completed"]


def check_folder(plan: Plan, out: Path, force: bool) -> None:
    """Refuse a folder that holds something else (a single run, another sweep); writes nothing."""
    import json
    if out.exists() and not out.is_dir():
        raise DumpflowError(f"--out {out}: exists and is not a folder")
    if out.is_dir() and holds_a_run(out):
        raise DumpflowError(f"--out {out} holds a single run (summary.json / case.toml): choose another --out")
    old = out / "sweep.json"
    if old.exists() and not force:
        try:
            same = json.loads(old.read_text())["fingerprint"] == plan.fingerprint()
        except (OSError, ValueError, KeyError, TypeError):
            same = False
        if not same:
            raise DumpflowError(f"--out {out} holds another sweep (its sweep.json has other members or another "
                                f"base case): nothing was run; choose another --out, or --force to run this one "
                                f"there from the start")
    elif not old.exists() and (out / "ensemble.json").exists() and not force:
        raise DumpflowError(f"--out {out} holds an ensemble of an earlier dumpflow (ensemble.json, no sweep.json): "
                            f"nothing was run; --force runs it again there")


def write_plan(plan: Plan, out: Path) -> None:
    """sweep.toml (the plan as a sweep file) and sweep.json (its fingerprint and members)."""
    write_toml(out / "sweep.toml", plan.sweep_file())
    write_json(out / "sweep.json", {
        "format": "dumpflow-sweep", "version": __version__, "fingerprint": plan.fingerprint(),
        "case": plan.case, "combine": plan.combine, "vary": plan.vary, "seeds": plan.seeds,
        "members": [{"name": m.name, "values": m.values, "seed": m.seed} for m in plan.members]})


def finished(folder: Path) -> dict | None:
    """The summary of a member that completed, else None."""
    import json
    try:
        s = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    return s if isinstance(s, dict) and s.get("status") == "completed" else None


def run_plan(plan: Plan, out: Path, scheduler: str | None = None, workers: int | None = None,
             force: bool = False, progress: bool = True, on_record=None,
             timeout: float = CONNECT_TIMEOUT_S) -> Outcome:
    """Run every member not finished yet; ``on_record(outcome)`` after each member ends."""
    out = Path(out).resolve()
    outcome = Outcome(plan, out)
    start = time.perf_counter()
    check_folder(plan, out, force)
    todo = []
    for m in plan.members:
        s = None if force else finished(out / m.name)
        if s is None:
            todo.append(m)
        else:
            outcome.records[m.name] = {"name": m.name, "status": "completed", "message": "", "summary": s,
                                       "wall_time_s": s.get("wall_time_s"), "skipped": True}
    outcome.skipped = len(plan.members) - len(todo)
    # connect before anything is written: an unreachable scheduler leaves no trace
    conn = _connect(scheduler, workers, len(todo), timeout) if todo else None
    try:
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise DumpflowError(f"--out {out}: cannot make the folder ({e.strerror})") from None
        with RunFolder(out, resume=True):          # the lock only: a second sweep here is refused
            check_folder(plan, out, force)         # again, holding the lock
            write_plan(plan, out)
            if outcome.skipped:
                _say(progress, f"{outcome.skipped} of {len(plan.members)} members finished before: not run again")
            if conn is not None:
                try:
                    _run_on_dask(plan, todo, out, conn, outcome, progress, on_record)
                except SweepInterrupted as e:
                    e.outcome = outcome
                    outcome.wall_time_s = time.perf_counter() - start
                    raise
    except SweepInterrupted:
        if conn is not None:
            conn.end_workers()
        raise
    finally:
        if conn is not None:
            conn.close()
    outcome.wall_time_s = time.perf_counter() - start
    return outcome


@dataclass
class _Connection:
    client: object
    cluster: object | None
    workers: int            # members that can run at once (worker threads)
    threads: int            # the most Numba threads a member's loops get (fewer for little work)
    where: str
    pids: tuple = ()        # the local cluster's worker processes (none for an external scheduler)

    def end_workers(self) -> None:
        """End the local cluster's workers now (an interrupt: what they run is abandoned)."""
        import signal
        for pid in self.pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:                       # ended already
                pass

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _connect(scheduler: str | None, workers: int | None, n_todo: int, timeout: float) -> _Connection:
    """The Dask client (and the local cluster it started), the worker count, threads per member."""
    import logging
    from distributed import Client, LocalCluster
    if scheduler:
        try:
            client = Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError) as e:
            raise DumpflowError(f"--scheduler {scheduler}: cannot reach it in {timeout:g} s ({e}); start "
                                f"'dask scheduler' there and 'dask worker {scheduler}' on the machines") from None
        except ValueError as e:
            raise DumpflowError(f"--scheduler {scheduler}: not a scheduler address like tcp://HOST:8786 ({e})") from None
        info = client.scheduler_info().get("workers", {})
        n = len(info)
        slots = sum(int(w.get("nthreads", 1)) for w in info.values())
        if n == 0:
            client.close()
            raise DumpflowError(f"--scheduler {scheduler}: the scheduler has no workers; start "
                                f"'dask worker {scheduler} --nthreads 1' on the machines that should run the members")
        return _Connection(client, None, slots, 1, f"scheduler {scheduler} ({n} workers, {slots} threads)")
    if workers is not None and workers < 1:
        raise DumpflowError(f"--workers {workers}: give at least 1")
    n = max(1, min(workers or cores(), n_todo))
    threads = max(1, cores() // n)
    # the workers ignore SIGINT (inherited through their exec): Ctrl-C on a terminal reaches the
    # whole process group, and the sweep, not each worker, decides what stops (a worker that gets it
    # dies with a traceback over the terminal)
    import signal
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if _main_thread() else None
    try:
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.ERROR)
    finally:
        if old is not None:
            signal.signal(signal.SIGINT, old)
    client = Client(cluster)
    pids = tuple(client.run(os.getpid).values())      # the worker processes this cluster started
    return _Connection(client, cluster, n, threads, f"local cluster of {n} worker{'s' * (n > 1)}", pids)


def _run_on_dask(plan, todo, out, conn: _Connection, outcome, progress, on_record) -> None:
    """Submit the members, collect their records as they end; a signal (Ctrl-C, SIGTERM) sets a flag
    the loop looks at, so that it never lands inside Dask's own code."""
    import signal
    from .member import run_member
    client, threads, where = conn.client, conn.threads, conn.where
    outcome.workers, outcome.where = conn.workers, where
    _say(progress, f"{len(todo)} members on the {where}, at most {threads} thread{'s' * (threads > 1)} each "
                   f"(one per {MIN_ITEMS_PER_THREAD:,} particles or markers)")
    tag = plan.fingerprint()[:10]
    stop: list[int] = []
    old = {}
    if _main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            old[sig] = signal.signal(sig, lambda signum, frame: stop.append(signum))
    try:
        pending = {client.submit(run_member, m.name, plan.member_case(m), f"{plan.case} (sweep)", str(out / m.name),
                                 threads, key=f"dumpflow-{tag}-{m.name}", pure=False): m.name for m in todo}
        t0, ended = time.perf_counter(), 0
        while pending and not stop:
            done = [f for f in pending if f.done()]
            if not done:
                time.sleep(0.2)
                continue
            for fut in done:
                name = pending.pop(fut)
                try:
                    rec = fut.result()
                except Exception as e:                 # the worker died (killed, out of memory)
                    rec = {"name": name, "status": "failed", "summary": None, "wall_time_s": None,
                           "message": f"its worker died ({type(e).__name__}: {e})"}
                outcome.records[name] = rec
                ended += 1
                if rec["status"] != "completed":
                    _say(progress, f"member {name} {rec['status']}: {rec['message']}")
                _say(progress, _progress_line(outcome, ended, len(todo), time.perf_counter() - t0, client))
                if on_record is not None:
                    on_record(outcome)
        if stop:
            client.cancel(list(pending))
            done = len(outcome.records) - len(outcome.failed)
            raise SweepInterrupted(f"interrupted (signal {stop[0]}): {done} of {len(plan.members)} members finished "
                                   f"and kept in {out}; the same command continues with the others")
    finally:
        for sig, h in old.items():
            signal.signal(sig, h)


def _progress_line(outcome, ended, n_todo, elapsed, client) -> str:
    failed = len(outcome.failed)
    try:
        running = min(sum(len(v) for v in client.processing().values()), n_todo - ended, outcome.workers)
    except Exception:                              # the scheduler is gone: no count
        running = 0
    left = n_todo - ended
    eta = elapsed / ended * left if ended else float("nan")
    done = len(outcome.records) - failed
    return (f"sweep: {done}/{len(outcome.plan.members)} done, {running} running, {failed} failed, "
            f"{left - running} waiting" + (f"; ETA {_duration(eta)}" if left else f"; {_duration(elapsed)}"))


def _duration(s: float) -> str:
    if s != s:
        return "-"
    return f"{s:.0f} s" if s < 90 else f"{s / 60:.1f} min"


def _say(progress: bool, text: str) -> None:
    if progress:
        print(f"[dumpflow] {text}", file=sys.stderr, flush=True)


def _main_thread() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()
