"""Every speed target of issue 12 in one command, one table: case, dumpflow, peer, ratio, target, met.

    python benchmarks/run_all.py [--quick] [--no-peer] [--no-load] [--suite]

Rows (each figure measured in this job, on this machine; a peer beside us in the same job):

* ``hopper`` 2D, 1 s, markers and figures on: run time (summary ``wall_time_s``: settling,
  the run and the writers during it) and the whole command (start-up and the final files
  included), a warm Numba cache; once settling (``settle.reuse = false``), then with the bed an
  earlier run kept (``simulation.settled``), as a repeated run is.  Targets: run <= 2 s (goal
  1 s), command <= 4 s.
* ``hopper`` beside one CPU-bound process (a Python busy loop): slowdown <= 2.2x.
* ``hopper`` and ``hopper-3d`` again with ``dem.dashpot = "exponential"`` (the DEM step ~6x
  longer, restitution changed: ``particles/dashpot.py``) and ``"exponential-tangential"`` (the
  step ~2x longer, the normal dashpot the explicit one), and ``settle-box`` with the first: the time
  to settle 1 s against LIGGGHTS's at its 1e-5 s step (no target: another step, another bed).
* ``hopper-3d``, 1 s: run time <= 30 s (``--quick``: 0.2 s simulated, scaled).
* ``settle-box`` (6,100 beads) and ``settle-slab`` (660), 1 s, one core each, against LIGGGHTS
  3.8 with contacts that never pull (``benchmarks/bench_settle.py``, ``../shared/peers``):
  particle-steps/s ratio >= 1.5 and >= 2 (settle-slab the faster of three runs of each; settle-box
  LIGGGHTS between two runs of ours, our slower counted), and the settled bed (h99, solid
  fraction) beside it.
* ``dam-break-obstacle``: whole command against interFoam's own process on the tutorial
  (``benchmarks/bench_dambreak.py``), the fastest of three runs of each: ratio >= 4; and beside
  one busy process: slowdown <= 2.2x.
* ``--suite``: the default test suite on 2 cores, quiet and beside one CPU-bound process: <= 3 min.

It asserts nothing: the machine is shared, the numbers mean something only on a quiet one
(``uptime`` is printed first, and with each row the CPU time the host stole from this virtual
machine while it was measured, ``steal`` in /proc/stat, listed again after the table).  The table
is printed as Markdown, for README.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from dumpflow._bytecode import compile_package

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
OTHER_DASHPOTS = ("exponential", "exponential-tangential")   # the hopper rows again with each


def command(args, env=None):
    """(wall [s], summary) of a ``dumpflow run`` command."""
    out = Path(args[args.index("--out") + 1])
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "dumpflow", *args, "--no-progress", "--force"], capture_output=True,
                       text=True, env=env)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"dumpflow {' '.join(args)} failed:\n{r.stderr[-2000:]}")
    return wall, json.loads((out / "summary.json").read_text())


class Busy:
    """One CPU-bound process beside the measurement."""

    def __enter__(self):
        self.p = subprocess.Popen([sys.executable, "-c", "while True: pass"])
        return self

    def __exit__(self, *exc):
        self.p.kill()
        self.p.wait()


def steal_s() -> float | None:
    """CPU time [s] the host has taken from this machine's cores since boot (``steal`` in /proc/stat;
    None where there is none).  On 2026-12-21 it took up to 12 s of a 15 s hopper command."""
    try:
        with open("/proc/stat") as f:
            return int(f.readline().split()[8]) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


STEAL: list = []          # (case, what, steal [s] while the row was measured)
_since = [steal_s()]


def row(rows, case, what, ours, peer, ratio, target, met):
    """One row of the table, printed at once (a later row that fails loses none before it), with the
    CPU time the host stole while it was measured (since the row before)."""
    rows.append((case, what, ours, peer, ratio, target, "" if met is None else "met" if met else "**missed**"))
    now = steal_s()
    stolen = None if now is None or _since[0] is None else now - _since[0]
    _since[0] = now
    STEAL.append((case, what, stolen))
    print("| " + " | ".join(rows[-1]) + " |" + ("" if stolen is None else f"  (host steal {stolen:.1f} s)"), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs (3D 0.2 s, settling 0.2 s)")
    ap.add_argument("--no-peer", action="store_true", help="skip LIGGGHTS and interFoam")
    ap.add_argument("--no-load", action="store_true", help="skip the runs beside a busy process")
    ap.add_argument("--suite", action="store_true", help="also time the test suite, quiet and loaded")
    ap.add_argument("--only", nargs="+", choices=["hopper", "hopper-3d", "settle", "dam-break"],
                    default=["hopper", "hopper-3d", "settle", "dam-break"], help="which rows to measure")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="dumpflow-bench-all-"))
    print(f"# {time.strftime('%Y-%m-%d %H:%M')}, {os.cpu_count()} cores; uptime: "
          f"{subprocess.run(['uptime'], capture_output=True, text=True).stdout.strip()}")
    compile_package()
    print("(dumpflow's bytecode written first, as `pip install .` leaves it: where PYTHONDONTWRITEBYTECODE is set, "
          "every command compiled the package's sources again, ~0.4 s; dumpflow._bytecode)")
    print("(each row as it is measured; the whole table at the end)", flush=True)
    rows = []
    # warm the Numba cache (the first run after an install compiles, about a minute), for both
    # dashpots: each is its own compiled kernel, and a cold one put ~20 s of compiling into the
    # exponential rows' run times (2026-12-20: hopper 25.3 s, settle-box 32.9 s, hopper-3d 62 s)
    for dashpot in ("explicit",) + OTHER_DASHPOTS:
        command(["run", "hopper", "--out", str(work / "warm"), "--set", "time.end=0.02", "--set", "settle.max_time=0.05",
                 "--set", f"dem.dashpot={dashpot}"])

    if "hopper" in args.only:
        hopper_rows(rows, work, args)
    if "hopper-3d" in args.only:
        hopper_3d_rows(rows, work, args)
    if "settle" in args.only:
        settle_rows(rows, work, args)
    if "dam-break" in args.only:
        dam_break_rows(rows, work, args)
    if args.suite:
        suite_rows(rows)
    print("\n| case | what | dumpflow | peer | ratio | target | |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    if any(st is not None for _, _, st in STEAL):
        print("\nCPU time the host stole (both cores) while each row was measured: "
              + "; ".join(f"{c}, {w}: {st:.1f} s" for c, w, st in STEAL if st is not None))


def hopper_rows(rows, work, args):
    # a run that settles (settle.reuse = false), then the runs an engineer repeats: the bed kept
    # by an earlier run of the same particles poured in (``simulation.settled``, the same to the bit)
    wall_s, ss = command(["run", "hopper", "--out", str(work / "hopper-settles"), "--set", "settle.reuse=false"])
    row(rows, "hopper 2D, 1 s, settling", "run time (markers, figures on); whole command",
        f"{ss['wall_time_s']:.1f} s ({ss['settle']['wall_time_s']:.1f} s settling); {wall_s:.1f} s", "", "",
        "<= 2 s (goal 1 s); <= 4 s", ss["wall_time_s"] <= 2.0 and wall_s <= 4.0)
    wall, s = kept_bed_run(["run", "hopper", "--out", str(work / "hopper")])
    quiet = wall
    row(rows, "hopper 2D, 1 s, the bed kept", "run time (markers, figures on)", f"{s['wall_time_s']:.1f} s", "", "",
        "<= 2 s (goal 1 s)", s["wall_time_s"] <= 2.0)
    row(rows, "hopper 2D, 1 s, the bed kept", "whole command", f"{wall:.1f} s", "", "", "<= 4 s", wall <= 4.0)
    if not args.no_load:
        with Busy():
            wall_l, _ = command(["run", "hopper", "--out", str(work / "hopper-loaded")])
        row(rows, "hopper 2D, 1 s, the bed kept", "whole command beside one busy process", f"{wall_l:.1f} s", "",
            f"{wall_l / quiet:.2f}x slower", "<= 2.2x", wall_l / quiet <= 2.2)
    for dashpot in OTHER_DASHPOTS:
        wall_e, se = kept_bed_run(["run", "hopper", "--out", str(work / f"hopper-{dashpot}"),
                                   "--set", f"dem.dashpot={dashpot}"])
        row(rows, f"hopper 2D, 1 s, {dashpot} dashpot, the bed kept", "run time; whole command",
            f"{se['wall_time_s']:.1f} s; {wall_e:.1f} s", "", f"DEM step {se['dem_dt_s']:.2e} s", "<= 2 s; <= 4 s",
            se["wall_time_s"] <= 2.0 and wall_e <= 4.0)


def kept_bed_run(args):
    """(wall, summary) of a run that poured in a kept bed: run again when the first settled
    (no bed of these particles was kept yet; it keeps one)."""
    wall, s = command(args)
    if not s["settle"]["reused"]:
        wall, s = command(args)
    return wall, s


def hopper_3d_rows(rows, work, args):
    for dashpot in ("explicit",) + OTHER_DASHPOTS:
        command(["run", "hopper-3d", "--out", str(work / "warm3"), "--set", "time.end=0.01",
                 "--set", "settle.max_time=0.01", "--set", "output.paraview_interval=0",
                 "--set", f"dem.dashpot={dashpot}"])
    end3 = 0.2 if args.quick else 1.0
    # settling (its time said) and the bed kept: the settle stage's time is not scaled with end3
    scaled = " (scaled)" if end3 != 1.0 else ""
    for reuse, label in ((False, "settling"), (True, "the bed kept")):
        _, s3 = (kept_bed_run if reuse else command)(
            ["run", "hopper-3d", "--out", str(work / f"hopper-3d-{reuse}"), "--set", f"time.end={end3}",
             "--set", "output.paraview_interval=0", "--set", f"settle.reuse={str(reuse).lower()}"])
        st = s3["settle"]["wall_time_s"]
        per_s = st + (s3["wall_time_s"] - st) / end3
        row(rows, f"hopper-3d ({end3:g} s), {label}", "run time per simulated s" + scaled,
            f"{per_s:.0f} s ({st:.1f} s settling)", "", "", "<= 30 s", per_s <= 30.0)
    for dashpot in OTHER_DASHPOTS:
        _, s3e = kept_bed_run(["run", "hopper-3d", "--out", str(work / f"hopper-3d-{dashpot}"),
                               "--set", f"time.end={end3}", "--set", "output.paraview_interval=0",
                               "--set", f"dem.dashpot={dashpot}"])
        st = s3e["settle"]["wall_time_s"]
        per_e = st + (s3e["wall_time_s"] - st) / end3
        row(rows, f"hopper-3d ({end3:g} s), {dashpot} dashpot, the bed kept", "run time per simulated s" + scaled,
            f"{per_e:.0f} s", "", f"DEM step {s3e['dem_dt_s']:.2e} s", "<= 30 s", per_e <= 30.0)



def settle_rows(rows, work, args):
    import bench_settle as bs
    end = 0.2 if args.quick else 1.0
    for case, target in (("settle-box", 1.5), ("settle-slab", 2.0)):
        # settle-slab's runs are seconds long: the faster of three for each code (its ratio was
        # 1.36, 1.60, 1.34 in three jobs of one day with one run each).  settle-box's runs are ~2 min
        # each: LIGGGHTS once, between two runs of ours, and the ratio of our slower run, with both
        # ratios printed (one run each, minutes apart, gave 1.26-2.05 from job to job on 2026-12-21,
        # while alternated runs of two builds of ours agreed within 7 %).
        if case == "settle-slab":
            ours = max((bs.run_dumpflow(case, end, work / f"{case}-{i}") for i in range(3)), key=lambda r: r["rate"])
            peers = [] if args.no_peer else [bs.run_liggghts(case, end, "on", work / f"peers-{i}") for i in range(3)]
            ours_all = [ours]
        else:
            first = bs.run_dumpflow(case, end, work / f"{case}-0")
            peers = [] if args.no_peer else [bs.run_liggghts(case, end, "on", work / "peers-0")]
            ran = any(p is not None for p in peers)        # LIGGGHTS installed and it ran
            ours_all = [first] + ([bs.run_dumpflow(case, end, work / f"{case}-1")] if ran else [])
            ours = min(ours_all, key=lambda r: r["rate"])
        peer = max((p for p in peers if p is not None), key=lambda r: r["rate"], default=None)
        if peer is None:
            row(rows, f"{case} ({end:g} s)", "particle-steps/s, one core", f"{ours['rate']:.3g}",
                "LIGGGHTS not run", "", f">= {target}x", False)
            continue
        ratio = ours["rate"] / peer["rate"]
        each = ", ".join(f"{r['rate'] / peer['rate']:.2f}" for r in ours_all)
        both = "" if len(ours_all) == 1 else f" (runs before and after LIGGGHTS: {each})"
        row(rows, f"{case} ({end:g} s)", "particle-steps/s, one core", f"{ours['rate']:.3g}",
            f"LIGGGHTS {peer['rate']:.3g}", f"{ratio:.2f}{both}", f">= {target}x", ratio >= target)
        row(rows, f"{case} ({end:g} s)", "settled bed h99 [m], solid fraction",
            f"{ours['h99']:.4f}, {ours['phi']:.3f}", f"{peer['h99']:.4f}, {peer['phi']:.3f}",
            f"dh {1e3 * (ours['h99'] - peer['h99']):+.1f} mm", "the same bed", abs(ours['h99'] - peer['h99']) < 2e-3)
        if case == "settle-box":
            bs.run_dumpflow(case, 0.01, work / f"{case}-exponential", ["dem.dashpot=exponential", "dem.dt=auto"])  # warm
            ex = bs.run_dumpflow(case, end, work / f"{case}-exponential", ["dem.dashpot=exponential", "dem.dt=auto"])
            peer_wall = bs.COUNT[case] * (end / 1e-5) / peer["rate"]
            row(rows, f"{case} ({end:g} s), exponential dashpot", "wall time to settle; bed h99 [m], solid fraction",
                f"{ex['wall_s']:.1f} s (step {ex['dt']:.2e} s); {ex['h99']:.4f}, {ex['phi']:.3f}",
                f"LIGGGHTS {peer_wall:.1f} s (step 1e-5 s)", f"{peer_wall / ex['wall_s']:.2f}", "(none: another step)",
                None)



def dam_break_rows(rows, work, args):
    import bench_dambreak as bd
    # the fastest of three for each code, as bench_dambreak does: one run each moved the ratio by
    # ~0.3 between jobs (a 3 s command is one busy second away from another ratio)
    ours = min((bd.run_dumpflow(work / f"dam-break-obstacle-{i}") for i in range(3)), key=lambda r: r["wall_s"])
    if not args.no_load:
        with Busy():
            loaded = bd.run_dumpflow(work / "dam-break-obstacle-loaded")
        row(rows, "dam-break-obstacle", "whole command beside one busy process", f"{loaded['wall_s']:.2f} s", "",
            f"{loaded['wall_s'] / ours['wall_s']:.2f}x slower", "<= 2.2x", loaded["wall_s"] / ours["wall_s"] <= 2.2)
    if args.no_peer:
        row(rows, "dam-break-obstacle", "whole command", f"{ours['wall_s']:.2f} s", "interFoam not run", "",
            ">= 4x", False)
    else:
        try:
            peer = min((bd.run_interfoam(f"damBreak-bench-{i}", work / "peers") for i in range(3)),
                       key=lambda r: r["wall_s"])
        except SystemExit as e:           # not installed, or its tutorial missing: say so, keep the table
            print(e, file=sys.stderr)
            row(rows, "dam-break-obstacle", "whole command", f"{ours['wall_s']:.2f} s",
                "interFoam failed (see above)", "", ">= 4x", False)
            return
        ratio = peer["wall_s"] / ours["wall_s"]
        row(rows, "dam-break-obstacle", "whole command vs interFoam's process", f"{ours['wall_s']:.2f} s",
            f"interFoam {peer['wall_s']:.2f} s", f"{ratio:.2f}", ">= 4x", ratio >= 4.0)



def suite_rows(rows):
    """The default suite's wall time, quiet and beside one busy process; a suite that fails is
    timed all the same but said so, and counts as missed (its time is not the passing suite's)."""
    repo = HERE.parent
    for label, ctx in (("quiet", None), ("beside one busy process", Busy)):
        t0 = time.perf_counter()
        with ctx() if ctx is not None else contextlib.nullcontext():
            r = subprocess.run([sys.executable, "-m", "pytest", "-q"], cwd=repo, capture_output=True, text=True)
        t = time.perf_counter() - t0
        tail = (r.stdout.strip().splitlines() or ["no output"])[-1]
        what = f"{t / 60:.1f} min" if r.returncode == 0 else f"{t / 60:.1f} min, FAILED ({tail})"
        row(rows, "test suite", label, what, "", "", "<= 3 min", r.returncode == 0 and t <= 180)


if __name__ == "__main__":
    main()
