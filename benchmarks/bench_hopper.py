"""The paper's hopper case: wall time per simulated second and its split by phase.

    python benchmarks/bench_hopper.py [--case hopper|hopper-3d] [--end 1.0] [--set KEY=VALUE ...]

Runs ``dumpflow run hopper`` (a warm Numba cache: a short run first; ``--set settle.reuse=false``
to settle in the measured run, else a bed kept by an earlier run is poured in) and
prints the wall time per simulated second, the phases' shares (DEM,
coupling, momentum, pressure, VOF, turbulence, properties) from
summary.json, the DEM sub-steps per fluid step, what limited the fluid step,
and the peak memory.  Targets: ``hopper`` (issue 4) 1.0 s simulated in under
60 s on the 2-core machine; ``hopper-3d`` (issue 6) under 10 minutes within a
few GiB.  It asserts nothing.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from dumpflow._bytecode import compile_package


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="hopper", choices=["hopper", "hopper-3d"])
    ap.add_argument("--end", type=float, default=1.0)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args()
    compile_package()           # dumpflow as a user's install runs it (dumpflow._bytecode)
    work = Path(tempfile.mkdtemp(prefix="bench_hopper_"))
    base = [sys.executable, "-m", "dumpflow", "run", args.case, "--no-progress", "--force"]
    subprocess.run(base + ["--out", str(work / "warm"), "--set", "time.end=0.02", "--set", "settle.max_time=0.05"],
                   check=True, capture_output=True)
    extra = sum((["--set", o] for o in args.overrides), [])
    with tempfile.NamedTemporaryFile(suffix=".time") as tf:
        r = subprocess.run(["/usr/bin/time", "-v", "-o", tf.name] + base +
                           ["--out", str(work / "run"), "--set", f"time.end={args.end}"] + extra,
                           capture_output=True, text=True)
        txt = Path(tf.name).read_text()
    if r.returncode != 0:
        raise SystemExit(r.stderr[-2000:])
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", txt).group(1)) / 1024
    s = json.loads((work / "run" / "summary.json").read_text())
    settle = s.get("settle", {})
    how = "the bed kept by an earlier run poured in" if settle.get("reused") else "settled in this run"
    print(f"{args.case}, {args.end} s simulated: wall {s['wall_time_s']:.1f} s (settling stage included: "
          f"{settle.get('settle_time_s', 0):.2f} s simulated, {how}, {settle.get('wall_time_s', 0):.2f} s), "
          f"{s['wall_time_per_simulated_s']:.1f} s per simulated s, peak memory {rss:.0f} MB")
    print(f"  {s['n_particles']} beads + {s['n_fixed_particles']} fixed; "
          f"fluid steps {s['fluid_steps']} ({s['fluid_grid']} cells), DEM steps {s['dem_steps']} "
          f"({s['dem_substeps_per_fluid_step']:.1f} per fluid step), last fluid step limited by {s['fluid_dt_limited_by']}")
    ph = s["phase_us_per_cell_step"]
    tot = sum(ph.values())
    cells, steps = s["fluid_cells"], s["fluid_steps"]
    for k, v in sorted(ph.items(), key=lambda kv: -kv[1]):
        print(f"  {k:<14} {v * cells * steps / 1e6:7.2f} s  {100 * v / tot:5.1f} %")


if __name__ == "__main__":
    main()
