"""The discrete pressure problem of the projection step (SPEC eq. 6-7).

After the momentum predictor gives face velocities u*, the pressure makes
the volume-averaged continuity equation hold in every fluid cell P:

    sum_f A_f a_f u_f  + V_P d(a)/dt = 0,   u_f = u*_f - (dt / rho_f) (p_N - p_P) / d_f

(a = void_fraction, outward face sums).  Substituting gives the symmetric
positive-definite system, solved by both solvers of this package:

    sum_f c_f (p_P - p_N) = -( sum_f A_f a_f u*_f + V_P d(a)/dt ),
    c_f = A_f a_f dt / (rho_f d_f)

with p = 0 on the face of an open side (d_f = half a cell there, the
Dirichlet part goes to the diagonal) and c_f = 0 on walls and obstacles.
The coefficients change by the density ratio (~830 for water/air) where
cells turn from water to air, so they are rebuilt every step.
Arrays: ``coef[d]`` compact face arrays (n_d + 1 along d) of the couplings
between interior cells, ``diag`` compact cells; a cell with diag = 0 (solid,
or cut off from every fluid face) is not part of the system.
"""
from __future__ import annotations

import numpy as np

from ..._numba import njit, njit_inline


@njit
def assemble(rho_face, void_fraction_face, ga, dt, coef, diag):
    """Couplings ``coef[d]`` (compact faces) and ``diag`` (compact cells); ``ga`` the ``GridArrays``."""
    rho_face0, rho_face1, rho_face2 = rho_face
    void_fraction_face0, void_fraction_face1, void_fraction_face2 = void_fraction_face
    open0, open1, open2 = ga.open_face
    area0, area1, area2 = ga.area
    pdist0, pdist1, pdist2 = ga.pdist
    c0, c1, c2 = coef
    nx, ny, nz = ga.n
    gx, gy, gz = ga.g
    diag[:] = 0.0
    for i in range(nx + 1):
        for j in range(ny):
            for k in range(nz):
                I, J, K = i + gx, j + gy, k + gz
                c = 0.0
                if open0[I, J, K] > 0.0:
                    c = area0[I, J, K] * void_fraction_face0[I, J, K] * dt / (rho_face0[I, J, K] * pdist0[I])
                if i > 0:
                    diag[i - 1, j, k] += c
                if i < nx:
                    diag[i, j, k] += c
                c0[i, j, k] = c if (0 < i < nx) else 0.0
    for i in range(nx):
        for j in range(ny + 1):
            for k in range(nz):
                I, J, K = i + gx, j + gy, k + gz
                c = 0.0
                if open1[I, J, K] > 0.0:
                    c = area1[I, J, K] * void_fraction_face1[I, J, K] * dt / (rho_face1[I, J, K] * pdist1[J])
                if j > 0:
                    diag[i, j - 1, k] += c
                if j < ny:
                    diag[i, j, k] += c
                c1[i, j, k] = c if (0 < j < ny) else 0.0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz + 1):
                I, J, K = i + gx, j + gy, k + gz
                c = 0.0
                if open2[I, J, K] > 0.0:
                    c = area2[I, J, K] * void_fraction_face2[I, J, K] * dt / (rho_face2[I, J, K] * pdist2[K])
                if k > 0:
                    diag[i, j, k - 1] += c
                if k < nz:
                    diag[i, j, k] += c
                c2[i, j, k] = c if (0 < k < nz) else 0.0


@njit
def continuity_residual(I, J, K, u0, u1, u2, a0, a1, a2, area0, area1, area2, dvoid_dt, volume):
    """The volume balance of cell (I, J, K) (padded indices) [m^3/s]:
    R = sum_f A_f a_f u_f + V_P d(a)/dt, zero when div(a u) = -da/dt (volume-averaged
    continuity; the multigrid right-hand side and the HSMAC sweep both use it)."""
    return (area0[I + 1, J, K] * a0[I + 1, J, K] * u0[I + 1, J, K]
            - area0[I, J, K] * a0[I, J, K] * u0[I, J, K]
            + area1[I, J + 1, K] * a1[I, J + 1, K] * u1[I, J + 1, K]
            - area1[I, J, K] * a1[I, J, K] * u1[I, J, K]
            + area2[I, J, K + 1] * a2[I, J, K + 1] * u2[I, J, K + 1]
            - area2[I, J, K] * a2[I, J, K] * u2[I, J, K]
            + volume[I, J, K] * dvoid_dt[I, J, K])


@njit
def volume_flux_divergence(vel, void_fraction_face, ga, dvoid_dt, out):
    """out[P] = the continuity residual of every cell [m^3/s] (compact cells)."""
    u0, u1, u2 = vel
    void_fraction_face0, void_fraction_face1, void_fraction_face2 = void_fraction_face
    area0, area1, area2 = ga.area
    volume = ga.volume
    nx, ny, nz = ga.n
    gx, gy, gz = ga.g
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                out[i, j, k] = continuity_residual(i + gx, j + gy, k + gz, u0, u1, u2, void_fraction_face0,
                                                   void_fraction_face1, void_fraction_face2, area0, area1, area2,
                                                   dvoid_dt, volume)


@njit_inline
def face_gradient(p, d, i, j, k, nx, ny, nz, pdist_f):
    """(p_high - p_low) / d_f across the face (i, j, k) of axis d (compact indices; the grid
    nx x ny x nz cells), p = 0 beyond an open side [Pa/m].  Written for the faces' loops that
    call it: inlined (as a call its array arguments were a reference count up and down at every
    face), the grid's size as numbers (read from an array, the bounds were loaded again at every
    face: the array may alias the loop's output) and the cells read with unsigned indices once
    their bounds are tested (a signed index makes Numba wrap a negative one around).
    hopper-3d's pressure gradients on its 110,000 faces 1.9-2.2 -> 0.21-0.36 ms a step (one
    process, alternated, two noisy readings), the same to the bit."""
    U = np.uint64
    hi = i < nx and j < ny and k < nz
    lo = (i > 0 or d != 0) and (j > 0 or d != 1) and (k > 0 or d != 2)
    ph = p[U(i), U(j), U(k)] if hi else 0.0
    pl = p[U(i - (d == 0)), U(j - (d == 1)), U(k - (d == 2))] if lo else 0.0
    return (ph - pl) / pdist_f


@njit
def correct_velocity(u, d, p, rho_face, open_face, pdist, g, n, dt):
    """u_f -= dt / rho_f * dp/dx_d on every open face of axis d (p = 0 beyond an open side)."""
    nx, ny, nz = n
    gx, gy, gz = g
    ni, nj, nk = nx + (d == 0), ny + (d == 1), nz + (d == 2)
    for i in range(ni):
        for j in range(nj):
            for k in range(nk):
                I, J, K = np.uint64(i + gx), np.uint64(j + gy), np.uint64(k + gz)
                if open_face[I, J, K] <= 0.0:
                    continue
                idx = I if d == 0 else (J if d == 1 else K)
                u[I, J, K] -= dt / rho_face[I, J, K] * face_gradient(p, d, i, j, k, nx, ny, nz, pdist[idx])


class PressureProblem:
    """Work arrays of the pressure system on one grid."""

    def __init__(self, grid):
        self.grid = grid
        n = grid.n
        self.coef = [np.zeros((n[0] + 1, n[1], n[2])), np.zeros((n[0], n[1] + 1, n[2])),
                     np.zeros((n[0], n[1], n[2] + 1))]
        self.diag = np.zeros(n)
        self.rhs = np.zeros(n)
        self.div = np.zeros(n)
        self.p = np.zeros(n)

    def assemble(self, rho_face, void_fraction_face, dt):
        gr = self.grid
        assemble(tuple(rho_face), tuple(void_fraction_face), gr.arrays(), dt, tuple(self.coef), self.diag)

    def divergence(self, vel, void_fraction_face, dvoid_dt, out=None):
        gr = self.grid
        out = self.div if out is None else out
        volume_flux_divergence(tuple(vel), tuple(void_fraction_face), gr.arrays(), dvoid_dt, out)
        return out

    def correct(self, vel, rho_face, dt):
        gr = self.grid
        g, n = np.array(gr.g), np.array(gr.n)
        for d in range(3):
            if gr.active[d]:
                correct_velocity(vel[d], d, self.p, rho_face[d], gr.open_face[d], gr.pdist[d], g, n, dt)
