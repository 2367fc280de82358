"""Sweeps and ensembles on Dask: many runs of one case, one table.

``dumpflow sweep CASE --vary KEY=V1,V2 [--vary ...] [--seeds N]`` (or a sweep file, see
``plan``) runs every member as an ordinary run folder ``DIR/<member>/`` on a ``dask.distributed``
cluster (``engine``) and collates their summaries (``collate``): ``members.csv``, ``results.csv``
and ``results.nc``, ``statistics.csv``/``.nc`` over the seeds, ``figures/``.  ``dumpflow run
--seeds N`` is the sweep over seeds alone, plus its ``ensemble.json``.

The Python door is :func:`sweep`, which returns the results as an xarray Dataset.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import DumpflowError
from .engine import CONNECT_TIMEOUT_S, Outcome, SweepInterrupted, run_plan
from .plan import Plan, make_plan, parse_vary, read_sweep_file

__all__ = ["sweep", "run_sweep", "run_ensemble", "make_plan", "parse_vary", "read_sweep_file", "Plan",
           "Outcome", "SweepInterrupted"]


def run_sweep(plan: Plan, out: str | Path, scheduler: str | None = None, workers: int | None = None,
              force: bool = False, plot: list[str] | None = None, progress: bool = True,
              timeout: float = CONNECT_TIMEOUT_S):
    """Run the plan's members not finished yet, then write the tables and figures;
    returns (outcome, results Dataset).  Interrupted, the tables of the finished members are
    written and ``SweepInterrupted`` raised."""
    from .collate import plot as draw, write_members, write_tables
    if plot:
        _check_plot_names(plot)
    try:
        outcome = run_plan(plan, Path(out), scheduler, workers, force, progress, on_record=write_members,
                           timeout=timeout)
    except SweepInterrupted as e:
        if getattr(e, "outcome", None) is not None:
            write_tables(e.outcome)
        raise
    ds = write_tables(outcome)
    if plot:
        missing = [n for n in plot if n not in ds.data_vars]
        if missing and outcome.records:
            raise DumpflowError(f"--plot {', '.join(missing)}: not a number of the members' summaries (they have "
                                f"{', '.join(list(ds.data_vars)[:12])}, ...; see results.csv)")
    draw(outcome, ds, plot)
    return outcome, ds


def _check_plot_names(names: list[str]) -> None:
    for n in names:
        if not n or any(c in n for c in "/\\ "):
            raise DumpflowError(f"--plot {n!r}: give dotted summary keys like deposit.span90_m")


def sweep(case=None, vary: dict | None = None, seeds: int | None = None, out: str | Path | None = None,
          combine: str = "product", overrides: list[str] | None = None, scheduler: str | None = None,
          workers: int | None = None, force: bool = False, plot: list[str] | None = None, progress: bool = False):
    """Run a sweep and return its results as an xarray Dataset (``results.nc``).

    ``vary`` maps dotted case keys to lists of values (``{"fluid.water.0.level": [0.13, 0.17]}``);
    ``seeds`` repeats every combination over N insertion seeds; ``out`` defaults to
    ``runs/sweep-CASE``.  Members that finished before in ``out`` are not run again.
    """
    plan = make_plan(case, list(overrides or []), {k: list(v) for k, v in (vary or {}).items()}, seeds, combine)
    if not plan.vary and plan.seeds is None:
        raise DumpflowError("a sweep needs something to vary: give vary= or seeds=")
    folder = Path(out) if out is not None else Path("runs") / f"sweep-{validated_name(plan)}"
    return run_sweep(plan, folder, scheduler, workers, force, plot, progress)[1]


def validated_name(plan: Plan) -> str:
    return str(plan.base.get("name", "case"))


def run_ensemble(case_name, overrides: list[str], seeds: int, out: Path, progress: bool = False,
                 force: bool = False, scheduler: str | None = None, workers: int | None = None) -> dict:
    """``dumpflow run --seeds N``: the sweep over N seeds, and ``OUT/ensemble.json`` (members, and the
    mean, standard deviation, min, max and count of every summary number over them)."""
    from ..ensemble import statistics
    from ..output.files import write_json
    if isinstance(seeds, int) and not isinstance(seeds, bool) and seeds < 1:
        raise DumpflowError(f"--seeds {seeds}: give at least 1 member")
    plan = make_plan(case_name, list(overrides), {}, seeds)
    outcome, _ = run_sweep(plan, out, scheduler, workers, force, None, progress)
    done = [r for r in (outcome.records.get(m.name) for m in plan.members) if r and r["status"] == "completed"]
    result = {"case": validated_name(plan), "n_members": len(done),
              "members": [{"seed": m.seed, "folder": m.name, "status": outcome.records[m.name]["status"]}
                          for m in plan.members if m.name in outcome.records],
              "statistics": statistics([r["summary"] for r in done])}
    if outcome.failed:
        result["failed"] = [{"member": r["name"], "status": r["status"], "message": r["message"]}
                            for r in outcome.failed]
    write_json(Path(out) / "ensemble.json", result)
    return result
