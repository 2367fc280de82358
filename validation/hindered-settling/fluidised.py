"""Hindered settling through its twin, fluidisation: the coupled model's suspension speed.

A uniform suspension settling at u_s with zero net volume flux, and a bed of the
same void fraction a held by a uniform upflow of superficial velocity U = u_s,
see the same relative velocity u_r = u_s / a and the same drag; Richardson &
Zaki (1954) fitted both with one law, U / u_t = a^n.  The fluidisation velocity
is the U at which the water's pressure gradient, less hydrostatics, carries the
bed's buoyant weight, -dP/dx - rho g = (1 - a)(rho_p - rho) g.  The bed is the
packed-bed validation's lattice of fixed beads at void fraction a
(``packed-bed/bed.py``), run through the whole coupled model (void fraction on
the grid, drag, pressure-gradient force, reaction, projection); two upflows
around the closure's own estimate and the fit a U + b U^2 give U.

``terminal_velocity`` is the drag law's own single-bead speed (K(u) u = V_p
(rho_p - rho) g at a -> 1), the u_t of U / u_t = a^n; ``closure_speed`` is
the U the law itself predicts (in model A the drag on a bead carries
a V_p (rho_p - rho) g), against which the coupling's fidelity is checked.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "packed-bed"))
from bed import D, MU, RHO, pressure_gradient  # noqa: E402

from dumpflow.coupling.drag import coefficient  # noqa: E402

RHO_P, G = 2500.0, 9.81
VP = math.pi * D ** 3 / 6


def root(f, lo: float, hi: float) -> float:
    """The root of f in [lo, hi] by bisection to round-off (f(lo), f(hi) of opposite signs);
    numpy and the standard library only, as the package's own dependencies."""
    flo = f(lo)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi - lo <= 1e-15 * max(1.0, abs(hi)):
            break
    return 0.5 * (lo + hi)


def terminal_velocity(drag) -> float:
    """The law's single-bead terminal speed in still water [m/s]."""
    law = drag.params()
    w = VP * (RHO_P - RHO) * G
    return root(lambda u: coefficient(law, 1.0 - 1e-9, D, VP, u, MU, RHO) * u - w, 1e-4, 5.0)


def closure_speed(drag, void_fraction: float) -> float:
    """The fluidisation (= hindered settling) velocity the law itself predicts [m/s]."""
    law = drag.params()
    w = void_fraction * VP * (RHO_P - RHO) * G
    u_r = root(lambda u: coefficient(law, void_fraction, D, VP, u, MU, RHO) * u - w, 1e-6, 5.0)
    return void_fraction * u_r


def fluidisation_velocity(drag, void_fraction: float, t_end: float = 0.3):
    """(U at which the simulated bed carries its buoyant weight [m/s], the lattice's void fraction,
    the bed's mean void fraction on the grid)."""
    u0 = closure_speed(drag, void_fraction)
    Us, dps = [], []
    for f in (0.7, 1.3):
        dp, eps, a_grid = pressure_gradient(f * u0, void_fraction, t_end=t_end, drag=drag)
        Us.append(f * u0)
        dps.append(dp)
    weight = (1 - eps) * (RHO_P - RHO) * G
    A = np.column_stack([Us, np.square(Us)])
    a, b = np.linalg.solve(A, dps)
    U = (-a + math.sqrt(a * a + 4 * b * weight)) / (2 * b) if b > 0 else weight / a
    return float(U), float(eps), float(a_grid)


def rz_exponent(re_t: float) -> float:
    """Richardson & Zaki (1954), wall correction neglected (analytic_richardson_zaki.csv)."""
    if re_t < 0.2:
        return 4.65
    if re_t < 1.0:
        return 4.4 * re_t ** -0.03
    if re_t < 500.0:
        return 4.4 * re_t ** -0.1
    return 2.39
