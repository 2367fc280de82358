"""Massless marker particles carried by the water, for the pictures only
(the paper used about 38,000).  They follow the fluid velocity interpolated
linearly from the staggered faces, by Heun's method (explicit trapezoid)
each fluid step, and are kept inside the grid; they act on nothing.
"""
from __future__ import annotations

import numpy as np

from .._numba import njit, njit_parallel, prange, use_threads_for
from ..coupling.interpolation import face_and_centre_weights


@njit
def _linear(u, i0, i1, wi, j0, j1, wj, k0, k1, wk, gx, gy, gz, flat):
    """u interpolated linearly between the nodes (i, j, k) with the weights of node 1
    (padded by the ghost widths gx, gy, gz)."""
    if flat:
        return ((1 - wi) * ((1 - wj) * u[i0 + gx, j0 + gy, 0] + wj * u[i0 + gx, j1 + gy, 0])
                + wi * ((1 - wj) * u[i1 + gx, j0 + gy, 0] + wj * u[i1 + gx, j1 + gy, 0]))
    a, b = k0 + gz, k1 + gz
    lo = ((1 - wi) * ((1 - wj) * u[i0 + gx, j0 + gy, a] + wj * u[i0 + gx, j1 + gy, a])
          + wi * ((1 - wj) * u[i1 + gx, j0 + gy, a] + wj * u[i1 + gx, j1 + gy, a]))
    hi = ((1 - wi) * ((1 - wj) * u[i0 + gx, j0 + gy, b] + wj * u[i0 + gx, j1 + gy, b])
          + wi * ((1 - wj) * u[i1 + gx, j0 + gy, b] + wj * u[i1 + gx, j1 + gy, b]))
    return (1 - wk) * lo + wk * hi


@njit
def velocity_at(x, y, z, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat):
    """The water velocity at a point, each component linear between its own faces
    (u0 on x faces and y, z centres, ...); one search per axis serves all three."""
    gx, gy, gz = g[0], g[1], g[2]
    fi0, fi1, fwi, ci0, ci1, cwi = face_and_centre_weights(fx, cx, x)
    fj0, fj1, fwj, cj0, cj1, cwj = face_and_centre_weights(fy, cy, y)
    if flat:
        fk0 = fk1 = ck0 = ck1 = 0
        fwk = cwk = 0.0
    else:
        fk0, fk1, fwk, ck0, ck1, cwk = face_and_centre_weights(fz, cz, z)
    a0 = _linear(u0, fi0, fi1, fwi, cj0, cj1, cwj, ck0, ck1, cwk, gx, gy, gz, flat)
    a1 = _linear(u1, ci0, ci1, cwi, fj0, fj1, fwj, ck0, ck1, cwk, gx, gy, gz, flat)
    a2 = 0.0 if flat else _linear(u2, ci0, ci1, cwi, cj0, cj1, cwj, fk0, fk1, fwk, gx, gy, gz, flat)
    return a0, a1, a2


@njit_parallel
def advect_markers(pos, dt, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat):
    """Heun's step for every marker (independent: a parallel loop), clamped to the grid."""
    for m in prange(pos.shape[0]):
        x, y, z = pos[m, 0], pos[m, 1], pos[m, 2]
        a0, a1, a2 = velocity_at(x, y, z, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat)
        b0, b1, b2 = velocity_at(x + dt * a0, y + dt * a1, z + dt * a2, u0, u1, u2,
                                 cx, cy, cz, fx, fy, fz, g, flat)
        pos[m, 0] = min(max(x + 0.5 * dt * (a0 + b0), fx[0]), fx[-1])
        pos[m, 1] = min(max(y + 0.5 * dt * (a1 + b1), fy[0]), fy[-1])
        pos[m, 2] = min(max(z + 0.5 * dt * (a2 + b2), fz[0]), fz[-1])


class Markers:
    """``count`` markers seeded on a regular lattice in the cells that start
    with water (F > 1/2), jittered by ``seed``."""

    def __init__(self, fluid, count=38000, seed=1):
        gr = fluid.grid
        F = fluid.water_fraction()
        wet = np.argwhere(F > 0.5)
        rng = np.random.default_rng(seed)
        pick = wet[rng.integers(0, len(wet), count)] if len(wet) else np.zeros((0, 3), int)
        pos = np.zeros((len(pick), 3))
        for d in range(3):
            f = gr.faces[d]
            lo, w = f[pick[:, d]], np.diff(f)[pick[:, d]]
            # on a flat axis at its lower face, where the particles of a 2D case are
            pos[:, d] = lo + w * (rng.random(len(pick)) if gr.active[d] else 0.0)
        self.pos = np.ascontiguousarray(pos)
        self._args = (*(np.ascontiguousarray(c) for c in gr.centres), *(np.ascontiguousarray(f) for f in gr.faces),
                      np.array(gr.g), gr.flat_z)

    name = "markers"

    def __call__(self, model, dt):
        """The end-of-step callback (``models.contract``): carried by the fluid over the step."""
        self.advect(model.fluid, dt)

    def advect(self, fluid, dt):
        use_threads_for(len(self.pos))
        advect_markers(self.pos, dt, *fluid.state.vel, *self._args)
