"""The ``dumpflow`` command: run | sweep | check | new | schema | cases | resume | plot | validate.

Every user mistake ends in one message on stderr and exit status 2; a run
that diverges exits 3, an interrupted run 130 (outputs written up to then).
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

from .errors import DumpflowError, SimulationDiverged


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="dumpflow", description="Particles dumped into water: DEM + free-surface flow.")
    ap.add_argument("--version", action="store_true", help="print the version and exit")
    sub = ap.add_subparsers(dest="command")

    r = sub.add_parser("run", help="run a case (default: the paper's hopper experiment)",
                       description="Run a built-in case or a case TOML file and write its outputs.")
    r.add_argument("case", nargs="?", default=None, help="built-in case name or path to a .toml file")
    r.add_argument("--out", default=None, help="output folder (default: runs/CASE)")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a case key, e.g. --set time.end=0.5 (repeatable; values are TOML)")
    r.add_argument("--no-progress", action="store_true", help="no progress bar or log lines")
    r.add_argument("--threads", type=int, default=None, metavar="N", help=(
        "N threads in every parallel loop (at most NUMBA_NUM_THREADS); default: by the work, one per 20,000 "
        "particles or markers (the 2D hopper: one; robust when the machine is shared)"))
    r.add_argument("--force", action="store_true", help=(
        "replace the run already in --out (without it a folder holding a run is refused, nothing changed)"))
    r.add_argument("--seeds", type=int, default=None, metavar="N", help=(
        "run an ensemble of N members (particles.insertion.seed = the case's seed, +1, ...) into OUT/seed-S/ "
        "and write OUT/ensemble.json: mean, standard deviation, min, max of every summary number"))

    sw = sub.add_parser("sweep", help="run a case over several values and seeds on Dask, one table of results",
                        description="Run a case for every combination of --vary values (and --seeds seeds) as "
                                    "ordinary run folders OUT/<member>/ on a dask.distributed cluster (a local one by "
                                    "default, or --scheduler), and write members.csv, results.csv/.nc, "
                                    "statistics.csv/.nc (over seeds) and figures/. Members that finished before are "
                                    "not run again: the same command continues an interrupted sweep.")
    sw.add_argument("case", nargs="?", default=None, help=(
        "built-in case name, a case .toml, or a sweep file (.toml with 'case' and [vary]; see README)"))
    sw.add_argument("--vary", action="append", default=[], metavar="KEY=V1,V2,...", help=(
        "a case key and its values (TOML, comma-separated), e.g. --vary fluid.water.0.level=0.13,0.17,0.21 "
        "(repeatable)"))
    sw.add_argument("--seeds", type=int, default=None, metavar="N", help=(
        "N members per combination: particles.insertion.seed = the case's seed, +1, ..."))
    sw.add_argument("--combine", choices=["product", "zip"], default=None, help=(
        "product (default): every combination of the values; zip: the i-th value of every key together"))
    sw.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a case key in every member (repeatable)")
    sw.add_argument("--out", default=None, help="sweep folder (default: runs/sweep-CASE)")
    sw.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help=(
        "a running Dask scheduler (dask scheduler / dask worker on your machines; the sweep folder must be on a "
        "file system they share); default: a LocalCluster of one single-threaded worker per core"))
    sw.add_argument("--scheduler-timeout", type=float, default=10.0, metavar="S", help=(
        "seconds to wait for --scheduler to answer (default 10)"))
    sw.add_argument("--workers", type=int, default=None, metavar="N", help=(
        "local cluster: N worker processes (default: one per core, at most one per member)"))
    sw.add_argument("--plot", default=None, metavar="KEY[,KEY]", help=(
        "summary numbers to draw against each varied key (default: the first two of deposit.span90_m, "
        "deposit.width_m, deposit.height_m, bed_height_m, ... that the members have)"))
    sw.add_argument("--force", action="store_true", help=(
        "run every member again (a folder holding another sweep is otherwise refused, nothing run)"))
    sw.add_argument("--no-progress", action="store_true", help="no progress lines")

    c = sub.add_parser("check", help="print the resolved case and derived numbers",
                       description="Validate a case and print it with every default filled in, plus the "
                                   "derived numbers: DEM time step and what limits it, counts, memory.")
    c.add_argument("case", nargs="?", default=None)
    c.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    c.add_argument("--json", action="store_true", help="machine-readable output")

    nw = sub.add_parser("new", help="write a commented case file to start from",
                        description="Write NAME.toml: the case CASE (default: the hopper) with every key, its "
                                    "value and a comment saying what it is (the schema's descriptions); it loads "
                                    "as it is.")
    nw.add_argument("name", help="the new case's name (also the file name, NAME.toml)")
    nw.add_argument("--from", dest="source", default=None, metavar="CASE",
                    help="built-in case or case file to start from (default: hopper)")
    nw.add_argument("--out", default=None, metavar="FILE", help="where to write it (default: ./NAME.toml)")
    nw.add_argument("--force", action="store_true", help="replace FILE if it exists")

    sub.add_parser("schema", help="print the JSON schema of a case file",
                   description="Print the JSON schema of case files (pydantic's), for editor completion.")

    sub.add_parser("cases", help="list the built-in cases", description="List the built-in cases, one per line.")

    rs = sub.add_parser("resume", help="continue a run from its checkpoint",
                        description="Continue the run in DIR from DIR/checkpoint.npz (written every "
                                    "output.checkpoint_interval, at the end and on Ctrl-C/SIGTERM); the result is "
                                    "bitwise the run that was never stopped. --set may change time.* and output.*.")
    rs.add_argument("dir", help="the run's output folder")
    rs.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    rs.add_argument("--no-progress", action="store_true")
    rs.add_argument("--threads", type=int, default=None, metavar="N", help=(
        "N threads in every parallel loop (at most NUMBA_NUM_THREADS); default: by the work, one per 20,000 "
        "particles or markers (the 2D hopper: one; robust when the machine is shared)"))

    pl = sub.add_parser("plot", help="redraw every figure of a run from its outputs",
                        description="Redraw the figures of a finished (or interrupted) run into DIR/figures/ "
                                    "from DIR/case.toml, timeseries.csv, snapshots.npz and particles_final.csv.")
    pl.add_argument("dir", help="the run's output folder")

    rp = sub.add_parser("report", help="write DIR/report.html again from a run's files",
                        description="One self-contained page of a run (DIR/report.html): the results with units, "
                                    "the comparison with a reference where there is one, every figure and the "
                                    "animation embedded, the warnings, the resolved case, the run time and machine.")
    rp.add_argument("dir", help="the run's output folder")

    v = sub.add_parser("validate", help="run every validation check and write one report",
                       description="Run validation/<case>/check.py for every case (long: minutes), each against "
                                   "its reference data and tolerance, and write REPORT.md and report.json.")
    v.add_argument("--report", default=None, help="folder for the report (default: validation/)")
    v.add_argument("--cases", nargs="+", default=None, help="only these cases")
    v.add_argument("--checks", default=None, metavar="DIR", help=(
        "run the checks in DIR/<case>/check.py (default: the ones shipped with this dumpflow's source)"))
    return ap


def _cmd_sweep(args) -> int:
    from .case.loading import read_case_dict
    from .sweeps import SweepInterrupted, make_plan, parse_vary, read_sweep_file, run_sweep
    spec = {"case": args.case, "set": [], "vary": {}, "seeds": None, "combine": "product"}
    if args.case and str(args.case).endswith(".toml") and Path(args.case).is_file() \
            and "case" in read_case_dict(args.case)[0]:
        spec.update(read_sweep_file(Path(args.case)))
    vary = dict(spec.get("vary", {}))
    for k, v in parse_vary(args.vary).items():
        if k in vary:
            raise DumpflowError(f"--vary {k}: the sweep file varies it already")
        vary[k] = v
    seeds = args.seeds if args.seeds is not None else spec.get("seeds")
    plan = make_plan(spec["case"], list(spec.get("set", [])) + args.overrides, vary, seeds,
                     args.combine or spec.get("combine", "product"))
    if not plan.vary and plan.seeds is None:
        raise DumpflowError("a sweep needs something to vary: give --vary KEY=V1,V2 or --seeds N")
    out = Path(args.out) if args.out else Path("runs") / f"sweep-{plan.base.get('name', 'case')}"
    plot = [p.strip() for p in args.plot.split(",") if p.strip()] if args.plot else None
    if plan.combine == "zip" and plan.vary:
        parts = [f"{len(next(iter(plan.vary.values())))} values of {', '.join(plan.vary)} together"]
    else:
        parts = [f"{len(v)} {k}" for k, v in plan.vary.items()]
    parts += [f"{len(plan.seeds)} seeds"] if plan.seeds else []
    print(f"[dumpflow] sweep of {plan.case}: {len(plan.members)} members ({' x '.join(parts)}) -> {out}",
          file=sys.stderr)
    try:
        if not args.scheduler_timeout > 0:
            raise DumpflowError(f"--scheduler-timeout {args.scheduler_timeout}: give a positive number of seconds")
        outcome, _ = run_sweep(plan, out, args.scheduler, args.workers, args.force, plot, not args.no_progress,
                               args.scheduler_timeout)
    except SweepInterrupted as e:
        print(f"dumpflow: sweep {e}", file=sys.stderr)
        return 130
    n_ok = len(plan.members) - len(outcome.failed)
    print(f"{n_ok} of {len(plan.members)} members completed ({outcome.skipped} from before) in "
          f"{outcome.wall_time_s:.1f} s" + (f" on the {outcome.where}" if outcome.where else ""))
    for r in outcome.failed:
        print(f"  {r['name']}: {r['status']}: {r['message']}")
    print(f"results in {out}/ (members.csv, results.csv, results.nc"
          + (", statistics.csv, statistics.nc" if plan.seeds else "") + ", figures/)")
    return 0 if not outcome.failed else 1


def _cmd_new(args) -> int:
    import re
    from .case import load_case
    from .case.template import template
    from .output.files import write_atomic
    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", args.name or ""):
        raise DumpflowError(f"new: the name {args.name!r} must be letters, digits, '-', '_' or '.' (it names the file)")
    case = load_case(args.source)
    path = Path(args.out) if args.out else Path(f"{args.name}.toml")
    if path.exists() and not args.force:
        raise DumpflowError(f"new: {path} exists; nothing was written (--force replaces it)")
    text = template(case, args.name, args.source or "hopper")
    from .case.loading import validate_case
    import tomllib
    validate_case(tomllib.loads(text), str(path))          # what we write loads: checked before it is written
    write_atomic(path, text)
    print(f"wrote {path} (from {args.source or 'hopper'}); dumpflow check {path} shows its derived numbers")
    return 0


def _cmd_schema() -> int:
    from .case.schema import Case
    print(json.dumps(Case.model_json_schema(), indent=1))
    return 0


def _cmd_validate(args) -> int:
    from .validate import run_validation
    return run_validation(Path(args.report) if args.report else None, args.cases,
                          Path(args.checks) if args.checks else None)


def _cmd_resume(args) -> int:
    from .case.build import resume_simulation
    from .simulation import Interrupted
    sim = resume_simulation(args.dir, args.overrides, progress=not args.no_progress)
    print(f"[dumpflow] {sim.info.name}: resuming at t = {sim.model.time:.6g} s to {sim.stop_time:g} s "
          f"in {args.dir}", file=sys.stderr)
    try:
        s = sim.run(resume=True)
    except Interrupted:
        print(_interrupted_message(sim, args.dir), file=sys.stderr)
        return 130
    print(f"sim_time_s {s['sim_time_s']:.6g}; outputs in {args.dir}/")
    return 0


def _interrupted_message(sim, out) -> str:
    """What an interrupted run left, truly: the outputs up to now, and the checkpoint if one was written."""
    t = sim.model.time
    if sim.checkpoint_time is not None:
        ck = (f"a checkpoint at t = {sim.checkpoint_time:.6g} s (dumpflow resume {out} continues from it)")
    else:
        ck = "no checkpoint (the run stopped before its first one: run it again)"
    return f"dumpflow: interrupted at t = {t:.6g} s; the outputs up to then and {ck} are in {out}"


def _cmd_report(args) -> int:
    from .plotting.report import write_report
    path = write_report(Path(args.dir))
    print(f"{path}")
    return 0


def _cmd_plot(args) -> int:
    from .case.loading import load_case
    from .plotting.redraw import redraw
    written = redraw(Path(args.dir), load_case)
    print(f"{len(written)} figures in {Path(args.dir) / 'figures'}/")
    return 0


def _cmd_cases() -> int:
    from .case.loading import DEFAULT_CASE, builtin_cases, read_case_dict
    for name, path in builtin_cases().items():
        data, _ = read_case_dict(str(path))
        mark = " (default)" if name == DEFAULT_CASE else ""
        print(f"{name:<20} {data.get('description', '')}{mark}")
    return 0


def _cmd_check(args) -> int:
    from .api import check
    from .output.files import _drop_none
    import tomli_w
    res = check(args.case, args.overrides)
    from .case import load_case
    _warn_unused(args.case, args.overrides, load_case(args.case, args.overrides))
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print("# resolved case (every default filled in); the derived numbers follow as comments, so that\n"
          "# dumpflow check CASE > my.toml writes a case file that loads")
    from .case.unused import without_unused
    print(tomli_w.dumps(_drop_none(without_unused(res["case"], load_case(args.case, args.overrides)))))
    d = res["derived"]
    _comment("derived numbers")
    if "fluid_grid" in d:
        _comment(f"fluid grid            {' x '.join(map(str, d['fluid_grid']))} cells ({d['fluid_cells']}, "
              f"{d['fluid_solid_cells']} solid), smallest {d['fluid_smallest_cell_m']:.4g} m")
        _comment(f"water                 {d['water_volume_m3']:.4g} m^3 (2D: per metre), deepest column "
              f"{d['water_depth_max_m']:.4g} m")
        _comment(f"fluid time step       <= {d['fluid_dt_gravity_wave_s']:.3g} s (gravity wave), "
              f"~{d['fluid_dt_at_free_fall_speed_s']:.3g} s at the free-fall speed of the deepest column, "
              f"max {d['fluid_max_dt_s']:g} s")
        _comment(f"sides                 {', '.join(f'{k} {v}' for k, v in d['fluid_sides'].items())}")
    if "cell_to_particle_diameter" in d:
        _comment(f"coupling              smallest cell = {d['cell_to_particle_diameter']:.2f} particle diameters "
              f"({'fine' if d['cell_size_ok_for_void_fraction'] else 'TOO SMALL'} for the CIC void fraction), "
              f"drag {res['case']['coupling']['drag']['type']}, form {res['case']['coupling']['drag'].get('form', '-')}")
    if "slab_depth_m" in d:
        _comment(f"2D slab               each particle stands for a slab {d['slab_depth_m']:.4g} m deep "
              f"(void fraction rule '{d['void_fraction_rule']}')")
    if "barge_load_m2_per_m" in d:
        _comment(f"barge load            {d['barge_load_m2_per_m']:.4g} m^3 per metre of barge (bulk), "
                 f"{d['barge_load_t_per_m']:.3g} t per metre at a packing of 0.6; keel {d['barge_keel_m']:.4g} m, "
                 f"deck {d['barge_deck_m']:.4g} m above the bed")
        if "slab_depth_m" in d:
            _comment(f"                      {d['mobile_particles']} particles stand for it, each the material of the "
                     f"slab above ({d['slab_depth_m']:.4g} m deep)")
        else:
            _comment(f"                      {d['mobile_particles']} particles, one per "
                     f"{'parcel' if d['coarse_graining'] != 1 else 'grain'}, over the slice "
                     f"{res['case']['barge']['length']:g} m long")
    if "mobile_particles" not in d:
            return _print_cost(d)
    _comment(f"mobile particles      {d['mobile_particles']}" + (
        f" parcels of {d['coarse_graining']:g}^3 grains each ({d['grains']:.4g} grains; particles.coarse_graining)"
        if d["coarse_graining"] != 1 else ""))
    _comment(f"fixed particles       {d['fixed_particles']}")
    _comment(f"DEM time step         {d['dem_dt_s']:.4g} s ({'auto' if d['dem_dt_auto'] else 'set by the case'})")
    _comment(f"  limit               {d['dem_dt_limit_s']:.4g} s, set by {d['dem_dt_limited_by']}")
    _comment(f"  stability bound     {d['dem_dt_stability_bound_s']:.4g} s (single contact) x safety {d['dem_dt_safety']}")
    _comment(f"  contact period      {d['contact_period_s']:.4g} s -> resolution limit {d['dem_dt_resolution_s']:.4g} s")
    _comment(f"  damping ratios      normal {d['damping_ratio_normal']:.2f}, tangential {d['damping_ratio_tangential']:.2f}")
    _comment(f"DEM steps             {d['dem_steps']} ({d['particle_steps']:.3g} particle-steps)")
    _comment(f"neighbour cells       {d['neighbor_cells']} (skin {d['neighbor_skin_m']:.3g} m)")
    return _print_cost(d)


def _comment(text: str) -> None:
    """A line of check's derived numbers, as a TOML comment."""
    print("# " + text)


def _warn_unused(case_arg, overrides, case) -> None:
    from .case.loading import apply_overrides, read_case_dict
    from .case.unused import unused_keys
    raw, _ = read_case_dict(case_arg)
    for key in unused_keys(apply_overrides(raw, overrides), case):
        print(f"[dumpflow] warning: {key} is not used", file=sys.stderr)


def _warn_output_size(d) -> None:
    if d["output_estimate_MB"] > 2000:
        print(f"[dumpflow] warning: the outputs asked for take ~{d['output_estimate_MB'] / 1000:,.1f} GB on disk; "
              f"raise output.paraview_interval / animation_interval or time.output_interval to write less",
              file=sys.stderr)


def _print_cost(d) -> int:
    """The cost lines of check; exit 2 (with the reason) when the case cannot fit the memory."""
    from .case.estimates import refuse_if_too_big
    have = d.get("available_memory_MB")
    _comment(f"memory estimate       {d['memory_estimate_MB']:.1f} MB of arrays (the Python, NumPy and Numba runtime adds "
          f"~150-250 MB){f'; {have:,.0f} MB available' if have else ''}")
    _comment(f"run time estimate     of the order of {d['run_time_estimate_s']:,.0f} s (rough: ~1 us per cell-step, "
          f"~0.25 us per particle-step)")
    _comment(f"output estimate       ~{d['output_estimate_MB']:,.0f} MB on disk")
    _warn_output_size(d)
    try:
        refuse_if_too_big(d)
    except DumpflowError as e:
        print(f"dumpflow: {e}", file=sys.stderr)
        return 2
    return 0


EARLY_WORKER_S = 0.5
"""A run estimated to take at least this [s] starts its figures' process at once where a core is
spare (``plotting.worker.start_beside``): that process is ready 1.1-1.3 s after it starts (its
imports and a throw-away figure, measured), while this one imports nothing more and builds the
model (~0.6 s for the hopper) before the run; a shorter run would wait for it at its end."""


def _cmd_run(args) -> int:
    from .case import build_model, load_case
    from .case.build import build_simulation
    from .simulation import Interrupted
    case = load_case(args.case, args.overrides)
    out = Path(args.out) if args.out else Path("runs") / case.name
    try:
        if out.exists() and not out.is_dir():
            raise DumpflowError(f"--out {out}: exists and is not a folder")
    except OSError as e:                            # a name too long, a path through a file, ...
        raise DumpflowError(f"--out {str(out)[:80]}: not a usable folder ({e.strerror})") from None
    from .output.run_folder import holds_a_run
    if args.seeds is None and not args.force and out.is_dir() and holds_a_run(out):
        raise DumpflowError(f"--out {out} holds a run already (summary.json / case.toml): nothing was changed; "
                            f"--force replaces it, dumpflow resume {out} continues it")
    if args.seeds is not None:
        from .ensemble import describe
        from .sweeps import SweepInterrupted, run_ensemble
        try:
            res = run_ensemble(args.case, args.overrides, args.seeds, out, progress=not args.no_progress,
                               force=args.force)
        except SweepInterrupted as e:
            print(f"dumpflow: ensemble {e}", file=sys.stderr)
            return 130
        for line in describe(res["statistics"]):
            print(line)
        print(f"ensemble of {res['n_members']} in {out}/ (ensemble.json, members.csv, results.csv, seed-*/)")
        for f in res.get("failed", []):
            print(f"  {f['member']}: {f['status']}: {f['message']}")
        return 0 if not res.get("failed") else 1
    _warn_unused(args.case, args.overrides, case)
    from .case.estimates import derived_numbers, refuse_if_too_big
    cost = derived_numbers(case)
    refuse_if_too_big(cost)
    if case.output.figures and cost["run_time_estimate_s"] >= EARLY_WORKER_S:
        # the figures' process imports matplotlib on a spare core while the kernels load and the
        # run goes on: dam-break-obstacle's command 3.47 -> 3.07 s (its one figure drawn there,
        # six alternated pairs, every pair faster; the 2D hopper, which started it after 1 s of
        # run, within the noise)
        from ._numba import threads_for
        from .plotting.worker import start_beside
        start_beside(threads_for(max(cost.get("fluid_cells", 0), cost.get("mobile_particles", 0))))
    model = build_model(case)
    if case.particles is not None:
        dem = model.dem
        what = f"{dem.particles.n_mobile} particles, DEM dt {dem.dt:.3g} s" + (", coupled to the fluid" if case.fluid else "")
    else:
        what = f"fluid grid {model.grid.describe()}"
    print(f"[dumpflow] {case.name}: {what}, t_end {case.time.end:g} s -> {out}", file=sys.stderr)
    print(f"[dumpflow] estimate: ~{cost['memory_estimate_MB'] + 250:,.0f} MB of memory, ~{cost['output_estimate_MB']:,.0f} "
          f"MB of outputs, run time of the order of {cost['run_time_estimate_s']:,.0f} s (rough; dumpflow check shows "
          f"the numbers)", file=sys.stderr)
    _warn_output_size(cost)
    late = sorted(t for t in set(case.output.snapshot_times) | set(case.output.contact_force_times)
                  if t > case.time.end)
    if late:
        print(f"[dumpflow] note: output.snapshot_times / contact_force_times {late} s are after time.end and "
              f"will not be drawn", file=sys.stderr)
    sim = build_simulation(case, out, progress=not args.no_progress, force=args.force, model=model)
    try:
        s = sim.run()
    except Interrupted:
        print(_interrupted_message(sim, out), file=sys.stderr)
        return 130
    _print_results(s)
    _print_outputs(out)
    return 0


def _print_results(s: dict) -> None:
    """The run's main numbers, one per line, rounded, with their units (``output.history.result_rows``)."""
    from .output.history import result_rows
    rows = result_rows(s)
    width = max((len(n) for n, _ in rows), default=0)
    for n, t in rows:
        print(f"{n:<{width}}  {t}")


def _print_outputs(out: Path) -> None:
    """Every output the run wrote."""
    names = ["report.html", "summary.json", "timeseries.csv", "history.h5", "case.toml", "run.log",
             "particles_final.csv", "checkpoint.npz", "snapshots.npz", "frames.npz"]
    have = [n for n in names if (out / n).exists()]
    for folder in ("figures", "paraview"):
        if (out / folder).is_dir():
            have.append(f"{folder}/ ({sum(1 for p in (out / folder).iterdir() if not p.name.startswith('.'))} files)")
    print(f"outputs in {out}/: {', '.join(have)}")


def main(argv: list[str] | None = None) -> int:
    ap = _parser()
    args = ap.parse_args(argv)
    if args.version:
        from . import __version__
        print(__version__)
        return 0
    if args.command is None:
        args = ap.parse_args(["run"] + (argv or []))
    # a single run or a resume keeps what it prints in DIR/run.log (runlog)
    one_run = args.command == "resume" or (args.command == "run" and getattr(args, "seeds", None) is None)
    from .runlog import teed
    with teed() if one_run else contextlib.nullcontext():
        return _dispatch(args)


def console() -> None:
    """The ``dumpflow`` command and ``python -m dumpflow``: ``main``, then the exit.

    When main returns, the command is done and every file it wrote is closed (each written
    atomically or in a with-block; run.log's tee is closed by main).  What remains is the
    interpreter tearing down its modules and arrays (NumPy, Numba, matplotlib, h5py): ~0.6 s of
    the 2D hopper's command on this 2-core machine, which nobody waits for.  The exit handlers
    still run (they join threads and close what registered itself); only the teardown after
    them is skipped, and an idle figure worker is ended rather than torn down (``worker.stop``;
    a caller of ``main`` in Python keeps it for its next run).  An exception or Ctrl-C leaving
    main exits the ordinary way."""
    import atexit
    code = main()
    worker = sys.modules.get("dumpflow.plotting.worker")     # loaded only where figures were drawn
    if worker is not None:
        worker.stop()
    sys.stdout.flush()
    sys.stderr.flush()
    atexit._run_exitfuncs()
    os._exit(code or 0)


def _dispatch(args) -> int:
    try:
        if getattr(args, "threads", None) is not None:
            from ._numba import request_threads
            request_threads(args.threads)
        if args.command == "cases":
            return _cmd_cases()
        if args.command == "check":
            return _cmd_check(args)
        if args.command == "plot":
            return _cmd_plot(args)
        if args.command == "report":
            return _cmd_report(args)
        if args.command == "resume":
            return _cmd_resume(args)
        if args.command == "validate":
            return _cmd_validate(args)
        if args.command == "sweep":
            return _cmd_sweep(args)
        if args.command == "new":
            return _cmd_new(args)
        if args.command == "schema":
            return _cmd_schema()
        return _cmd_run(args)
    except SimulationDiverged as e:
        print(f"dumpflow: {e}", file=sys.stderr)
        return 3
    except DumpflowError as e:
        print(f"dumpflow: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("dumpflow: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
