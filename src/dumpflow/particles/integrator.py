"""Explicit time integration of translation and rotation (SPEC eq. 1-2).

Symplectic (semi-implicit) Euler, with the fluid's drag implicit::

    v <- (v + dt F / m + c u_f) / (1 + c),  c = dt K / m,   x <- x + dt v,   w <- w + dt T / I

F holds contacts, gravity and the held pressure-gradient force; K [kg/s] and
the fluid velocity u_f at the particle are frozen over a coupled step
(``coupling.exchange``), so a bead relaxes towards the water without
overshoot at any c, and ``drag_impulse`` adds up what the drag gave it,
K (u_f - v) dt with the new v, for the fluid's reaction.  Without a fluid K = 0
and the update is the plain one, to the bit.

It is the scheme of most DEM codes at this order: stable for an undamped
contact up to omega dt < 2, and for the damped one up to the bound in
``timestep.py``.  ``motion`` masks the components that may change, which is
how a planar (2D) case keeps its spheres in the x-y plane: translation
(1, 1, 0) and rotation (0, 0, 1).  Spheres keep their 3D mass and inertia.

The loop skips what changes no value: the drag's division and its arrays where
c = 0 (no fluid, or a bead in the air), and a masked rotation.  Measured on settled beds, one
thread, the same values after the same steps (a zero velocity's sign aside): the kernel
110 -> 80 us a step for 6,100 beads (its arrays outgrow the L2 cache, so what it does not read
counts) and 12.5 -> 10 us for 660; the contacts and the integration together 3-5 % faster on
settle-box and settle-slab.  Merging the integration into the force kernel's sums (one loop
less, the force in registers) ran at 0.99-1.01 of the speed on settle-slab and 0.95-1.06,
mostly slower, on settle-box: not kept.
"""
from __future__ import annotations

import numpy as np

from .._numba import njit_parallel, prange

# status codes a kernel reports back
OK, NONFINITE = 0, 1


@njit_parallel
def integrate(p, force, torque, dt, tmask, rmask, lower, upper, nl_ref, half_skin, v_max, lost,
              drag_k, drag_vel, drag_impulse):
    """Advance mobile particles one step.  Particles that leave the domain
    box become inactive and are flagged in ``lost``.  Returns (number of
    particles past half the skin, number newly lost, index of a particle with
    a non-finite or too fast velocity or -1)."""
    pos, vel, om = p.pos, p.vel, p.omega
    n = pos.shape[0]
    moved = 0
    newly_lost = 0
    n_bad = 0
    hs2 = half_skin * half_skin
    vmax2 = v_max * v_max
    for i in prange(n):
        if not (p.mobile[i] and p.active[i]):
            continue
        im, ii = p.inv_mass[i], p.inv_inertia[i]
        c = dt * drag_k[i] * im
        cm = c * p.mass[i]
        d2 = 0.0
        v2 = 0.0
        out = False
        for a in range(3):
            v = vel[i, a]
            if tmask[a] != 0.0:
                if c == 0.0:                # no drag (out of the water, no fluid): the same v
                    v = v + dt * force[i, a] * im
                else:
                    u = drag_vel[i, a]
                    v = (v + dt * force[i, a] * im + c * u) / (1.0 + c)
                    drag_impulse[i, a] += cm * (u - v)
                vel[i, a] = v
            x = pos[i, a] + dt * v
            pos[i, a] = x
            out |= tmask[a] != 0.0 and (x < lower[a] or x > upper[a])
            if rmask[a] != 0.0:
                om[i, a] += dt * torque[i, a] * ii
            r = x - nl_ref[i, a]
            d2 += r * r
            v2 += v * v
        if not (v2 <= vmax2):           # catches NaN too
            n_bad += 1
        if d2 > hs2:
            moved += 1
        if out:
            p.active[i] = False
            lost[i] = True
            newly_lost += 1
    first_bad = -1
    if n_bad > 0:                       # rare: find the first offender for the message
        for i in range(n):
            if p.mobile[i] and p.active[i]:
                v2 = vel[i, 0] ** 2 + vel[i, 1] ** 2 + vel[i, 2] ** 2
                if not (v2 <= vmax2):
                    first_bad = i
                    break
    return moved, newly_lost, first_bad


def motion_masks(dimension: int):
    """Translation and rotation masks for a 2D (planar x-y) or 3D case."""
    if dimension == 2:
        return np.array([1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    return np.ones(3), np.ones(3)
