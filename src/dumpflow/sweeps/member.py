"""One sweep member, as a Dask task: an ordinary run into its own folder.

The task gets the member's whole case table (not a path), so a worker on another machine needs
only dumpflow and the sweep folder (a shared file system), not the user's case file.  Whatever
happens, the task returns a record (never raises): a member that fails is reported with its
message and does not stop the others.  What the run prints goes to its folder's ``run.log``.
"""
from __future__ import annotations

import contextlib
import time
from pathlib import Path


def run_member(name: str, case_table: dict, source: str, folder: str, threads: int | None) -> dict:
    """Run one member into ``folder`` (replacing an unfinished run there) with at most ``threads``
    threads in a parallel loop (by the work below that: ``_numba.threads_for``) and return
    {name, status, message, wall_time_s, summary}."""
    from .._numba import limit_threads, request_threads
    from ..case.loading import validate_case
    from ..errors import DumpflowError, SimulationDiverged
    from ..case.build import build_simulation
    from ..simulation import Interrupted

    start = time.perf_counter()
    record = {"name": name, "status": "failed", "message": "", "summary": None}
    out = Path(folder)
    try:
        out.mkdir(parents=True, exist_ok=True)
        log = open(out / "run.log", "w", encoding="utf-8")
    except OSError as e:
        record.update(message=f"cannot write its folder {out} ({e.strerror or e})",
                      wall_time_s=time.perf_counter() - start)
        return record
    with log, contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
        try:
            request_threads(None)
            limit_threads(threads)
            case = validate_case(case_table, source)
            sim = build_simulation(case, out, progress=False, force=True)
            record["summary"] = sim.run()
            record["status"] = record["summary"].get("status", "completed")
        except SimulationDiverged as e:
            record.update(status="diverged", message=str(e))
        except DumpflowError as e:
            record.update(status="failed", message=str(e))
        except Interrupted as e:
            record.update(status="interrupted", message=str(e))
        except Exception as e:                      # a bug: reported, the other members go on
            record.update(status="failed", message=f"{type(e).__name__}: {e}")
        if record["message"]:
            print(f"dumpflow: {record['message']}", file=log)
    record["wall_time_s"] = time.perf_counter() - start
    return record
