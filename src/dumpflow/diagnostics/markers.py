"""Massless marker particles carried by the water, for the pictures only
(the paper used about 38,000).  They follow the fluid velocity interpolated
linearly from the staggered faces, by Heun's method (explicit trapezoid)
each fluid step, and are kept inside the grid; they act on nothing.

Because they act on nothing, their step runs in a background thread while the
model goes on with the next step (its DEM sub-steps need no marker), on a copy
of the step's velocity; whoever reads ``pos`` waits for it.  In the 2D hopper
the markers were 2.2 s of an 8 s run on one core while the second core idled.
The kernel is serial: the thread is the parallelism (and OpenMP teams started
from two threads at once are not safe on every threading layer).
"""
from __future__ import annotations

from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np

from .._numba import njit, njit_inline
from ..coupling.interpolation import face_and_centre_weights, uniform_scale


@njit_inline
def trilinear(u, i0, i1, wi, j0, j1, wj, k0, k1, wk, gx, gy, gz, flat):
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


@njit_inline
def velocity_at(x, y, z, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat, scale):
    """The water velocity at a point, each component linear between its own faces
    (u0 on x faces and y, z centres, ...); one search per axis serves all three;
    ``scale`` the three axes' ``uniform_scale`` of their faces."""
    gx, gy, gz = g[0], g[1], g[2]
    fi0, fi1, fwi, ci0, ci1, cwi = face_and_centre_weights(fx, cx, x, scale[0])
    fj0, fj1, fwj, cj0, cj1, cwj = face_and_centre_weights(fy, cy, y, scale[1])
    if flat:
        fk0 = fk1 = ck0 = ck1 = 0
        fwk = cwk = 0.0
    else:
        fk0, fk1, fwk, ck0, ck1, cwk = face_and_centre_weights(fz, cz, z, scale[2])
    a0 = trilinear(u0, fi0, fi1, fwi, cj0, cj1, cwj, ck0, ck1, cwk, gx, gy, gz, flat)
    a1 = trilinear(u1, ci0, ci1, cwi, fj0, fj1, fwj, ck0, ck1, cwk, gx, gy, gz, flat)
    a2 = 0.0 if flat else trilinear(u2, ci0, ci1, cwi, cj0, cj1, cwj, fk0, fk1, fwk, gx, gy, gz, flat)
    return a0, a1, a2


@njit
def advect_markers(pos, dt, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat):
    """Heun's step for every marker, clamped to the grid.  The loop is compiled twice, for a flat
    and for a full third axis, ``flat`` a constant in each: the compiler then drops the z axis's
    search and interpolation from the 2D loop instead of testing ``flat`` at every point (the 2D
    hopper's 38,000 markers, one step alone: 3.8-3.9 -> 2.9-3.1 ms, the same to the bit)."""
    if flat:
        _heun(pos, dt, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, True)
    else:
        _heun(pos, dt, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, False)


@njit_inline
def _heun(pos, dt, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat):
    scale = (uniform_scale(fx), uniform_scale(fy), uniform_scale(fz))
    for m in range(pos.shape[0]):
        x, y, z = pos[m, 0], pos[m, 1], pos[m, 2]
        a0, a1, a2 = velocity_at(x, y, z, u0, u1, u2, cx, cy, cz, fx, fy, fz, g, flat, scale)
        b0, b1, b2 = velocity_at(x + dt * a0, y + dt * a1, z + dt * a2, u0, u1, u2,
                                 cx, cy, cz, fx, fy, fz, g, flat, scale)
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
        self._pos = np.ascontiguousarray(pos)
        self._args = (*(np.ascontiguousarray(c) for c in gr.centres), *(np.ascontiguousarray(f) for f in gr.faces),
                      np.array(gr.g), gr.flat_z)
        self._pending = deque()         # the steps handed to the background, oldest first

    name = "markers"

    @property
    def pos(self) -> np.ndarray:
        """Positions [m] (count, 3), once the step in the background is done."""
        self.wait()
        return self._pos

    def wait(self) -> None:
        """Wait for the steps in the background (the first error, if any, is raised here)."""
        jobs, self._pending = self._pending or (), deque()
        for job in jobs:
            job.result()

    def positions_later(self) -> Future:
        """A copy of the positions once the step in the background is done, as a future: the copy
        is made in the markers' thread after that step and before the next, so a writer that
        hands it to a file written in the background does not wait for the step here (the
        hopper's ParaView frames, taken just after a step began, had each waited ~4.5 ms)."""
        if not self._pending:
            done: Future = Future()
            done.set_result(self._pos.copy())
            return done
        return _worker().submit(np.copy, self._pos)

    def checkpoint_state(self) -> dict:
        """What a checkpoint stores: the positions (the background step done first)."""
        return {"_pos": self.pos, "_pending": None}

    def __call__(self, model, dt):
        """The end-of-step callback (``models.contract``): carried by the fluid over the step,
        in the background (the velocity copied: the next step changes it in place), after the
        steps handed over before it; the model waits only when ``MAX_LAG`` steps are waiting."""
        pending = self._pending if self._pending is not None else deque()
        while pending and (pending[0].done() or len(pending) >= MAX_LAG):
            pending.popleft().result()
        vel = tuple(v.copy() for v in model.fluid.state.vel)
        pending.append(_worker().submit(advect_markers, self._pos, dt, *vel, *self._args))
        self._pending = pending

    def advect(self, fluid, dt):
        """One step now, in this thread."""
        self.wait()
        advect_markers(self._pos, dt, *fluid.state.vel, *self._args)


MAX_LAG = 4
"""Marker steps that may wait in the background before the model's thread waits for the oldest:
a step taken at the end of a fluid step had been waited for at the end of the next (2D hopper,
0.14 s of its run; 1.13 s with the markers' thread at nice 10, behind the figures for a core),
while the markers only need to keep up on the whole.  Each holds a copy of the velocity (~0.15 MB there)."""
_pool: ThreadPoolExecutor | None = None


def _worker() -> ThreadPoolExecutor:
    global _pool
    if _pool is None:
        _pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="dumpflow-markers")
    return _pool
