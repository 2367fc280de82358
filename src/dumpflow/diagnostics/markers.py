"""Massless marker particles carried by the water, for the pictures only
(the paper used about 38,000).  They follow the fluid velocity interpolated
linearly from the staggered faces, by Heun's method (explicit trapezoid)
each fluid step, and are kept inside the grid; they act on nothing.
"""
from __future__ import annotations

import numpy as np

from .._numba import njit, njit_parallel, prange, use_threads_for
from ..coupling.interpolation import point_weights


@njit
def _component_at(x, y, z, u, ax, ay, az, g, flat):
    """One velocity component, linear between its faces, at a point (no allocation)."""
    gx, gy, gz = g
    i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(ax, ay, az, x, y, z, flat)
    if flat:
        return ((1 - wx) * ((1 - wy) * u[i0 + gx, j0 + gy, 0] + wy * u[i0 + gx, j1 + gy, 0])
                + wx * ((1 - wy) * u[i1 + gx, j0 + gy, 0] + wy * u[i1 + gx, j1 + gy, 0]))
    v = 0.0
    for a, wa in ((i0, 1.0 - wx), (i1, wx)):
        for b, wb in ((j0, 1.0 - wy), (j1, wy)):
            v += wa * wb * ((1 - wz) * u[a + gx, b + gy, k0 + gz] + wz * u[a + gx, b + gy, k1 + gz])
    return v


@njit_parallel
def advect_markers(pos, dt, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat):
    """Heun's step for every marker (independent: a parallel loop), clamped to the grid."""
    for m in prange(pos.shape[0]):
        x, y, z = pos[m, 0], pos[m, 1], pos[m, 2]
        a0 = _component_at(x, y, z, u0, fx, cy, cz, g, flat)
        a1 = _component_at(x, y, z, u1, cx, fy, cz, g, flat)
        a2 = 0.0 if flat else _component_at(x, y, z, u2, cx, cy, fz, g, flat)
        xp, yp, zp = x + dt * a0, y + dt * a1, z + dt * a2
        b0 = _component_at(xp, yp, zp, u0, fx, cy, cz, g, flat)
        b1 = _component_at(xp, yp, zp, u1, cx, fy, cz, g, flat)
        b2 = 0.0 if flat else _component_at(xp, yp, zp, u2, cx, cy, fz, g, flat)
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
