"""Conjugate gradients preconditioned by one geometric-multigrid V-cycle.

The fast solver of the pressure system of ``operator.py``.  Coarse levels
aggregate 2 cells per active axis (an odd last cell stays alone; a flat axis
is never coarsened), with the Galerkin operator of piecewise-constant
interpolation, ``A_c = 1/2 P^T A P``: the coupling of two coarse cells is half
the sum of the fine couplings across their common face.  The factor 1/2 is
the over-correction that piecewise-constant aggregation needs to match the
re-discretised operator on a uniform grid (Braess 1995); the Galerkin form
keeps the 1000x density jumps at the free surface inside the coarse
coefficients, where re-discretisation would smear them.  Smoothing is
``smoothing`` red-black Gauss-Seidel sweeps before and as many in the
reverse colour order after the coarse correction, so the V-cycle is a symmetric preconditioner and CG applies
(Tatebe 1993).  All levels live in flat buffers so that a whole solve is one
compiled call; the couplings are stored per cell and direction (west, east,
south, north, back, front), so that every kernel is one flat loop over the
cells of a level with fixed strides.

Convergence: the solve stops when every cell's residual, as a volume change
per step, ``|r_P| dt / V_P``, is below ``tolerance``.
"""
from __future__ import annotations

import numpy as np

from ..._numba import njit

COARSEST_CELLS = 16
U = np.uint64


@njit
def _apply(l, x, out, diag, C, co, sh):
    """out = A x on level l.

    No bounds tests: a coupling through a side of the grid is zero and every
    level sits inside margins of zeros (``Hierarchy``), so a neighbour index
    past a side reads a finite number that is multiplied by 0.  Indices are
    unsigned so that Numba emits no negative-index wraparound, which kept
    these loops from vectorising (6.7x slower, measured)."""
    ny, nz = sh[l, 1], sh[l, 2]
    sx = U(ny * nz)
    one = U(1)
    snz = U(nz)
    cw, ce, cs, cn, cb, cf = C[0], C[1], C[2], C[3], C[4], C[5]
    lo, n = co[l], co[l + 1] - co[l]
    if nz == 1:                    # 2D: the z couplings are zero, skip them
        for q in range(n):
            P = U(lo + q)
            out[P] = (diag[P] * x[P] - cw[P] * x[P - sx] - ce[P] * x[P + sx] - cs[P] * x[P - one]
                      - cn[P] * x[P + one])
        return
    for q in range(n):
        P = U(lo + q)
        out[P] = (diag[P] * x[P] - cw[P] * x[P - sx] - ce[P] * x[P + sx] - cs[P] * x[P - snz]
                  - cn[P] * x[P + snz] - cb[P] * x[P - one] - cf[P] * x[P + one])


@njit
def _gs_colour(l, x, b, idiag, C, co, sh, colour):
    """Gauss-Seidel on the cells of one colour, (i + j + k) % 2 == colour: no
    cell of a colour depends on another of the same colour, so the sweep
    has no loop-carried dependency (lexicographic Gauss-Seidel waited on the
    previous cell's result: 2x slower here).  Unsigned indices as in _apply."""
    nx, ny, nz = sh[l, 0], sh[l, 1], sh[l, 2]
    sx = U(ny * nz)
    one = U(1)
    snz = U(nz)
    cw, ce, cs, cn, cb, cf = C[0], C[1], C[2], C[3], C[4], C[5]
    if nz == 1:
        for i in range(nx):
            base = co[l] + i * ny
            j0 = (i + colour) % 2
            for q in range((ny - j0 + 1) // 2):
                P = U(base + j0 + 2 * q)
                x[P] = (b[P] + cw[P] * x[P - sx] + ce[P] * x[P + sx] + cs[P] * x[P - one]
                        + cn[P] * x[P + one]) * idiag[P]
        return
    for i in range(nx):
        for j in range(ny):
            base = co[l] + (i * ny + j) * nz
            k0 = (i + j + colour) % 2
            for q in range((nz - k0 + 1) // 2):
                P = U(base + k0 + 2 * q)
                x[P] = (b[P] + cw[P] * x[P - sx] + ce[P] * x[P + sx] + cs[P] * x[P - snz] + cn[P] * x[P + snz]
                        + cb[P] * x[P - one] + cf[P] * x[P + one]) * idiag[P]


@njit
def _gs(l, x, b, idiag, C, co, sh, forward):
    """One red-black Gauss-Seidel sweep: red then black (forward) or black
    then red (backward), so that pre- and post-smoothing are adjoint and the
    V-cycle stays a symmetric preconditioner for CG."""
    first = 0 if forward else 1
    _gs_colour(l, x, b, idiag, C, co, sh, first)
    _gs_colour(l, x, b, idiag, C, co, sh, 1 - first)


@njit
def _coarsen(l, diag, C, co, sh, agg, scale):
    """Level l+1 operator = scale x P^T A_l P over the aggregates ``agg``.

    A fine coupling inside an aggregate cancels from the coarse diagonal (it
    is met from both of its cells); one across aggregates adds to the coarse
    coupling in the same direction.  A coupling through a side is zero, so
    which branch it takes does not matter."""
    ny, nz = sh[l, 1], sh[l, 2]
    stride = (U(ny * nz), U(ny * nz), U(nz), U(nz), U(1), U(1))
    for P in range(co[l + 1], co[l + 2]):
        diag[P] = 0.0
        for c in range(6):
            C[c, P] = 0.0
    lo, n = co[l], co[l + 1] - co[l]
    ndir = 4 if nz == 1 else 6
    for q in range(n):
        P = U(lo + q)
        Pc = agg[P]
        dg = diag[P]
        for c in range(ndir):
            v = C[c, P]
            if v == 0.0:
                continue
            N = P - stride[c] if c % 2 == 0 else P + stride[c]
            if agg[N] == Pc:
                dg -= v
            else:
                C[c, Pc] += scale * v
        diag[Pc] += scale * dg
    for P in range(co[l + 1], co[l + 2]):
        if diag[P] < 1e-300:   # round-off in an aggregate of solid cells
            diag[P] = 0.0


@njit
def _restrict(l, b, r, co, agg):
    """b[l+1] = aggregate sums of the residual b[l] - r[l] (``agg``: the coarse cell of each fine cell)."""
    for P in range(co[l + 1], co[l + 2]):
        b[P] = 0.0
    lo, n = co[l], co[l + 1] - co[l]
    for q in range(n):
        P = U(lo + q)
        b[agg[P]] += b[P] - r[P]


@njit
def _prolong_add(l, x, idiag, co, agg):
    """x[l] += the coarse correction x[l+1], constant over each aggregate."""
    lo, n = co[l], co[l + 1] - co[l]
    for q in range(n):
        P = U(lo + q)
        if idiag[P] != 0.0:
            x[P] += x[agg[P]]


@njit
def _vcycle(b, x, r, diag, idiag, C, co, sh, agg, nlev, coarse_sweeps, nsmooth):
    """x[0] = M^-1 b[0] by one V-cycle from zero (x, r: work over all levels).

    Written as two loops over the levels, not as a recursion: a recursive
    kernel loaded from Numba's on-disk cache crashed (segfault) here."""
    for l in range(nlev - 1):
        for P in range(co[l], co[l + 1]):
            x[P] = 0.0
        for _ in range(nsmooth):
            _gs(l, x, b, idiag, C, co, sh, True)
        _apply(l, x, r, diag, C, co, sh)
        _restrict(l, b, r, co, agg)
    L = nlev - 1
    for P in range(co[L], co[L + 1]):
        x[P] = 0.0
    for _ in range(coarse_sweeps):
        _gs(L, x, b, idiag, C, co, sh, True)
        _gs(L, x, b, idiag, C, co, sh, False)
    for l in range(nlev - 2, -1, -1):
        _prolong_add(l, x, idiag, co, agg)
        for _ in range(nsmooth):
            _gs(l, x, b, idiag, C, co, sh, False)


@njit
def _pcg(rhs, p, vol_dt, tol, max_iter, singular, diag, idiag, C, co, sh, ratio, agg, nlev,
         coarse_sweeps, nsmooth, scale, b, x, r, res, q, d, pf):
    """Solve A p = rhs on level 0 (p holds the first guess).  Returns
    (iterations, final max |r| dt / V).  Work vectors span all levels and margins."""
    n0 = co[1] - co[0]
    o = co[0]
    for l in range(nlev - 1):
        _coarsen(l, diag, C, co, sh, agg, scale)
    for P in range(diag.size):
        idiag[P] = 1.0 / diag[P] if diag[P] > 0.0 else 0.0
    if singular:
        s, m = 0.0, 0
        for P in range(n0):
            if diag[o + P] != 0.0:
                s += rhs[P]
                m += 1
        if m > 0:
            for P in range(n0):
                if diag[o + P] != 0.0:
                    rhs[P] -= s / m
    for P in range(n0):
        pf[o + P] = p[P] if diag[o + P] != 0.0 else 0.0
    _apply(0, pf, res, diag, C, co, sh)
    err = 0.0
    for P in range(n0):
        res[o + P] = rhs[P] - res[o + P] if diag[o + P] != 0.0 else 0.0
        err = max(err, abs(res[o + P]) * vol_dt[P])
    it = 0
    if err > tol:
        for P in range(o, o + n0):
            b[P] = res[P]
        _vcycle(b, x, r, diag, idiag, C, co, sh, agg, nlev, coarse_sweeps, nsmooth)
        rz = 0.0
        for P in range(o, o + n0):
            d[P] = x[P]
            rz += res[P] * x[P]
        while it < max_iter:
            it += 1
            _apply(0, d, q, diag, C, co, sh)
            dq = 0.0
            for P in range(o, o + n0):
                dq += d[P] * q[P]
            if dq <= 0.0:
                break
            a = rz / dq
            err = 0.0
            for P in range(n0):
                pf[o + P] += a * d[o + P]
                res[o + P] -= a * q[o + P]
                err = max(err, abs(res[o + P]) * vol_dt[P])
            if err <= tol:
                break
            for P in range(o, o + n0):
                b[P] = res[P]
            _vcycle(b, x, r, diag, idiag, C, co, sh, agg, nlev, coarse_sweeps, nsmooth)
            rz_new = 0.0
            for P in range(o, o + n0):
                rz_new += res[P] * x[P]
            beta = rz_new / rz
            rz = rz_new
            for P in range(o, o + n0):
                d[P] = x[P] + beta * d[P]
    if singular:
        s, m = 0.0, 0
        for P in range(o, o + n0):
            if diag[P] != 0.0:
                s += pf[P]
                m += 1
        for P in range(o, o + n0):
            if diag[P] != 0.0:
                pf[P] -= s / max(m, 1)
    for P in range(n0):
        p[P] = pf[o + P]
    return it, err


class Hierarchy:
    """Level shapes and flat buffers for a grid of ``n`` cells.

    Cells of level l occupy ``[co[l], co[l+1])`` of every buffer, after a
    margin of zeros as wide as the largest stride and with one after the
    last level, so that the kernels need no bounds tests."""

    def __init__(self, n):
        shapes, ratios = [tuple(n)], []
        while np.prod(shapes[-1]) > COARSEST_CELLS and max(shapes[-1]) > 2:
            s = shapes[-1]
            r = tuple(2 if m > 1 else 1 for m in s)
            ratios.append(r)
            shapes.append(tuple((m + q - 1) // q for m, q in zip(s, r)))
        ratios.append((1, 1, 1))
        self.nlev = len(shapes)
        self.sh = np.array(shapes + [(0, 0, 0)], np.int64)
        self.ratio = np.array(ratios, np.int64)
        cells = self.sh[:-1].prod(axis=1)
        margin = int(max(s[1] * s[2] for s in self.sh)) + 1
        self.co = (margin + np.concatenate([[0], np.cumsum(cells)])).astype(np.int64)
        tot = int(self.co[-1]) + margin
        self.diag = np.zeros(tot)
        self.idiag = np.zeros(tot)
        self.C = np.zeros((6, tot))
        self.work = [np.zeros(tot) for _ in range(7)]
        # the coarse cell of every fine cell, level by level (unsigned: see _apply)
        self.agg = np.zeros(tot, np.uint64)
        for l in range(self.nlev - 1):
            s, S, r = self.sh[l], self.sh[l + 1], self.ratio[l]
            i, j, k = np.meshgrid(np.arange(s[0]), np.arange(s[1]), np.arange(s[2]), indexing="ij")
            Pc = self.co[l + 1] + ((i // r[0]) * S[1] + j // r[1]) * S[2] + k // r[2]
            self.agg[self.co[l]:self.co[l + 1]] = Pc.ravel()

    def load(self, coef, diag):
        """Level 0 from the compact face couplings of ``operator.PressureProblem``."""
        o, n0 = int(self.co[0]), int(self.co[1] - self.co[0])
        self.diag[o:o + n0] = diag.ravel()
        sl = slice(o, o + n0)
        c0, c1, c2 = coef
        self.C[0, sl] = c0[:-1].ravel()
        self.C[1, sl] = c0[1:].ravel()
        self.C[2, sl] = c1[:, :-1].ravel()
        self.C[3, sl] = c1[:, 1:].ravel()
        self.C[4, sl] = c2[:, :, :-1].ravel()
        self.C[5, sl] = c2[:, :, 1:].ravel()


class MultigridPCG:
    """CG preconditioned by a geometric-multigrid V-cycle (the default solver).

    ``tolerance``: the largest volume change per step a cell may keep,
    |div u| dt [-]; ``max_iterations``: CG iterations before the step is
    reported as not converged; ``coarse_sweeps``: symmetric Gauss-Seidel
    sweeps on the coarsest level.
    """

    name = "mg-pcg"

    def __init__(self, tolerance=1e-8, max_iterations=200, coarse_sweeps=10, smoothing=2, coarse_scale=0.5):
        self.tolerance, self.max_iterations, self.coarse_sweeps = tolerance, max_iterations, coarse_sweeps
        self.smoothing, self.coarse_scale = smoothing, coarse_scale
        self.h = None
        self._p_prev, self._dt_prev = None, 0.0      # the first guess: last two pressures

    def project(self, problem, state, dt, singular=False):
        """The projection phase: the pressure whose gradient makes div(a u) = -da/dt from u*, and
        u corrected by it; returns (iterations, residual)."""
        pb, s = problem, state
        pb.divergence(s.ustar, s.void_fraction_face, s.dvoid_dt, out=pb.rhs)
        pb.rhs *= -1.0
        # first guess: last pressure extrapolated linearly in time
        if self._p_prev is not None and self._dt_prev > 0:
            p_now = pb.p.copy()
            pb.p += (pb.p - self._p_prev) * (dt / self._dt_prev)
            self._p_prev = p_now
        else:
            self._p_prev = pb.p.copy()
        self._dt_prev = dt
        it, err = self.solve(pb, dt, singular)
        for d in range(3):
            s.vel[d][...] = s.ustar[d]
        pb.correct(s.vel, s.rho_face, dt)
        return it, err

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
                       h.diag, h.idiag, h.C, h.co, h.sh, h.ratio, h.agg, h.nlev,
                       self.coarse_sweeps, self.smoothing, self.coarse_scale, *h.work)
        return int(it), float(err)
