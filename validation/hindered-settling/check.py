"""hindered-settling: the suspension speed of 5 mm glass beads in water at void fractions
0.5-0.99 (3D, coupled, through fluidisation: ``fluidised.py``), against Richardson &
Zaki (1954) for every drag law.

Criteria (issue 11; analytic_richardson_zaki.csv): u_s / u_t = a^n with n from the
Richardson-Zaki correlation at the law's own Re_t (n = 2.39 for these beads, Re_t ~ 2300),
u_t the law's own single-bead speed:
* the default law (Di Felice) within 15 % for a = 0.5 ... 0.99;
* the simulated speed against the speed the law itself predicts for the suspension
  (``closure_speed``) within 5 %: the coupling carries the closure faithfully.
The paper's Ergun / Wen-Yu (model A, its arctan blend, as printed) is measured and reported.
"""
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))
from common import Report, main_guard, read_table  # noqa: E402
from fluidised import D, MU, RHO, closure_speed, fluidisation_velocity, rz_exponent, terminal_velocity  # noqa: E402

from dumpflow.coupling.drag import DiFelice, ErgunWenYu  # noqa: E402

DEFAULT = "di-felice (default)"
LAWS = {DEFAULT: DiFelice(), "ergun-wen-yu (model A)": ErgunWenYu(), "ergun-wen-yu arctan blend": ErgunWenYu(blend="arctan"),
        "ergun-wen-yu as printed": ErgunWenYu(form="as-printed")}
VOIDS = (0.5, 0.6, 0.7, 0.78, 0.85, 0.9, 0.95, 0.99)    # not 0.8: the switch itself


def main() -> int:
    table = read_table(HERE / "analytic_richardson_zaki.csv")
    assert abs(float(table[2]["ratio_n2.39"]) - 0.5 ** 2.39) < 1e-3      # the file is the formula we use
    r = Report("hindered-settling", HERE)
    r.reference = "Richardson & Zaki (1954) hindered settling, u_s/u_t = a^n (analytic_richardson_zaki.csv)"
    curves = {}
    for name, law in LAWS.items():
        ut = terminal_velocity(law)
        n = rz_exponent(RHO * ut * D / MU)
        rows = []
        for a in VOIDS:
            u, a_lat, a_seen = fluidisation_velocity(law, a)
            ratio, rz = u / ut, a_lat ** n
            own = closure_speed(law, a_lat) / ut
            rows.append((a_lat, ratio, rz, own))
            crit = r.check if name == DEFAULT else r.info
            crit(f"[{name}] u_s/u_t vs Richardson-Zaki at a = {a_lat:.3f}, relative error", abs(ratio / rz - 1), 0.15)
            crit(f"[{name}] u_s vs the law's own suspension speed at a = {a_lat:.3f}, relative error",
                 abs(ratio / own - 1), 0.05)
            r.note(f"[{name}] a = {a_lat:.3f} (on the grid {a_seen:.3f}): u_s = {u:.4f} m/s, "
                   f"u_s/u_t = {ratio:.3f}, Richardson-Zaki {rz:.3f} (n = {n:.2f}, u_t = {ut:.4f} m/s), "
                   f"the law's own {own:.3f}")
        curves[name] = np.array(rows)

    def draw(ax):
        a = np.linspace(0.45, 1.0, 100)
        ax.plot(a, a ** 2.39, "k-", label="Richardson-Zaki, n = 2.39")
        for (name, c), col in zip(curves.items(), ("C0", "C1", "C2", "C3")):
            ax.plot(c[:, 0], c[:, 1], "o", color=col, label=f"dumpflow, {name}")
            ax.plot(c[:, 0], c[:, 3], ":", color=col)
        ax.text(0.46, 0.9, "dotted: each law's own steady state", fontsize=7)
    r.plot("hindered_settling", draw, "void fraction a [-]", "u_s / u_t [-]",
           "suspension of 5 mm glass beads in water")
    return r.write()


if __name__ == "__main__":
    main_guard(main)
