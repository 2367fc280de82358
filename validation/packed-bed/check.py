"""packed-bed: a fixed bed of 5 mm beads under a uniform upflow (3D, coupled).

Criteria (issue 4; analytic_ergun.csv, water 998.2 kg/m^3, 1.002e-3 Pa s):
* -dP/dx - rho g in the middle of the bed against Ergun within 5 %, at
  porosity 0.40 and U = 0.01, 0.02, 0.05 m/s;
* minimum fluidisation velocity within 15 % of Ergun's 0.047 m/s at 0.40:
  the U at which the simulated pressure gradient equals the bed's buoyant
  weight (1 - eps)(rho_p - rho_f) g, from a fit a U + b U^2 through the runs.
Three closures are run: the default (Di Felice 1994) and the paper's Ergun /
Wen-Yu in its consistent model-A form (the Ergun branch x eps, Gidaspow) are
checked; ``as-printed`` (SPEC §2 to the letter) counts the pressure-gradient
force twice with eq. (7) and gives Ergun / eps: its criteria are reported (and
fail) as the finding they are.
The bed is a simple-cubic lattice spaced for the nominal porosity (built in
``bed.py`` through the Python API); the grid has 4 cells across."""
import sys
from pathlib import Path

import numpy as np

from dumpflow.coupling.drag import DiFelice, ErgunWenYu

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))
from bed import RHO, pressure_gradient  # noqa: E402
from common import Report, main_guard, read_table  # noqa: E402

G = 9.81


def main() -> int:
    table = read_table(HERE / "analytic_ergun.csv")
    ergun = {(float(r["eps"]), float(r["U_m_s"])): float(r["value"]) for r in table if r["quantity"] == "dpdx"}
    umf_ref = next(float(r["value"]) for r in table if r["quantity"] == "U_mf" and float(r["eps"]) == 0.4)
    r = Report("packed-bed", HERE)
    r.reference = "Ergun (1952) pressure gradient and minimum fluidisation (analytic_ergun.csv)"
    weight = (1 - 0.4) * (2500.0 - RHO) * G
    curves = {}
    laws = {"di-felice (default)": DiFelice(), "ergun-wen-yu model-a": ErgunWenYu(),
            "ergun-wen-yu as-printed": ErgunWenYu(form="as-printed")}
    for form, law in laws.items():
        Us, dp = [], []
        for U in (0.01, 0.02, 0.05):
            g, eps, a_mean = pressure_gradient(U, 0.40, drag=law)
            ref = ergun[(0.4, U)]
            (r.check if "as-printed" not in form else r.info)(f"[{form}] -dP/dx vs Ergun at eps 0.40, U = {U} m/s, relative error", abs(g / ref - 1), 0.05)
            r.note(f"[{form}] U = {U} m/s: -dP/dx - rho g = {g:.1f} Pa/m, Ergun {ref:.1f} Pa/m "
                   f"(ratio {g / ref:.3f}); bed void fraction on the grid {a_mean:.4f}")
            Us.append(U)
            dp.append(g)
        A = np.column_stack([Us, np.square(Us)])
        a, b = np.linalg.lstsq(A, dp, rcond=None)[0]
        umf = (-a + np.sqrt(a * a + 4 * b * weight)) / (2 * b)
        (r.check if "as-printed" not in form else r.info)(f"[{form}] minimum fluidisation velocity vs Ergun's {umf_ref} m/s, relative error",
                abs(umf / umf_ref - 1), 0.15)
        r.figures[f"U_mf_{form.split()[0]}_{form.split()[-1]}_m_s"] = float(umf)
        curves[form] = (Us, dp)
    r.figures["U_mf_ergun_m_s"] = umf_ref

    def draw(ax):
        U = np.linspace(0.005, 0.06, 50)
        e = 0.4
        ax.plot(U, 150 * 1.002e-3 * (1 - e) ** 2 * U / (e ** 3 * 0.005 ** 2) + 1.75 * RHO * (1 - e) * U ** 2 / (e ** 3 * 0.005),
                "k-", label="Ergun")
        for form, (Us, dp) in curves.items():
            ax.plot(Us, dp, "o", label=f"dumpflow, {form}")
        ax.axhline(weight, color="grey", ls=":", label="bed buoyant weight")
    r.plot("ergun", draw, "U [m/s]", "-dP/dx - rho g [Pa/m]", "fixed bed, porosity 0.40")
    return r.write()


if __name__ == "__main__":
    main_guard(main)
