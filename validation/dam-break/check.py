"""dam-break: Martin & Moyce (1952) surge front, column 2a x a, a = 57.15 mm.

Criteria (issue 3; tolerances from ../shared/validation-data/README.md), on
the built-in case as it is (first-order upwind, the paper's scheme):
* Table 2, 0.8 <= T <= 3.3: |Z_sim - Z_exp| / Z_exp within 15 % with no
  time shift, and within 10 % after one gate-delay shift |dT| <= 0.2 (the
  same for all points; the simulated T is shifted by +dT, as Lethe does);
* Fig. 3 (a = 2.25 in), every point to T ~ 9: within 10 %, with no shift and
  with the table's shift.
Z = x_front / a, T = t sqrt(2 g / a); the front is where F falls through
1/2 along the bottom row of cells, scanning from the wall (as the interFoam
peer script measures).  The same case with TVD advection (van Leer) is run
and reported beside it, with the leading edge (the farthest water on the
floor), without criteria: it is an option, not the default.

usage: python validation/dam-break/check.py [--set-like overrides...]"""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common import Report, main_guard, read_table, run_case  # noqa: E402

HERE = Path(__file__).resolve().parent
G = 9.81


def compare(ts, a, column, tab, fig):
    T = ts["t_s"] * np.sqrt(2 * G / a)
    Z = ts[column] / a

    def err(points, shift):
        return np.abs(np.interp(points[:, 0] - shift, T, Z) - points[:, 1]) / points[:, 1]

    shifts = np.linspace(-0.2, 0.2, 81)
    best = float(min(shifts, key=lambda d: err(tab, d).max()))
    f = fig[fig[:, 0] <= T[-1]]
    return {"T": T, "Z": Z, "best": best, "tab0": float(err(tab, 0).max()), "tab_shift": float(err(tab, best).max()),
            "fig0": float(err(f, 0).max()), "fig_shift": float(err(f, best).max()), "fig_points": f,
            "fig_err": err(f, 0)}


def main() -> int:
    tab = np.array([(float(r["T_ocellaris"]), float(r["Z_ocellaris"]))
                    for r in read_table(HERE / "mm1952_front_table2.csv")])
    tab = tab[(tab[:, 0] >= 0.8) & (tab[:, 0] <= 3.3)]
    fig = np.array([(float(row["T"]), float(row["Z"])) for row in read_table(HERE / "mm1952_front_fig3_digitized.csv")
                    if row["series"] == "a=2.25in"])
    s, ts = run_case("dam-break", HERE / "out", sys.argv[1:])
    a = s["column_width_m"]
    c = compare(ts, a, "front_x_m", tab, fig)
    r = Report("dam-break", HERE)
    r.reference = "Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, table 2 and fig. 3 (mm1952_front_*.csv, transcribed from Ocellaris, Lethe, PySPH)"
    r.check("table 2, max relative error, no shift", c["tab0"], 0.15)
    r.check(f"table 2, max relative error, shift dT = {c['best']:+.3f}", c["tab_shift"], 0.10)
    r.check("fig. 3 (a = 2.25 in) to T ~ 9, max relative error, no shift", c["fig0"], 0.10)
    r.check(f"fig. 3 to T ~ 9, max relative error, shift dT = {c['best']:+.3f}", c["fig_shift"], 0.10)
    for (Te, Ze), e in zip(c["fig_points"], c["fig_err"]):
        r.note(f"fig. 3 T = {Te:.2f}: Z_exp = {Ze:.2f}, Z_sim = {np.interp(Te, c['T'], c['Z']):.2f} ({100 * e:.1f} %)")
    r.figures.update({"best_shift_T": c["best"], "fluid_steps": s["fluid_steps"], "fluid_grid": s["fluid_grid"],
                      "cells_per_column_width": round(a / (0.9 / s["fluid_grid"][0]), 1),
                      "wall_time_s": round(s["wall_time_s"], 2),
                      "water_volume_rel_error": s["water_volume_rel_error"]})
    def draw(ax):
        ax.plot(c["T"], c["Z"], label="dumpflow (upwind)")
        ax.plot(c["T"] + c["best"], c["Z"], ls="--", label=f"dumpflow, shifted dT = {c['best']:+.2f}")
        ax.plot(tab[:, 0], tab[:, 1], "ko", ms=4, label="Martin & Moyce table 2")
        ax.plot(fig[:, 0], fig[:, 1], "s", mfc="none", color="C3", ms=4, label="Martin & Moyce fig. 3")
    r.plot("front", draw, "T = t sqrt(2g/a)", "Z = x/a", "dam-break surge front")
    # the option: TVD advection, both front measures
    s2, ts2 = run_case("dam-break", HERE / "out-tvd", sys.argv[1:] + ['fluid.advection={scheme="tvd"}'])
    for column, label in (("front_x_m", "first crossing"), ("front_leading_x_m", "leading edge")):
        c2 = compare(ts2, a, column, tab, fig)
        r.note(f"TVD (van Leer), {label}: table 2 {100 * c2['tab0']:.1f} % (no shift), {100 * c2['tab_shift']:.1f} % "
               f"(dT = {c2['best']:+.3f}); fig. 3 {100 * c2['fig0']:.1f} % (no shift), {100 * c2['fig_shift']:.1f} % "
               f"(shifted); {s2['fluid_steps']} steps, {s2['wall_time_s']:.1f} s")
    return r.write()


if __name__ == "__main__":
    main_guard(main)
