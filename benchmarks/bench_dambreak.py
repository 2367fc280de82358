"""Free-surface benchmark beside OpenFOAM's interFoam, in the same job.

    python benchmarks/bench_dambreak.py [--repeat 3] [--no-peer]

1. Speed: ``dam-break-obstacle`` (interFoam's laminar damBreak tutorial: same
   geometry, mesh of 2268 cells, fluids, 1 s) beside the tutorial itself,
   verbatim and without its per-step sampling, via
   ``../shared/peers/run_dambreak.sh`` (one core).  Wall time of the whole
   command (dumpflow: a warm Numba cache; the compile is a one-off per
   install), cell-steps per second, peak memory, and the ratio.
2. Accuracy: the same mesh without the obstacle, 0.3 s, both codes; the
   surge front Z = x/a against Martin & Moyce (1952) fig. 3 at equal
   T = t sqrt(2 g / a), a = 0.1461 m: mean and largest |Z - Z_MM|.
Prints figures and ratios; asserts nothing (machines here are shared and noisy).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from dumpflow._bytecode import compile_package

HERE = Path(__file__).resolve().parent
PEERS = HERE.parent.parent / "shared" / "peers"
A = 0.1461
G = 9.81
# Martin & Moyce (1952) fig. 3, n^2 = 2, a = 2.25 in, as the peer script uses it
MM = np.array([[0.832, 1.217], [1.219, 1.474], [1.997, 2.292], [2.547, 2.995], [3.345, 4.134], [4.034, 4.944]])


def timed(cmd, env=None, cwd=None):
    """(returncode, output, wall [s], peak RSS [MB]) of a command under /usr/bin/time -v."""
    with tempfile.NamedTemporaryFile(suffix=".time") as tf:
        r = subprocess.run(["/usr/bin/time", "-v", "-o", tf.name] + cmd, capture_output=True, text=True,
                           env=env, cwd=cwd)
        txt = Path(tf.name).read_text()
    wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", txt)
    h, m, s = wall.groups()
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", txt)
    return r.returncode, r.stdout + r.stderr, int(h or 0) * 3600 + int(m) * 60 + float(s), int(rss.group(1)) / 1024


def run_dumpflow(out, extra=()):
    cmd = [sys.executable, "-m", "dumpflow", "run", "dam-break-obstacle", "--out", str(out), "--no-progress", "--force",
           *sum((["--set", e] for e in extra), [])]
    code, log, wall, rss = timed(cmd, env=dict(os.environ, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1"))
    if code != 0:
        raise SystemExit(f"dumpflow failed:\n{log}")
    s = json.loads((out / "summary.json").read_text())
    return {"wall_s": wall, "solver_s": s["wall_time_s"], "steps": s["fluid_steps"], "cells": s["fluid_cells"],
            "rss_mb": rss, "us_per_cell_step": 1e6 * s["wall_time_s"] / (s["fluid_steps"] * s["fluid_cells"]),
            "phases": s["phase_us_per_cell_step"], "summary": s}


def run_interfoam(name, peers_out, *opts):
    env = dict(os.environ, PEERS_OUT=str(peers_out))
    code, log, wall, rss = timed(["bash", str(PEERS / "run_dambreak.sh"), name, *opts], env=env)
    if code != 0:
        raise SystemExit(f"interFoam failed ({name}):\n{log[-2000:]}")
    line = (Path(peers_out) / "of" / name / "summary.txt").read_text()
    cells = int(re.search(r"cells=(\d+)", line).group(1))
    steps = int(re.search(r"steps=(\d+)", line).group(1))
    exe = float(re.search(r"ExecutionTime = ([\d.]+)", line).group(1))
    tm = Path(peers_out) / "of" / name / "time.txt"
    solver_wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", tm.read_text()).groups()
    sw = int(solver_wall[0] or 0) * 3600 + int(solver_wall[1]) * 60 + float(solver_wall[2])
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", tm.read_text()).group(1)) / 1024
    return {"wall_s": sw, "exec_s": exe, "cells": cells, "steps": steps, "rss_mb": rss,
            "us_per_cell_step": 1e6 * sw / (cells * steps), "front": Path(peers_out) / "of" / name / "front.txt"}


def front_error(T, Z):
    """(mean |dZ|, max |dZ|, mean dZ) against MM fig. 3 at the experiment's T within the run."""
    pts = MM[MM[:, 0] <= T[-1]]
    dz = np.interp(pts[:, 0], T, Z) - pts[:, 1]
    return float(np.abs(dz).mean()), float(np.abs(dz).max()), float(dz.mean())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed runs of each code (the fastest is kept)")
    ap.add_argument("--no-peer", action="store_true", help="dumpflow only")
    args = ap.parse_args()
    compile_package()           # dumpflow as a user's install runs it (dumpflow._bytecode)
    work = Path(tempfile.mkdtemp(prefix="bench_dambreak_"))
    run_dumpflow(work / "warm", ["time.end=0.01"])                   # fills the Numba cache
    ours = min((run_dumpflow(work / f"df{i}") for i in range(args.repeat)), key=lambda r: r["wall_s"])
    print(f"dumpflow  dam-break-obstacle: {ours['cells']} cells, {ours['steps']} steps, wall {ours['wall_s']:.2f} s "
          f"(solver {ours['solver_s']:.2f} s), {ours['us_per_cell_step']:.2f} us/cell-step, {ours['rss_mb']:.0f} MB")
    print("  phases [us/cell-step]: " + ", ".join(f"{k} {v:.3f}" for k, v in ours["phases"].items()))
    df_noobst = run_dumpflow(work / "df_noobst", ["fluid.obstacles=[]", "time.end=0.3", "time.output_interval=0.01"])
    import csv
    rows = list(csv.DictReader((work / "df_noobst" / "timeseries.csv").open()))
    T = np.array([float(r["t_s"]) for r in rows]) * np.sqrt(2 * G / A)
    Z = np.array([float(r["front_x_m"]) for r in rows]) / A
    e_ours = front_error(T, Z)
    print(f"dumpflow  no obstacle, 0.3 s: front vs MM fig. 3: mean |dZ| {e_ours[0]:.3f}, max {e_ours[1]:.3f}, "
          f"mean dZ {e_ours[2]:+.3f}")
    if args.no_peer:
        return
    peers_out = work / "peers"
    tut = min((run_interfoam("tutorial", peers_out) for _ in range(args.repeat)), key=lambda r: r["wall_s"])
    tns = min((run_interfoam("tutorial_nosampling", peers_out, "--no-sampling") for _ in range(args.repeat)),
              key=lambda r: r["wall_s"])
    for name, r in (("tutorial", tut), ("no sampling", tns)):
        print(f"interFoam {name}: {r['cells']} cells, {r['steps']} steps, wall {r['wall_s']:.2f} s "
              f"(ExecutionTime {r['exec_s']:.2f} s), {r['us_per_cell_step']:.2f} us/cell-step, {r['rss_mb']:.0f} MB")
        print(f"  ratio interFoam / dumpflow wall: {r['wall_s'] / ours['wall_s']:.2f} "
              f"(solver only: {r['exec_s'] / ours['solver_s']:.2f}); memory {r['rss_mb'] / ours['rss_mb']:.2f}")
    nob = run_interfoam("r1_noobst", peers_out, "--no-obstacle", "--no-sampling", "--end-time", "0.3",
                        "--write-interval", "0.01")
    data = [ln.split() for ln in nob["front"].read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    Tf = np.array([float(d[1]) for d in data])
    Zf = np.array([float(d[3]) for d in data])
    e_of = front_error(Tf, Zf)
    print(f"interFoam no obstacle, 0.3 s: front vs MM fig. 3: mean |dZ| {e_of[0]:.3f}, max {e_of[1]:.3f}, "
          f"mean dZ {e_of[2]:+.3f}")
    print(f"front: dumpflow {'no farther' if e_ours[0] <= e_of[0] + 1e-9 else 'FARTHER'} from Martin & Moyce "
          f"than interFoam (mean |dZ| {e_ours[0]:.3f} vs {e_of[0]:.3f})")


if __name__ == "__main__":
    main()
