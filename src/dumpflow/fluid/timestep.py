"""The limits of the fluid time step, as compiled reductions over the grid.

* advective:   dt <= CFL / max_cells sum_d ( max(|u_d| on the cell's two faces) / h_d ),
  CFL <= 1 for the explicit upwind momentum step.  The split VOF stays bounded only
  for a Courant number below 1/2 along each axis (Weymouth & Yue 2010), so the free
  surface takes ceil(max_d Courant_d / vof_courant) sub-steps of the fluid step
  (as interFoam's alpha sub-cycles): cheap, and the pressure is solved half as often;
* viscous:     dt <= 1 / (4 nu_eff sum_d 1/h_d^2)   (explicit diffusion, nu_eff = (mu + mu_t)/rho);
* gravity wave: dt <= CFL h_horizontal / sqrt(g H), H the deepest water column: the
  fastest long wave c = sqrt(g H) may not cross more than CFL of a cell per step.
"""
from __future__ import annotations

import math

from .._numba import njit


def gravity_wave_dt(cfl: float, h_horizontal: float, g: float, depth: float) -> float:
    """dt <= CFL h_horizontal / sqrt(g H) [s]: the fastest long wave crosses at most CFL of a
    cell per step (H the deepest water column [m], g [m/s^2]); no limit without gravity."""
    return cfl * h_horizontal / math.sqrt(g * depth) if g > 0 and depth > 0 else math.inf


@njit
def max_courant_rate(u0, u1, u2, w0, w1, w2, g, n):
    """(max over cells of sum_d |u_d| / h_d, max over cells and axes of |u_d| / h_d) [1/s],
    |u_d| the larger of the cell's two faces."""
    nx, ny, nz = n
    gx, gy, gz = g
    r = 0.0
    s = 0.0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                I, J, K = i + gx, j + gy, k + gz
                a = max(abs(u0[I, J, K]), abs(u0[I + 1, J, K])) / w0[I]
                b = max(abs(u1[I, J, K]), abs(u1[I, J + 1, K])) / w1[J]
                # a flat axis is one cell between two wall faces that carry no flow: c = 0 there
                c = max(abs(u2[I, J, K]), abs(u2[I, J, K + 1])) / w2[K]
                r = max(r, a, b, c)
                s = max(s, a + b + c)
    return s, r


@njit
def max_kinematic_viscosity(mu, mu_t, rho, g, n):
    """max over cells of (mu + mu_t) / rho [m^2/s]."""
    nx, ny, nz = n
    gx, gy, gz = g
    r = 0.0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                I, J, K = i + gx, j + gy, k + gz
                r = max(r, (mu[I, J, K] + mu_t[I, J, K]) / rho[I, J, K])
    return r


@njit
def water_depth(F, wy, g, n):
    """The deepest water column, sum_j F h_y, over the grid's columns [m]."""
    nx, ny, nz = n
    gx, gy, gz = g
    r = 0.0
    for i in range(nx):
        for k in range(nz):
            s = 0.0
            for j in range(ny):
                s += F[i + gx, j + gy, k + gz] * wy[j + gy]
            r = max(r, s)
    return r


@njit
def first_bad_face(u, d, g, n, v_max):
    """Padded index of the first interior face of axis d whose velocity is NaN
    or faster than v_max, or (-1, -1, -1)."""
    nx, ny, nz = n
    gx, gy, gz = g
    for i in range(nx + (d == 0)):
        for j in range(ny + (d == 1)):
            for k in range(nz + (d == 2)):
                v = u[i + gx, j + gy, k + gz]
                if not abs(v) <= v_max:
                    return i, j, k
    return -1, -1, -1
