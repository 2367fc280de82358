"""A million particles and a million cells on one machine (issue 15, item 3).

    python benchmarks/bench_million.py [--particles 1000000] [--cells 100] [--steps 3]

A 3D box 1 m x 1 m x 1 m of water 0.8 m deep on a grid of cells^3 cells (1 cm at 100), with
``particles`` glass beads of 5 mm on a lattice (``insertion.type = "lattice"``) in a block on its
floor, released to settle in the water, coupled two ways, k-epsilon.  It runs ``steps`` fluid
steps of 1 ms (25 DEM sub-steps each), and prints what dumpflow check predicted for the memory,
the peak resident memory measured (/usr/bin/time), memory per particle and per cell, and the
rates: particle-steps/s (DEM) and cell-steps/s (fluid) from summary.json.  It asserts nothing;
the target is that the prediction is within 20 % of the measurement.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import tomli_w

from dumpflow._bytecode import compile_package


def case(n: int, cells: int, steps: int) -> dict:
    d = 0.005
    a = 1.05 * d
    side = 0.98
    per_layer = int(side / a) ** 2
    height = (n / per_layer + 1) * a + 2 * d
    return {
        "name": "million", "dimension": 3, "metrics": [],
        "domain": {"lower": [0, 0, 0], "upper": [1.0, 1.0, 1.0]},
        "particles": {"count": n, "diameter": d, "density": 2500.0,
                      "insertion": {"type": "lattice", "lower": [0.01, 0.0, 0.01], "upper": [0.99, height, 0.99],
                                    "spacing": a, "seed": 1}},
        "walls": [{"type": "box", "lower": [0, 0, 0], "upper": [1.0, 1.0, 1.0], "open": ["+y"]}],
        "fluid": {"grid": {"cells": [cells, cells, cells]}, "water": [{"type": "level", "level": 0.8}],
                  "max_dt": 0.001},
        "time": {"end": 0.001 * steps, "output_interval": 0.001},
        "output": {"figures": False, "paraview_interval": 0, "animation_interval": 0, "checkpoint_interval": 0},
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--particles", type=int, default=1_000_000)
    ap.add_argument("--cells", type=int, default=100)
    ap.add_argument("--steps", type=int, default=3)
    args = ap.parse_args()
    compile_package()           # dumpflow as a user's install runs it (dumpflow._bytecode)
    work = Path(tempfile.mkdtemp(prefix="bench_million_"))
    path = work / "million.toml"
    path.write_text(tomli_w.dumps(case(args.particles, args.cells, args.steps)))
    chk = subprocess.run([sys.executable, "-m", "dumpflow", "check", str(path)], capture_output=True, text=True)
    if chk.returncode != 0:
        sys.exit(chk.stderr)
    predicted = float(re.search(r"memory estimate\s+([\d.,]+) MB of arrays", chk.stdout).group(1).replace(",", ""))
    runtime = re.search(r"adds ~(\d+)-(\d+) MB", chk.stdout)
    with tempfile.NamedTemporaryFile(suffix=".time") as tf:
        r = subprocess.run(["/usr/bin/time", "-v", "-o", tf.name, sys.executable, "-m", "dumpflow", "run", str(path),
                            "--no-progress", "--force", "--out", str(work / "run")], capture_output=True, text=True)
        txt = Path(tf.name).read_text()
    if r.returncode != 0:
        sys.exit(r.stderr[-3000:])
    s = json.loads((work / "run" / "summary.json").read_text())
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", txt).group(1)) / 1024
    wall = re.search(r"Elapsed \(wall clock\) time.*: (.*)", txt).group(1)
    base = 0.5 * (int(runtime.group(1)) + int(runtime.group(2))) if runtime else 200.0
    n, c = s["n_particles"], s.get("fluid_cells", args.cells ** 3)
    print(f"{n:,} particles, {c:,} cells, {s['dem_steps']} DEM steps, {s.get('fluid_steps')} fluid steps; command {wall}")
    print(f"memory: dumpflow check predicts {predicted:,.0f} MB of arrays (+ ~{base:.0f} MB of runtime) = "
          f"{predicted + base:,.0f} MB; measured peak {rss:,.0f} MB: {(predicted + base) / rss - 1:+.1%}")
    print(f"  per particle and cell (measured peak less the runtime, shared in the arrays' proportion): "
          f"{(rss - base) * 1e6 / (n + c):,.0f} B per (particle + cell)")
    print(f"rates: {s.get('particle_steps_per_s', 0):.3g} particle-steps/s, {s.get('cell_steps_per_s', 0):.3g} "
          f"cell-steps/s (run {s['wall_time_s']:.1f} s)")


if __name__ == "__main__":
    main()
