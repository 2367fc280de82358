"""Conjugate gradients preconditioned by one geometric-multigrid V-cycle.

The fast solver of the pressure system of ``operator.py``.  Coarse levels
aggregate 2 cells per active axis (an odd last cell stays alone; a flat axis
is never coarsened), with the Galerkin operator of piecewise-constant
interpolation, ``A_c = 1/2 P^T A P``: the coupling of two coarse cells is half
the sum of the fine couplings across their common face.  The factor 1/2 is
the over-correction that piecewise-constant aggregation needs to match the
re-discretised operator on a uniform grid (Braess 1995); the Galerkin form
keeps the 1000x density jumps at the free surface inside the coarse
coefficients, where re-discretisation would smear them.  Smoothing is one
forward Gauss-Seidel sweep before and one backward sweep after the coarse
correction, so the V-cycle is a symmetric preconditioner and CG applies
(Tatebe 1993).  All levels live in flat buffers so that a whole solve is one
compiled call.

Convergence: the solve stops when every cell's residual, as a volume change
per step, ``|r_P| dt / V_P``, is below ``tolerance``.
"""
from __future__ import annotations

import numpy as np

from ..._numba import njit

COARSEST_CELLS = 16


@njit
def _cidx(co, sh, l, i, j, k):
    return co[l] + (i * sh[l, 1] + j) * sh[l, 2] + k


@njit
def _apply(l, x, out, diag, c0, c1, c2, co, fo, sh):
    """out = A x on level l."""
    nx, ny, nz = sh[l, 0], sh[l, 1], sh[l, 2]
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                P = co[l] + (i * ny + j) * nz + k
                s = diag[P] * x[P]
                if i > 0:
                    s -= c0[fo[0, l] + (i * ny + j) * nz + k] * x[P - ny * nz]
                if i < nx - 1:
                    s -= c0[fo[0, l] + ((i + 1) * ny + j) * nz + k] * x[P + ny * nz]
                if j > 0:
                    s -= c1[fo[1, l] + (i * (ny + 1) + j) * nz + k] * x[P - nz]
                if j < ny - 1:
                    s -= c1[fo[1, l] + (i * (ny + 1) + j + 1) * nz + k] * x[P + nz]
                if k > 0:
                    s -= c2[fo[2, l] + (i * ny + j) * (nz + 1) + k] * x[P - 1]
                if k < nz - 1:
                    s -= c2[fo[2, l] + (i * ny + j) * (nz + 1) + k + 1] * x[P + 1]
                out[P] = s


@njit
def _gs(l, x, b, diag, c0, c1, c2, co, fo, sh, forward):
    """One lexicographic Gauss-Seidel sweep, forward or backward."""
    nx, ny, nz = sh[l, 0], sh[l, 1], sh[l, 2]
    ncell = nx * ny * nz
    for q in range(ncell):
        m = q if forward else ncell - 1 - q
        i = m // (ny * nz)
        j = (m // nz) % ny
        k = m % nz
        P = co[l] + m
        dP = diag[P]
        if dP == 0.0:
            x[P] = 0.0
            continue
        s = b[P]
        if i > 0:
            s += c0[fo[0, l] + (i * ny + j) * nz + k] * x[P - ny * nz]
        if i < nx - 1:
            s += c0[fo[0, l] + ((i + 1) * ny + j) * nz + k] * x[P + ny * nz]
        if j > 0:
            s += c1[fo[1, l] + (i * (ny + 1) + j) * nz + k] * x[P - nz]
        if j < ny - 1:
            s += c1[fo[1, l] + (i * (ny + 1) + j + 1) * nz + k] * x[P + nz]
        if k > 0:
            s += c2[fo[2, l] + (i * ny + j) * (nz + 1) + k] * x[P - 1]
        if k < nz - 1:
            s += c2[fo[2, l] + (i * ny + j) * (nz + 1) + k + 1] * x[P + 1]
        x[P] = s / dP


@njit
def _coarsen(l, diag, c0, c1, c2, co, fo, sh, ratio):
    """Level l+1 operator = 1/2 P^T A_l P (aggregates of ratio[d] cells along d)."""
    nx, ny, nz = sh[l, 0], sh[l, 1], sh[l, 2]
    Nx, Ny, Nz = sh[l + 1, 0], sh[l + 1, 1], sh[l + 1, 2]
    rx, ry, rz = ratio[l, 0], ratio[l, 1], ratio[l, 2]
    for P in range(co[l + 1], co[l + 1] + Nx * Ny * Nz):
        diag[P] = 0.0
    for F in range(fo[0, l + 1], fo[0, l + 1] + (Nx + 1) * Ny * Nz):
        c0[F] = 0.0
    for F in range(fo[1, l + 1], fo[1, l + 1] + Nx * (Ny + 1) * Nz):
        c1[F] = 0.0
    for F in range(fo[2, l + 1], fo[2, l + 1] + Nx * Ny * (Nz + 1)):
        c2[F] = 0.0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                I, J, K = i // rx, j // ry, k // rz
                Pc = co[l + 1] + (I * Ny + J) * Nz + K
                diag[Pc] += 0.5 * diag[co[l] + (i * ny + j) * nz + k]
    # fine faces: inside an aggregate they cancel from the diagonal (twice),
    # across aggregates they add to the coarse coupling
    for i in range(1, nx):
        for j in range(ny):
            for k in range(nz):
                c = 0.5 * c0[fo[0, l] + (i * ny + j) * nz + k]
                I, J, K = i // rx, j // ry, k // rz
                if (i - 1) // rx == I:
                    diag[co[l + 1] + (I * Ny + J) * Nz + K] -= 2.0 * c
                else:
                    c0[fo[0, l + 1] + (I * Ny + J) * Nz + K] += c
    for i in range(nx):
        for j in range(1, ny):
            for k in range(nz):
                c = 0.5 * c1[fo[1, l] + (i * (ny + 1) + j) * nz + k]
                I, J, K = i // rx, j // ry, k // rz
                if (j - 1) // ry == J:
                    diag[co[l + 1] + (I * Ny + J) * Nz + K] -= 2.0 * c
                else:
                    c1[fo[1, l + 1] + (I * (Ny + 1) + J) * Nz + K] += c
    for i in range(nx):
        for j in range(ny):
            for k in range(1, nz):
                c = 0.5 * c2[fo[2, l] + (i * ny + j) * (nz + 1) + k]
                I, J, K = i // rx, j // ry, k // rz
                if (k - 1) // rz == K:
                    diag[co[l + 1] + (I * Ny + J) * Nz + K] -= 2.0 * c
                else:
                    c2[fo[2, l + 1] + (I * Ny + J) * (Nz + 1) + K] += c
    # round-off can leave a tiny diagonal in an all-solid aggregate
    for P in range(co[l + 1], co[l + 1] + Nx * Ny * Nz):
        if diag[P] < 1e-300:
            diag[P] = 0.0


@njit
def _vcycle(b, x, r, diag, c0, c1, c2, co, fo, sh, ratio, nlev, coarse_sweeps):
    """x = M^-1 b on level 0 (x, r are work buffers over all levels)."""
    for l in range(nlev - 1):
        n = sh[l, 0] * sh[l, 1] * sh[l, 2]
        for P in range(co[l], co[l] + n):
            x[P] = 0.0
        _gs(l, x, b, diag, c0, c1, c2, co, fo, sh, True)
        _apply(l, x, r, diag, c0, c1, c2, co, fo, sh)
        # restrict the residual into the next level's right-hand side
        nx, ny, nz = sh[l, 0], sh[l, 1], sh[l, 2]
        Ny, Nz = sh[l + 1, 1], sh[l + 1, 2]
        m = sh[l + 1, 0] * Ny * Nz
        for P in range(co[l + 1], co[l + 1] + m):
            b[P] = 0.0
        for i in range(nx):
            for j in range(ny):
                for k in range(nz):
                    P = co[l] + (i * ny + j) * nz + k
                    Pc = co[l + 1] + ((i // ratio[l, 0]) * Ny + j // ratio[l, 1]) * Nz + k // ratio[l, 2]
                    b[Pc] += b[P] - r[P]
    L = nlev - 1
    n = sh[L, 0] * sh[L, 1] * sh[L, 2]
    for P in range(co[L], co[L] + n):
        x[P] = 0.0
    for _ in range(coarse_sweeps):
        _gs(L, x, b, diag, c0, c1, c2, co, fo, sh, True)
        _gs(L, x, b, diag, c0, c1, c2, co, fo, sh, False)
    for l in range(nlev - 2, -1, -1):
        nx, ny, nz = sh[l, 0], sh[l, 1], sh[l, 2]
        Ny, Nz = sh[l + 1, 1], sh[l + 1, 2]
        for i in range(nx):
            for j in range(ny):
                for k in range(nz):
                    P = co[l] + (i * ny + j) * nz + k
                    Pc = co[l + 1] + ((i // ratio[l, 0]) * Ny + j // ratio[l, 1]) * Nz + k // ratio[l, 2]
                    if diag[P] != 0.0:
                        x[P] += x[Pc]
        _gs(l, x, b, diag, c0, c1, c2, co, fo, sh, False)


@njit
def _pcg(rhs, p, vol_dt, tol, max_iter, singular, diag, c0, c1, c2, co, fo, sh, ratio, nlev,
         coarse_sweeps, b, x, r, res, z, q, d):
    """Solve A p = rhs on level 0 (p holds the first guess).  Returns
    (iterations, final max |r| dt / V)."""
    n0 = sh[0, 0] * sh[0, 1] * sh[0, 2]
    for l in range(nlev - 1):
        _coarsen(l, diag, c0, c1, c2, co, fo, sh, ratio)
    if singular:
        s, m = 0.0, 0
        for P in range(n0):
            if diag[P] != 0.0:
                s += rhs[P]
                m += 1
        if m > 0:
            for P in range(n0):
                if diag[P] != 0.0:
                    rhs[P] -= s / m
    _apply(0, p, res, diag, c0, c1, c2, co, fo, sh)
    err = 0.0
    for P in range(n0):
        res[P] = rhs[P] - res[P] if diag[P] != 0.0 else 0.0
        if diag[P] == 0.0:
            p[P] = 0.0
        err = max(err, abs(res[P]) * vol_dt[P])
    if err <= tol:
        return 0, err
    for P in range(n0):
        b[P] = res[P]
    _vcycle(b, x, r, diag, c0, c1, c2, co, fo, sh, ratio, nlev, coarse_sweeps)
    rz = 0.0
    for P in range(n0):
        z[P] = x[P]
        d[P] = z[P]
        rz += res[P] * z[P]
    it = 0
    while it < max_iter:
        it += 1
        _apply(0, d, q, diag, c0, c1, c2, co, fo, sh)
        dq = 0.0
        for P in range(n0):
            dq += d[P] * q[P]
        if dq <= 0.0:
            break
        a = rz / dq
        err = 0.0
        for P in range(n0):
            p[P] += a * d[P]
            res[P] -= a * q[P]
            err = max(err, abs(res[P]) * vol_dt[P])
        if err <= tol:
            break
        for P in range(n0):
            b[P] = res[P]
        _vcycle(b, x, r, diag, c0, c1, c2, co, fo, sh, ratio, nlev, coarse_sweeps)
        rz_new = 0.0
        for P in range(n0):
            rz_new += res[P] * x[P]
        beta = rz_new / rz
        rz = rz_new
        for P in range(n0):
            d[P] = x[P] + beta * d[P]
    if singular:
        s, m = 0.0, 0
        for P in range(n0):
            if diag[P] != 0.0:
                s += p[P]
                m += 1
        for P in range(n0):
            if diag[P] != 0.0:
                p[P] -= s / max(m, 1)
    return it, err


class Hierarchy:
    """Level shapes and flat buffers for a grid of ``n`` cells."""

    def __init__(self, n):
        shapes, ratios = [tuple(n)], []
        while np.prod(shapes[-1]) > COARSEST_CELLS and max(shapes[-1]) > 2:
            s = shapes[-1]
            r = tuple(2 if m > 1 else 1 for m in s)
            ratios.append(r)
            shapes.append(tuple((m + q - 1) // q for m, q in zip(s, r)))
        ratios.append((1, 1, 1))
        self.nlev = len(shapes)
        self.sh = np.array(shapes, np.int64)
        self.ratio = np.array(ratios, np.int64)
        cells = self.sh.prod(axis=1)
        self.co = np.concatenate([[0], np.cumsum(cells)]).astype(np.int64)
        self.fo = np.zeros((3, self.nlev + 1), np.int64)
        for d in range(3):
            nf = np.array([c // s[d] * (s[d] + 1) for c, s in zip(cells, self.sh)])
            self.fo[d] = np.concatenate([[0], np.cumsum(nf)])
        tot = int(self.co[-1])
        self.diag = np.zeros(tot)
        self.c = [np.zeros(int(self.fo[d, -1])) for d in range(3)]
        self.work = [np.zeros(tot) for _ in range(3)] + [np.zeros(int(cells[0])) for _ in range(4)]

    def load(self, coef, diag):
        n0 = int(self.sh[0].prod())
        self.diag[:n0] = diag.ravel()
        for d in range(3):
            m = coef[d].size
            self.c[d][:m] = coef[d].ravel()


class MultigridPCG:
    """CG preconditioned by a geometric-multigrid V-cycle (the default solver).

    ``tolerance``: the largest volume change per step a cell may keep,
    |div u| dt [-]; ``max_iterations``: CG iterations before the step is
    reported as not converged; ``coarse_sweeps``: symmetric Gauss-Seidel
    sweeps on the coarsest level.
    """

    name = "mg-pcg"

    def __init__(self, tolerance=1e-10, max_iterations=200, coarse_sweeps=10):
        self.tolerance, self.max_iterations, self.coarse_sweeps = tolerance, max_iterations, coarse_sweeps
        self.h = None

    def solve(self, problem, dt, singular=False):
        """Fills ``problem.p`` (warm-started from its current values); returns (iterations, residual)."""
        gr = problem.grid
        if self.h is None:
            self.h = Hierarchy(gr.n)
            self._vol_dt = np.empty(gr.n_cells)
        h = self.h
        h.load(problem.coef, problem.diag)
        self._vol_dt[:] = (dt / problem.grid.volume[gr.interior()]).ravel()
        p = problem.p.reshape(-1)
        rhs = problem.rhs.reshape(-1).copy()
        it, err = _pcg(rhs, p, self._vol_dt, self.tolerance, self.max_iterations, singular,
                       h.diag, h.c[0], h.c[1], h.c[2], h.co, h.fo, h.sh, h.ratio, h.nlev,
                       self.coarse_sweeps, *h.work)
        return int(it), float(err)
