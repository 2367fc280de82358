"""Cost of each fluid phase per cell-step, 2D and 3D, 10^4 to 10^6 cells.

    python benchmarks/bench_fluid_phases.py [--sizes 1e4 1e5 1e6] [--steps 10] [--dims 2 3]

A dam-break column (a quarter of the box wide, half high) in a closed-top
box, laminar, upwind, multigrid pressure; after one warm-up step (compile
or cache load), ``--steps`` fluid steps are timed.  Prints microseconds
per cell-step for each phase (free surface, properties, momentum,
projection, turbulence) and the pressure iterations, and how the cost grows
with the grid (the exponent of cost ~ cells^p between sizes).  It asserts
nothing; a timing on a shared machine is a figure, not a test.
"""
from __future__ import annotations

import argparse
import time

import numpy as np


def model_for(cells: float, dim: int, turbulence: str):
    from dumpflow.case.build import build_fluid
    from dumpflow.case.loading import validate_case
    if dim == 2:
        n = int(round(np.sqrt(cells)))
        grid, upper = [n, n, 1], [1.0, 1.0, 0.0]
    else:
        n = int(round(cells ** (1 / 3)))
        grid, upper = [n, n, n], [1.0, 1.0, 1.0]
    case = validate_case({
        "name": "bench", "dimension": dim, "domain": {"lower": [0, 0, 0], "upper": upper},
        "time": {"end": 1.0},
        "fluid": {"grid": {"cells": grid}, "turbulence": {"type": turbulence},
                  "water": [{"type": "box", "lower": [0, 0, 0], "upper": [0.25, 0.5, upper[2] or 1.0]}]}})
    return build_fluid(case)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", type=float, nargs="+", default=[1e4, 1e5, 1e6])
    ap.add_argument("--dims", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--turbulence", default="k-epsilon", choices=["laminar", "k-epsilon"])
    args = ap.parse_args()
    print(f"{'dim':>3} {'cells':>9} {'steps':>5} {'us/cell-step':>12}  " +
          " ".join(f"{k:>12}" for k in ("time step", "free surface", "properties", "viscosity", "momentum",
                                        "projection", "turbulence", "end of step")) +
          "  CG it/step")
    for dim in args.dims:
        prev = None
        for size in args.sizes:
            m = model_for(size, dim, args.turbulence)
            m.step()                                    # compile / load the cache; first dt
            for k in m.phase_time:
                m.phase_time[k] = 0.0
            it0, s0 = m.solve_iterations, m.steps
            steps = args.steps if size < 5e5 else max(3, args.steps // 3)
            t0 = time.perf_counter()
            for _ in range(steps):
                m.step()
            wall = time.perf_counter() - t0
            nc = m.grid.n_cells
            per = 1e6 * wall / (nc * steps)
            phases = " ".join(f"{1e6 * v / (nc * steps):12.3f}" for v in m.phase_time.values())
            its = (m.solve_iterations - it0) / (m.steps - s0)
            grow = f"  cost ~ cells^{np.log(per * nc / prev[0]) / np.log(nc / prev[1]):.2f}" if prev else ""
            print(f"{dim:>3} {nc:>9} {steps:>5} {per:12.3f}  {phases}  {its:6.1f}{grow}")
            prev = (per * nc, nc)


if __name__ == "__main__":
    main()
