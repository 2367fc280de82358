"""The free surface: volume of fluid, THINC reconstruction, conservative split.

The water fraction F (``water_fraction``, 1 in water, 0 in air) is carried by

    dF/dt + div(F u) = F div(u)          (= 0 for incompressible flow)

one axis at a time (Strang-like alternation of the order every step).  In
each sweep the flux through a face is the water volume of the swept region
of the upwind cell, reconstructed there by THINC, a hyperbolic-tangent step
(Xiao, Honma & Kono 2005, Int. J. Numer. Meth. Fluids 48):

    H(xi) = 1/2 (1 + gamma tanh(beta (xi - xi_c))),   xi in [0, 1] across the cell,

gamma = +-1 the side of the water, xi_c chosen so that the cell average is F,
and the steepness weighted by the interface normal n = grad F / |grad F|
along the sweep axis (THINC/SW, Xiao, Ii & Chen 2011, J. Comput. Phys. 230):
beta_d = beta |n_d|, beta = 3.5 (the interface spans about three cells).
The weighting matters: with a constant beta an interface nearly parallel to
the sweep gets a step along it from tiny column-to-column differences, which
roughened a small sloshing wave at the grid scale within one period.  The sweep
update uses the dilation term of Weymouth & Yue (2010, J. Comput. Phys. 229)
with the cell-centred indicator c = [F^n > 1/2] frozen over the whole step:

    F* = F - dt/V (sum of fluxes out - in) + c dt/V (sum A u)_d

so that the sweeps add up to exact conservation when the velocity is
divergence-free, and F stays within [0, 1] for a Courant number below 1/2
per axis.  Air is a light second fluid (see ``properties.py``).
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import njit

U = np.uint64
F_EPS = 1e-8     # a cell this close to empty or full is advected as uniform
BETA_MIN = 1e-2  # below this steepness the profile is flat: uniform flux (and no round-off in xi_c)


@njit
def normal_component(F, I, J, K, d, g):
    """|n_d| of the interface normal from central differences of F (index space)."""
    gx = 0.5 * (F[I + 1, J, K] - F[I - 1, J, K])
    gy = 0.5 * (F[I, J + 1, K] - F[I, J - 1, K])
    gz = 0.5 * (F[I, J, K + 1] - F[I, J, K - 1]) if g[2] > 0 else 0.0
    m = math.sqrt(gx * gx + gy * gy + gz * gz)
    if m == 0.0:
        return 0.0
    return abs(gx if d == 0 else (gy if d == 1 else gz)) / m


@njit
def _lncosh(z):
    a = abs(z)
    return a + math.log1p(math.exp(-2.0 * a)) - math.log(2.0)


@njit
def thinc_flux_fraction(F, f_lo, f_hi, c, beta, downstream_high):
    """Water volume leaving a donor cell through one face, as a fraction of its volume.

    ``F`` the donor's water fraction, ``f_lo``/``f_hi`` its neighbours along
    the sweep axis, ``c`` the Courant number |u| dt / width (0 <= c <= 1),
    ``downstream_high`` whether the face is on the donor's high side.
    Returns  integral of H over the swept part of [0, 1]  (Xiao et al. 2005, eq. 9-10).
    """
    if F < F_EPS or F > 1.0 - F_EPS or beta < BETA_MIN:
        return F * c
    diff = f_hi - f_lo
    if diff == 0.0:
        return F * c
    gamma = 1.0 if diff > 0.0 else -1.0
    # xi_c from the cell average: cosh(b(1-xc))/cosh(b xc) = Q, Q = exp(2 b gamma (F - 1/2))
    E = math.exp(beta)
    Q = math.exp(2.0 * beta * gamma * (F - 0.5))
    T = (E - Q) / (Q - 1.0 / E)
    xc = math.log(T) / (2.0 * beta)
    if downstream_high:
        # swept region xi in [1 - c, 1]
        return 0.5 * c + gamma / (2.0 * beta) * (_lncosh(beta * (1.0 - xc)) - _lncosh(beta * (1.0 - c - xc)))
    # swept region xi in [0, c]
    return 0.5 * c + gamma / (2.0 * beta) * (_lncosh(beta * (c - xc)) - _lncosh(-beta * xc))


@njit
def vof_sweep(F, indicator, vel, void_fraction_face, void_fraction, d, open_face, area, width, volume, fluid, g, n, dt, beta, flux):
    """One directional sweep of the water fraction along axis d (in place).
    Indices are unsigned (the ghost layers keep them >= 0): no wraparound code."""
    nx, ny, nz = n
    gx, gy, gz = g
    di, dj, dk = U(d == 0), U(d == 1), U(d == 2)
    ni, nj, nk = nx + (d == 0), ny + (d == 1), nz + (d == 2)
    for i in range(ni):
        for j in range(nj):
            for k in range(nk):
                I, J, K = U(i + gx), U(j + gy), U(k + gz)
                un = vel[I, J, K]
                if open_face[I, J, K] <= 0.0 or un == 0.0:
                    flux[I, J, K] = 0.0
                    continue
                if un > 0.0:
                    Id, Jd, Kd = I - di, J - dj, K - dk     # donor below the face
                    high = True
                else:
                    Id, Jd, Kd = I, J, K
                    high = False
                w = width[Id if d == 0 else (Jd if d == 1 else Kd)]
                c = abs(un) * dt / w
                Fd = F[Id, Jd, Kd]
                if Fd < F_EPS or Fd > 1.0 - F_EPS:
                    frac = Fd * c           # full or empty donor: no reconstruction needed
                else:
                    bd = beta * normal_component(F, Id, Jd, Kd, d, g)
                    frac = thinc_flux_fraction(Fd, F[Id - di, Jd - dj, Kd - dk],
                                               F[Id + di, Jd + dj, Kd + dk], c, bd, high)
                # water volume [m^3] crossing the face in the direction of the flow, signed
                # along +d: the swept fluid volume a_f |u| A dt times the water in it
                flux[I, J, K] = math.copysign(frac * volume[Id, Jd, Kd] * void_fraction_face[I, J, K], un)
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                I, J, K = U(i + gx), U(j + gy), U(k + gz)
                if not fluid[I, J, K]:
                    continue
                V = volume[I, J, K]
                net = flux[I + di, J + dj, K + dk] - flux[I, J, K]
                dil = dt * (area[I + di, J + dj, K + dk] * void_fraction_face[I + di, J + dj, K + dk] * vel[I + di, J + dj, K + dk]
                            - area[I, J, K] * void_fraction_face[I, J, K] * vel[I, J, K])
                F[I, J, K] += (-net + indicator[I, J, K] * dil) / (V * void_fraction[I, J, K])


@njit
def redistribute_overshoot(F, void_fraction, volume, fluid, g, n):
    """Carry water above F = 1 (and a deficit below 0) up each column to the next cell that
    has room (or water), so that 0 <= F <= 1 and the water a F V is kept exactly.  Returns
    the water volume moved [m^3].  Why: with beads the fluid's void fraction depends on F
    itself, a = 1 - F (1 - a_beads); the step's content moves between void fractions written
    with the last F, and where the surface moved over beads a cell can come out a few per
    cent over full (1.017 in the hopper; 1.44 when the volume source lagged a step)."""
    nx, ny, nz = n
    gx, gy, gz = g
    moved = 0.0
    for i in range(nx):
        for k in range(nz):
            carry = 0.0                                # water volume handed up the column [m^3]
            for j in range(ny):
                I, J, K = i + gx, j + gy, k + gz
                if not fluid[I, J, K]:
                    continue
                cap = void_fraction[I, J, K] * volume[I, J, K]
                w = F[I, J, K] * cap + carry
                if w > cap:
                    carry = w - cap
                    w = cap
                elif w < 0.0:
                    carry = w
                    w = 0.0
                else:
                    carry = 0.0
                moved += abs(carry)
                F[I, J, K] = w / cap
            if carry != 0.0:                           # the top cell: keep what is left there
                for j in range(ny - 1, -1, -1):
                    I, J, K = i + gx, j + gy, k + gz
                    if fluid[I, J, K]:
                        F[I, J, K] += carry / (void_fraction[I, J, K] * volume[I, J, K])
                        break
    return moved


@njit
def set_indicator(F, indicator):
    for idx in range(F.size):
        indicator.flat[idx] = 1.0 if F.flat[idx] > 0.5 else 0.0


class THINCVOF:
    """Volume of fluid with THINC reconstruction and the Weymouth-Yue split.

    ``beta``: interface sharpness of the THINC profile [-] (3.5 in Xiao et al.).
    """

    name = "thinc"

    def __init__(self, beta=3.5):
        self.beta = float(beta)
        self.sweep_count = 0
        self.redistributed = 0.0      # water moved up a column to keep 0 <= F <= 1 [m^3] (with beads)

    def advect(self, grid, F, vel, dt, work, void_fraction_face=None, void_fraction_old=None, void_fraction_new=None, dvoid_fraction=None) -> float:
        """Advance F by dt (in place); returns the water volume that left through open sides [m^3].

        With particles (void fraction a): the fluxes carry a_f u, the sweeps
        update a_old F, and the end of the step adds c da (da the projection's source, the beads'
        motion), so that a
        full cell stays full while beads enter it and the water a F V is what
        is conserved (with a = 1 this is the scheme above, unchanged)."""
        from ..grid import fill_water_ghosts
        indicator, flux = work["indicator"], work["flux"]
        set_indicator(F, indicator)
        axes = [d for d in range(3) if grid.active[d]]
        if self.sweep_count % 2:
            axes = axes[::-1]
        self.sweep_count += 1
        g, n = np.array(grid.g), np.array(grid.n)
        outflow = 0.0
        ones = work.get("ones")
        if ones is None:
            ones = tuple(np.ones(grid.face_shape(d)) for d in range(3)) + (grid.cells(1.0),)
        for d in axes:
            fill_water_ghosts(F, g, n, grid.side_kind)
            vof_sweep(F, indicator, vel[d], void_fraction_face[d] if void_fraction_face is not None else ones[d],
                      void_fraction_old if void_fraction_old is not None else ones[3], d, grid.flow_face[d], grid.area[d],
                      grid.width[d], grid.volume, grid.fluid_cell, g, n, dt, self.beta, flux[d])
            if grid.side_kind[2 * d] >= 2 or grid.side_kind[2 * d + 1] >= 2:
                lo, hi = [slice(None)] * 3, [slice(None)] * 3
                lo[d], hi[d] = grid.g[d], grid.g[d] + grid.n[d]
                outflow += float(flux[d][tuple(hi)].sum() - flux[d][tuple(lo)].sum())
        if void_fraction_new is not None:
            # the volume the beads took or gave back in a full cell: the pressure's source
            F[...] = (void_fraction_old * F + indicator * dvoid_fraction) / void_fraction_new
            self.redistributed += redistribute_overshoot(F, void_fraction_new, grid.volume, grid.fluid_cell, g, n)
        fill_water_ghosts(F, g, n, grid.side_kind)
        return outflow
