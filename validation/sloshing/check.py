"""sloshing: first mode of the hopper tank, a/h = 0.02, 3 periods.

Criterion (issue 3, analytic_sloshing_modes.csv): the period at the left
wall within 1 % of linear theory, T1 = 1.4716 s.  Also reported: the
amplitude after three periods (damping), and volume conservation."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common import Report, main_guard, read_table, run_case  # noqa: E402

HERE = Path(__file__).resolve().parent


def main() -> int:
    ref = next(float(row["period_s"]) for row in read_table(HERE / "analytic_sloshing_modes.csv")
               if row["case"] == "project_tank" and row["mode"] == "1")
    s, ts = run_case("sloshing", HERE / "out")
    h = ts["gauge_left_m"] - 0.17
    period = s["sloshing"]["period_s"]                 # dumpflow's own zero-crossing period (SloshingProbe)
    r = Report("sloshing", HERE)
    r.reference = "linear potential theory, omega^2 = g k tanh(k h) (analytic_sloshing_modes.csv, ../shared/validation-data)"
    r.check("period error vs linear theory", abs(period / ref - 1), 0.01)
    r.check("water volume relative error", abs(s["water_volume_rel_error"]), 1e-6)
    late = np.abs(h[ts["t_s"] > ts["t_s"][-1] - ref / 2]).max()
    r.figures.update({"period_s": round(period, 5), "reference_period_s": ref, "periods_measured": s["sloshing"]["periods_measured"],
                      "amplitude_last_half_period_m": float(late), "initial_amplitude_m": 0.0034,
                      "fluid_steps": s["fluid_steps"], "wall_time_s": round(s["wall_time_s"], 2)})
    r.plot("gauge", lambda ax: ax.plot(ts["t_s"], h * 1e3, label="left wall"), "t [s]", "eta [mm]",
           f"sloshing: period {period:.4f} s vs {ref:.4f} s")
    return r.write()


if __name__ == "__main__":
    main_guard(main)
