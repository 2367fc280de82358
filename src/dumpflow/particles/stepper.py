"""The DEM step, written out once as named phases.

    0. bodies       walls and fixed particles with a prescribed motion put at time t
                    (``motion.move_bodies``)
    1. neighbours   rebuild the Verlet lists when two particles, or a particle and a
                    moving body, may have closed the skin (``neighbors.lists_hold``, tested
                    once a particle or a body's point has moved > skin/2)
    2. contacts     contact + body forces and torques (forces.py)
    3. integrate    translation and rotation; loss and blow-up checks; the free hinges
                    turned by this step's torques (``hinge``)

``advance`` runs many steps inside one compiled call, so the per-step cost
is the kernels themselves and not Python.  It stops early (and says why in
its status) when a velocity is non-finite or past ``v_max``.
"""
from __future__ import annotations

from .._numba import njit
from .forces import contact_forces
from .hinge import turn_free_hinges
from .integrator import integrate
from .motion import mark_built, move_bodies
from .neighbors import _build, lists_hold


@njit
def advance(nsteps, p, nl, walls, wall_hist, law_p, law_rows, material, roll_p, dt, gravity, external,
            force, torque, contact_sum, tmask, rmask, lower, upper, cell_lo, inv_h, nc, skin,
            v_max, lost, drag_k, drag_vel, drag_impulse, bodies, t0, dp, rates):
    """Advance ``nsteps`` DEM steps from time ``t0`` [s] (the bodies' clock), the dashpots by
    the scheme ``dp`` with the particles' damping ``rates`` (``dashpot``).  Returns
    (neighbour list, steps done, rebuilds, newly lost, index of a diverged particle or -1)."""
    rebuilds = 0
    n_lost = 0
    need = False
    past = False                 # a particle has moved more than skin/2 since the last build
    for step in range(nsteps):
        # phase 0: bodies at t
        t = t0 + step * dt
        reach = move_bodies(bodies, t, p.pos, p.vel, p.omega, walls)
        # phase 1: neighbours
        if not need and (past or reach > 0.5 * skin):
            need = not lists_hold(p.pos, p.mobile, p.active, nl.ref_pos, reach, skin)
        if need:
            nl = _build(p, nl, cell_lo, inv_h, nc, skin, walls)
            mark_built(bodies, t)
            rebuilds += 1
        # phase 2: contacts
        contact_forces(p, nl, walls, wall_hist, law_p, law_rows, material, roll_p, dt, gravity,
                       external, force, torque, contact_sum, dp, rates)
        # phase 3: integrate (the particles, then the free hinges from the same contacts)
        moved, new_lost, bad = integrate(p, force, torque, dt, tmask, rmask, lower, upper,
                                         nl.ref_pos, 0.5 * skin, v_max, lost,
                                         drag_k, drag_vel, drag_impulse)
        turn_free_hinges(bodies, t, dt, p, nl, gravity, drag_k, drag_vel, external)
        n_lost += new_lost
        past = moved > 0
        need = new_lost > 0
        if bad >= 0:
            return nl, step + 1, rebuilds, n_lost, bad
    t = t0 + nsteps * dt
    reach = move_bodies(bodies, t, p.pos, p.vel, p.omega, walls)
    if not need and (past or reach > 0.5 * skin):
        need = not lists_hold(p.pos, p.mobile, p.active, nl.ref_pos, reach, skin)
    if need:
        nl = _build(p, nl, cell_lo, inv_h, nc, skin, walls)
        mark_built(bodies, t)
        rebuilds += 1
    return nl, nsteps, rebuilds, n_lost, -1
