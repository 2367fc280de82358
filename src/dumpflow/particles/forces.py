"""Contact and body forces on every mobile particle (SPEC eq. 1-2).

    F_i = m_i g + F_ext,i + sum_j F_ij + sum_walls F_iw
    T_i = sum_j (r_i n_ij) x F_t,ij + M_roll,ij

Two passes over the neighbour lists, both parallel without locks:

1. **pairs**: each pair once, by the particle of lower index (a pair with a fixed
   particle by the mobile one), written to both of its list entries: the force,
   torque and tangential history of each side.  The formulas are written so that
   the view from j (n, v_t and xi negated) is exactly the negated result
   (Newton's third law to round-off), so j's entry is filled from i's
   evaluation bit for bit as j would have computed it.  Evaluating each pair from
   both sides, as this kernel did before, cost twice the contact law.
2. **sums**: each particle adds its entries in list order, then the walls the
   list names, gravity and the external force; it writes only itself.

The contact law and rolling law are pointwise functions chosen by the type of
their parameter tuples (``law_dispatcher``); the contact law's parameters come from a table of
materials x materials (one entry without materials: then the law itself, no row is built;
settle-box runs at the same 5.8-6.3e6 particle-steps/s as before the table, alternated runs), the
pair's row by the two materials, a wall's by the particle's material with the case's law; Numba compiles one kernel per
combination, so the loop never branches on the model.

The history arrays are taken out of the neighbour-list tuple before the
parallel loop and written element by element: writing them through the
tuple attribute inside ``prange`` was silently lost (found by the
tangential-history test).

The list entries and the walls are read with unsigned indices (``U``): a signed index makes
Numba wrap a negative one around, a shift, mask and add at every read.  On settle-slab's
settled bed (1,508 pairs, one thread; three blocks of 400 calls, the histories put back before
each) the pair pass took 0.89-0.97 and the sum pass 0.85-0.96 of the time, the same to the bit.
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import njit_inline, njit_parallel, prange
from .contact_laws import contact_law, law_row
from .dashpot import ACTIVE, RATES, dashpot_scales, read_two, write_two
from .tangential import rolling_torque, tangential_force
from .walls import wall_direction

U = np.uint64


@njit_inline
def contact(law_p, roll_p, dt,
            nx, ny, nz, delta, ri, rj, m_eff, r_eff,
            vx, vy, vz, wix, wiy, wiz, wjx, wjy, wjz, xx, xy, xz, dp, rates_i, rates_j, mob_i, mob_j):
    """One contact seen from body i: n points from i to j, v = v_i - v_j,
    w_i, w_j the angular velocities; ``dp`` the dashpots' scheme with the bodies' damping
    rates and mobilities (``dashpot``).  Returns the force on i, the torque on i, the new
    tangential history, F_n, the tangential force and the rolling torque, and the dashpots
    acting (c_n, c_t; 0 where the force is clipped or the contact slides).  Inlined into the
    kernel: as a call its 30 arguments and 18 results went through the stack (settle-box's
    force kernel ~1,350 -> ~1,100 us a step, the same arithmetic)."""
    # relative velocity of the contact point: v_i - v_j + (r_i w_i + r_j w_j) x n
    sx, sy, sz = ri * wix + rj * wjx, ri * wiy + rj * wjy, ri * wiz + rj * wjz
    cvx = vx + (sy * nz - sz * ny)
    cvy = vy + (sz * nx - sx * nz)
    cvz = vz + (sx * ny - sy * nx)
    vn = cvx * nx + cvy * ny + cvz * nz
    vtx, vty, vtz = cvx - vn * nx, cvy - vn * ny, cvz - vn * nz
    f_el, cn, kt, ct, mu = contact_law(law_p, delta, r_eff, m_eff)
    sn, st = dashpot_scales(dp, dt, cn, ct, rates_i, rates_j, mob_i, mob_j)
    fn = f_el + sn * cn * vn
    if fn < 0.0:
        fn = 0.0                                 # no tension
    ftx, fty, ftz, xx, xy, xz, slid = tangential_force(xx, xy, xz, nx, ny, nz, vtx, vty, vtz, kt, st * ct, mu, fn,
                                                       dt)
    mx, my, mz = rolling_torque(roll_p, fn, r_eff, wix - wjx, wiy - wjy, wiz - wjz)
    # torque of the tangential force applied at r_i n
    tx = ri * (ny * ftz - nz * fty) + mx
    ty = ri * (nz * ftx - nx * ftz) + my
    tz = ri * (nx * fty - ny * ftx) + mz
    return (-fn * nx + ftx, -fn * ny + fty, -fn * nz + ftz, tx, ty, tz, xx, xy, xz, fn,
            ftx, fty, ftz, mx, my, mz, cn if fn > 0.0 else 0.0, ct if fn > 0.0 and not slid else 0.0)


@njit_inline
def _mobility(p, i):
    """(1 / m, 1 / m + r^2 / I) of particle i [1/kg]: how its centre and its surface answer a
    force (``dashpot``); zeros for a fixed particle."""
    r = p.radius[i]
    return p.inv_mass[i], p.inv_mass[i] + r * r * p.inv_inertia[i]


@njit_inline
def _clear(hist, pair, dp, s):
    """No contact at entry s: its history, force and torque (and active dashpots) zero.  Written
    out element by element: a loop over the row's length was a call of memset per row (its call
    and the spills around it, 4 per pair out of contact, ~15 % of settle-box's force kernel)."""
    hist[s, 0] = 0.0
    hist[s, 1] = 0.0
    hist[s, 2] = 0.0
    for k in range(6):
        pair[s, k] = 0.0
    write_two(dp, pair, s, ACTIVE, 0.0, 0.0)


@njit_parallel
def contact_forces(p, nl, walls, wall_hist, law_p, law_rows, material, roll_p, dt, gravity,
                   external, force, torque, contact_sum, dp, rates):
    """Fill force [N], torque [N m] and contact_sum (contact forces alone) for
    every mobile, active particle; update the tangential histories; with the
    exponential dashpot (``dp``) the particles' damping rates for the next step."""
    pos, vel, om, rad = p.pos, p.vel, p.omega, p.radius
    n = pos.shape[0]
    nmat = int(round(math.sqrt(law_rows.shape[0])))     # the table is materials x materials
    offsets, index, hist, mirror, pair = nl.offsets, nl.index, nl.history, nl.mirror, nl.pair
    wall_offsets, wall_index, own_offsets, own = nl.wall_offsets, nl.wall_index, nl.own_offsets, nl.own
    # pass 1: every pair once (by i, the entries it owns), into both of its entries
    for i in prange(n):
        live_i = p.mobile[i] and p.active[i]
        xi, yi, zi, ri = pos[i, 0], pos[i, 1], pos[i, 2], rad[i]
        rates_i = read_two(dp, rates, i, RATES)
        mob_i = _mobility(p, i)
        for q in range(own_offsets[i], own_offsets[i + 1]):
            s = U(own[q])                        # unsigned: no wraparound of a negative index
            j = U(index[s])
            mj = mirror[s]                       # j's entry for i, or -1 (j fixed or unlisted)
            live_j = mj >= 0 and p.mobile[j] and p.active[j]
            t = U(mj if mj >= 0 else 0)          # used only where live_j
            if not live_i:                       # a lost particle: its partner sees no contact
                if live_j:
                    _clear(hist, pair, dp, t)
                continue
            dx, dy, dz = pos[j, 0] - xi, pos[j, 1] - yi, pos[j, 2] - zi
            rsum = ri + rad[j]
            d2 = dx * dx + dy * dy + dz * dz
            if d2 >= rsum * rsum or not p.active[j]:
                _clear(hist, pair, dp, s)
                if live_j:
                    _clear(hist, pair, dp, t)
                continue
            d = math.sqrt(d2)
            inv = 1.0 / d
            nx, ny, nz = dx * inv, dy * inv, dz * inv
            rj = rad[j]
            m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[j])
            r_eff = ri * rj / rsum
            lp = law_p if nmat == 1 else law_row(law_p, law_rows, material[i] * nmat + material[j])
            c = contact(lp, roll_p, dt, nx, ny, nz, rsum - d, ri, rj,
                        m_eff, r_eff, vel[i, 0] - vel[j, 0], vel[i, 1] - vel[j, 1], vel[i, 2] - vel[j, 2],
                        om[i, 0], om[i, 1], om[i, 2], om[j, 0], om[j, 1], om[j, 2],
                        hist[s, 0], hist[s, 1], hist[s, 2], dp, rates_i, read_two(dp, rates, j, RATES), mob_i,
                        _mobility(p, j))
            for k in range(6):
                pair[s, k] = c[k]
            write_two(dp, pair, s, ACTIVE, c[16], c[17])
            hist[s, 0], hist[s, 1], hist[s, 2] = c[6], c[7], c[8]
            if live_j:
                # the view from j: force and history negated, the torque of -F_t at r_j (-n)
                ftx, fty, ftz, mx, my, mz = c[10], c[11], c[12], c[13], c[14], c[15]
                pair[t, 0], pair[t, 1], pair[t, 2] = -c[0], -c[1], -c[2]
                pair[t, 3] = rj * (ny * ftz - nz * fty) - mx
                pair[t, 4] = rj * (nz * ftx - nx * ftz) - my
                pair[t, 5] = rj * (nx * fty - ny * ftx) - mz
                hist[t, 0], hist[t, 1], hist[t, 2] = -c[6], -c[7], -c[8]
                write_two(dp, pair, t, ACTIVE, c[16], c[17])
    # pass 2: each particle sums its entries in list order, then its walls
    for i in prange(n):
        if not (p.mobile[i] and p.active[i]):
            continue
        xi, yi, zi, ri = pos[i, 0], pos[i, 1], pos[i, 2], rad[i]
        fx = fy = fz = 0.0
        tx = ty = tz = 0.0
        sum_cn = sum_ct = 0.0
        for e in range(offsets[i], offsets[i + 1]):
            s = U(e)
            fx += pair[s, 0]
            fy += pair[s, 1]
            fz += pair[s, 2]
            tx += pair[s, 3]
            ty += pair[s, 4]
            tz += pair[s, 5]
            a_n, a_t = read_two(dp, pair, s, ACTIVE)
            sum_cn += a_n
            sum_ct += a_t
        rates_i = read_two(dp, rates, i, RATES)
        mob_i = _mobility(p, i)
        for s in range(wall_offsets[i], wall_offsets[i + 1]):
            w = U(wall_index[s])
            if not walls.enabled[w]:
                wall_hist[i, w, 0] = 0.0
                wall_hist[i, w, 1] = 0.0
                wall_hist[i, w, 2] = 0.0
                continue
            nx, ny, nz, dist = wall_direction(w, walls, xi, yi, zi)
            if dist >= ri:
                wall_hist[i, w, 0] = 0.0
                wall_hist[i, w, 1] = 0.0
                wall_hist[i, w, 2] = 0.0
                continue
            # the wall's velocity at the contact point c = x_i + dist n (zero for a wall at rest)
            wx, wy, wz = walls.ang_vel[w, 0], walls.ang_vel[w, 1], walls.ang_vel[w, 2]
            qx = xi + dist * nx - walls.centre[w, 0]
            qy = yi + dist * ny - walls.centre[w, 1]
            qz = zi + dist * nz - walls.centre[w, 2]
            uwx = walls.lin_vel[w, 0] + (wy * qz - wz * qy)
            uwy = walls.lin_vel[w, 1] + (wz * qx - wx * qz)
            uwz = walls.lin_vel[w, 2] + (wx * qy - wy * qx)
            lp = law_p if nmat == 1 else law_row(law_p, law_rows, material[i] * nmat)
            c = contact(lp, roll_p, dt, nx, ny, nz, ri - dist, ri, 0.0, p.mass[i], ri,
                        vel[i, 0] - uwx, vel[i, 1] - uwy, vel[i, 2] - uwz, om[i, 0], om[i, 1], om[i, 2], wx, wy, wz,
                        wall_hist[i, w, 0], wall_hist[i, w, 1], wall_hist[i, w, 2], dp, rates_i, (0.0, 0.0), mob_i,
                        (0.0, 0.0))
            sum_cn += c[16]
            sum_ct += c[17]
            fx += c[0]
            fy += c[1]
            fz += c[2]
            tx += c[3]
            ty += c[4]
            tz += c[5]
            wall_hist[i, w, 0] = c[6]
            wall_hist[i, w, 1] = c[7]
            wall_hist[i, w, 2] = c[8]
        contact_sum[i, 0], contact_sum[i, 1], contact_sum[i, 2] = fx, fy, fz
        m = p.mass[i]
        force[i, 0] = fx + m * gravity[0] + external[i, 0]
        force[i, 1] = fy + m * gravity[1] + external[i, 1]
        force[i, 2] = fz + m * gravity[2] + external[i, 2]
        torque[i, 0], torque[i, 1], torque[i, 2] = tx, ty, tz
        write_two(dp, rates, i, RATES, mob_i[0] * sum_cn, mob_i[1] * sum_ct)
