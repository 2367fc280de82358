"""hopper: the paper's experiment (SPEC §4-5), the default case.

Criteria (issue 4; the only numbers the paper gives, SPEC §5):
* deposit: span90_m (the central 90 % of the beads) 0.32 m +- 15 % (experiment and
  simulation agree on a width of about 0.32 m); width_m (>= 1 d of bed, set by single
  outlying beads) reported.  One run is one sample: the ensemble over seeds and the
  convergence are validation/hopper-ensemble;
* the water pushed out to both sides around 0.32 s: the side gauges
  (x = -0.30 m and A, +0.30 m) rise and peak between 0.25 and 0.6 s;
* the collision and rise at the centre at 0.44-0.56 s: the centre gauge
  climbs during 0.44-0.56 s;
* strong contact forces only within |x| <~ 0.1 m at 0.32-0.36 s;
* water volume kept within 1e-3; no bead lost.
Where the result differs from the paper the report says so with the figures;
no constant is tuned to meet it."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common import Report, main_guard, run_case  # noqa: E402

HERE = Path(__file__).resolve().parent


def main() -> int:
    s, ts = run_case("hopper", HERE / "out", sys.argv[1:])
    t = ts["t_s"]
    r = Report("hopper", HERE)
    r.reference = "the paper's experiment and simulation (SPEC §5: deposit width 0.32 m, surface motion, contact forces)"
    r.check("deposit span90 (one seed) vs the paper's 0.32 m, relative error", abs(s["deposit"]["span90_m"] / 0.32 - 1), 0.15)
    r.info("deposit width (>= 1 d, one seed) vs the paper's 0.32 m, relative error",
           abs(s["deposit"]["width_m"] / 0.32 - 1), 0.15)
    for g in ("L30", "A"):
        tmax = s["gauges"][g]["t_of_max_s"]
        rise = s["gauges"][g]["max_level_m"] - 0.17
        r.check(f"gauge {g}: time of the highest level (water pushed out), inside 0.25-0.6 s",
                abs(tmax - 0.425), 0.175, "s")
        r.check(f"gauge {g}: rise of the level", rise, 0.005, "m", kind=">=")
    c = ts["gauge_C_m"]
    climb = float(np.interp(0.56, t, c) - np.interp(0.44, t, c))
    r.check("centre gauge climbs during 0.44-0.56 s (the collision)", climb, 0.0, "m", kind=">=")
    win = (t >= 0.32 - 1e-9) & (t <= 0.36 + 1e-9)
    r.check("strong contact forces: largest |x| at 0.32-0.36 s", float(ts["strong_contact_max_abs_x_m"][win].max()),
            0.1, "m")
    r.check("water volume relative error", abs(s["water_volume_rel_error"]), 1e-3)
    r.check("beads lost", s["n_particles_lost"], 0)
    r.figures.update({"deposit": s["deposit"], "gauges": s["gauges"],
                      "centre_gauge_min_m": float(c.min()), "t_centre_min_s": float(t[np.argmin(c)]),
                      "wall_time_s": round(s["wall_time_s"], 1), "fluid_steps": s["fluid_steps"],
                      "dem_steps": s["dem_steps"], "phase_us_per_cell_step": s["phase_us_per_cell_step"]})
    def draw(ax):
        for g in ("C", "L30", "A"):
            ax.plot(t, ts[f"gauge_{g}_m"], lw=2 if g == "A" else 1, label=g)
        ax.axvspan(0.44, 0.56, color="grey", alpha=0.2, label="paper: collision at the centre")
        ax.axvline(0.32, color="k", ls=":", label="paper: water pushed out")
    r.plot("gauges", draw, "t [s]", "water level [m]", "hopper: gauges (figures of the run in out/figures)")
    return r.write()


if __name__ == "__main__":
    main_guard(main)
