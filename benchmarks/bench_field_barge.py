"""The field-scale barge (issue 15, item 4): a real load of gravel, coarse-grained, 2D and 3D.

    python benchmarks/bench_field_barge.py [--only 2d 3d] [--out DIR]

The default barge (case/barge.py: a ~400 m^3 split hopper, 7.8 m beam, 2.4 m draught) carries
8.2 m^3 of load per metre of hold; its hold is 32 m long: 262 m^3 (bulk) of gravel, d = 20 mm,
2650 kg/m^3, in 10 m of water, dumped by opening the halves 15 deg in 10 s, 30 s simulated.

* 2D: parcels of k = 7.5 (0.15 m, 7.5^3 = 422 grains of 20 mm each in 3D terms; in 2D each stands
  for the material of its slab), 381 of them;
* 3D: the whole 32 m hold between mirror bulkheads, parcels of k = 15 (0.3 m, 3,375 grains
  each): ~11,100 parcels for ~3.7e7 grains, hull rows of 0.3 m, 0.6 m fluid cells.

It prints the run time, the cloud's largest descent speed, the mound's footprint, height and
porosity, the water's conservation, and copies the snapshots and cloud figures next to README
(docs/images/barge_field_*.png).  Peak memory from /usr/bin/time.  It asserts nothing.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from dumpflow._bytecode import compile_package

ROOT = Path(__file__).resolve().parents[1]
RUNS = {
    "2d": ["barge.diameter=0.02", "barge.coarse_graining=7.5"],
    "3d": ["dimension=3", "barge.diameter=0.02", "barge.coarse_graining=15", "barge.length=32",
           "fluid.grid.cell_size=0.6", "output.paraview_interval=2", "output.animation_interval=0.5",
           "gauges=[{name='R10', x=10.0}]"],
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="*", default=list(RUNS))
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    compile_package()           # dumpflow as a user's install runs it (dumpflow._bytecode)
    work = Path(args.out or tempfile.mkdtemp(prefix="bench_barge_"))
    for name in args.only:
        out = work / name
        cmd = [sys.executable, "-m", "dumpflow", "run", "barge", "--no-progress", "--force", "--out", str(out)]
        for o in RUNS[name]:
            cmd += ["--set", o]
        with tempfile.NamedTemporaryFile(suffix=".time") as tf:
            r = subprocess.run(["/usr/bin/time", "-v", "-o", tf.name] + cmd, capture_output=True, text=True)
            txt = Path(tf.name).read_text()
        if r.returncode != 0:
            print(r.stderr[-2000:])
            continue
        s = json.loads((out / "summary.json").read_text())
        rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", txt).group(1)) / 1024
        wall = re.search(r"Elapsed \(wall clock\) time.*: (.*)", txt).group(1)
        m, c = s.get("mound", {}), s.get("cloud", {})
        cg = s.get("coarse_graining", {})
        print(f"{name}: {s['n_particles']:,} parcels ({cg.get('grains', 0):.3g} grains of {cg.get('grain_diameter_m', 0):g} m), "
              f"{s.get('n_fixed_particles', 0):,} hull particles, {s.get('fluid_cells', 0):,} cells; "
              f"30 s in {s['wall_time_s']:.0f} s of run ({wall} command), peak {rss:.0f} MB")
        print(f"  cloud descent speed max {c.get('descent_speed_max_m_s', 0):.2f} m/s at "
              f"{c.get('t_of_descent_speed_max_s', 0):.1f} s; deposited {c.get('fraction_deposited_final', 0):.3f}")
        print(f"  mound: height {m.get('height_m', 0):.2f} m, footprint {m.get('footprint_m', 0):.1f} m, "
              f"porosity {m.get('porosity', 0):.2f}, flank {m.get('mean_flank_slope_deg', 0):.1f} deg; "
              f"water {s['water_volume_rel_error']:.1e}")
        (ROOT / "docs" / "images").mkdir(parents=True, exist_ok=True)
        for fig in ("cloud.png", "mound.png", "snapshot_10.00.png"):
            src = out / "figures" / fig
            if src.exists():
                shutil.copy(src, ROOT / "docs" / "images" / f"barge_field_{name}_{fig}")


if __name__ == "__main__":
    main()
