"""Massless marker particles carried by the water, for the pictures only
(the paper used about 38,000).  They follow the fluid velocity interpolated
linearly from the staggered faces, by Heun's method (explicit trapezoid)
each fluid step, and are kept inside the grid; they act on nothing.
"""
from __future__ import annotations

import numpy as np

from .._numba import njit
from ..coupling.exchange import axis_weights


@njit
def _velocity_at(x, y, z, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat):
    gx, gy, gz = g
    out = np.zeros(3)
    vels = (u0, u1, u2)
    for d in range(2 if flat else 3):
        ax = fx if d == 0 else cx
        ay = fy if d == 1 else cy
        az = fz if d == 2 else cz
        i0, i1, wx = axis_weights(ax, x)
        j0, j1, wy = axis_weights(ay, y)
        if flat:
            k0, k1, wz = 0, 0, 0.0
        else:
            k0, k1, wz = axis_weights(az, z)
        v = 0.0
        for a, wa in ((i0, 1.0 - wx), (i1, wx)):
            for b, wb in ((j0, 1.0 - wy), (j1, wy)):
                for c, wc in ((k0, 1.0 - wz), (k1, wz)):
                    v += wa * wb * wc * vels[d][a + gx, b + gy, c + gz]
        out[d] = v
    return out


@njit
def advect_markers(pos, dt, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat):
    lo = np.array([fx[0], fy[0], fz[0]])
    hi = np.array([fx[-1], fy[-1], fz[-1]])
    for m in range(pos.shape[0]):
        x, y, z = pos[m, 0], pos[m, 1], pos[m, 2]
        v1 = _velocity_at(x, y, z, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat)
        xp, yp, zp = x + dt * v1[0], y + dt * v1[1], z + dt * v1[2]
        v2 = _velocity_at(xp, yp, zp, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat)
        q = (x + 0.5 * dt * (v1[0] + v2[0]), y + 0.5 * dt * (v1[1] + v2[1]), z + 0.5 * dt * (v1[2] + v2[2]))
        for d in range(3):
            pos[m, d] = min(max(q[d], lo[d]), hi[d])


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
            pos[:, d] = lo + w * (rng.random(len(pick)) if gr.active[d] else 0.5)
        self.pos = np.ascontiguousarray(pos)
        self._args = (*(np.ascontiguousarray(c) for c in gr.centres), *(np.ascontiguousarray(f) for f in gr.faces),
                      np.array(gr.g), gr.flat_z)

    def advect(self, fluid, dt):
        advect_markers(self.pos, dt, *fluid.state.vel, *self._args)
