"""still-water: the hopper tank at rest for 2 s (k-epsilon).

Criteria (issue 3): max |u| below 1e-4 m/s at every output time; the level
at every gauge unchanged (1e-6 m, far below a cell); water volume kept to 1e-6."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common import Report, main_guard, run_case  # noqa: E402

HERE = Path(__file__).resolve().parent


def main() -> int:
    s, ts = run_case("still-water", HERE / "out")
    r = Report("still-water", HERE)
    r.reference = "rest: still water must stay still (issue 3 criteria)"
    r.check("max fluid speed over the run", float(ts["fluid_max_speed_m_s"].max()), 1e-4, "m/s")
    level = max(abs(g["max_level_m"] - 0.17) for g in s["gauges"].values())
    level = max(level, max(float(np.abs(v - 0.17).max()) for k, v in ts.items() if k.startswith("gauge_")))
    r.check("largest level change at a gauge", level, 1e-6, "m")
    r.check("water volume relative error", abs(s["water_volume_rel_error"]), 1e-6)
    r.figures.update({"fluid_steps": s["fluid_steps"], "wall_time_s": round(s["wall_time_s"], 2)})
    return r.write()


if __name__ == "__main__":
    main_guard(main)
