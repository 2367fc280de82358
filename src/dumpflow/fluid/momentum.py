"""Momentum predictor on the staggered control volumes (SPEC eq. 7).

Divided by rho a (a = void_fraction) and with continuity (eq. 6) the
volume-averaged momentum equation reads

    Du/Dt = -grad(p)/rho + g + div[a mu_eff (grad u + grad u^T)] / (rho a) + S / (rho a),
    mu_eff = mu + mu_t

where S is the force density the particles exert on the fluid [N/m^3]
(-F_D of eq. 7, zero without coupling).  The predictor advances all but the
pressure term explicitly (Euler, as the paper):

    u*_f = u_f + dt [ -(u.grad)u + viscous/a_f + g + S_f/(rho_f a_f) ]

Next to the surface a face of air density sits beside cells of water
viscosity (mu_t ~ 1 Pa s under k-epsilon), and mu_water/rho_air made the
explicit viscous step unstable (still water blew up in 10 steps); a
kinematic form nu_cell instead let the air pull the water surface with
rho_w nu_air, 400 x the physical stress, and slowed the dam-break front by
~10 %.  So: shear stresses with the harmonic-mean edge viscosity (the stress
of layers in series), normal stresses with mu_cell / max(rho_f, rho_cell).

The advection term uses the scheme
of ``advection.py`` on the face's own control volume; the viscous term is the
divergence of the full stress with the viscosity at cells (normal stress) and
averaged over the four cells around an edge (shear stress).  Side walls act
through the ghost velocities (``grid.fill_velocity_ghosts``); the wall
functions of ``turbulence.py`` through the ghost viscosities.

The kernel is written for its divisions, ~50 a face as first written, which set its cost
(hopper-3d's 35,100 cells: ~100 ns a face): the harmonic means take the cells' reciprocal viscosities,
computed once a step (``reciprocal``), a density ratio is not divided where it is 1, a zero
source not divided at all.  Each result is the same to the bit (the same operations on the
same operands; a reciprocal stored is the one the mean divided by).  Measured, one process,
alternated: the 2D hopper's state at 0.35 s 0.342-0.352 -> 0.279-0.289 ms a step, a 3D dam break
of 35,937 cells 0.83 of the time.  Taking the cross axes' arrays out of their tuples once per
call (the axes written out, not looped over) was faster still in 3D (0.70) but, from one process
to the next, either as fast as before or 1.6x slower on the 2D hopper: not kept.

The loop over the first axis is parallel (``prange``; each face writes only itself, so the same
bits at any thread count, tested), at the threads the grid's cells call for (``models.fluid``).
Compiled so, it is faster on one thread too: hopper-3d's state, the three axes 7.5-7.8 -> 6.2-6.4
ms a step on one thread, 5.1 ms on two; the 2D hopper's 284 -> 288 us on one (4 alternated
rounds each, one process).  The same change was slower on one thread for the cheaper loops
(the scalars' advection, the strain rate, the water fraction's sweeps: +9 to +30 us a call on
the 2D hopper's 2,700 cells): they stay serial.
"""
from __future__ import annotations

import numpy as np

from .._numba import njit, njit_inline, njit_parallel, prange
from .advection import face_value


@njit
def _ix(d, e, I, J, K, s):
    """(I, J, K) shifted by s along axis e, unsigned: the ghost layers keep
    it non-negative, and unsigned indices spare Numba's negative-index
    wraparound (measured: 1.6x faster predictor)."""
    return (np.uint64(I + s * (e == 0)), np.uint64(J + s * (e == 1)), np.uint64(K + s * (e == 2)))


@njit
def cv_face_values(params, tp, tm, u_dn2, u_dn, u_f, u_up, u_up2):
    """The values the two faces of a momentum control volume carry, from the
    upwind side of each (transport tp on the plus face, tm on the minus face),
    along a line of five velocities centred on u_f."""
    vp = face_value(params, u_dn, u_f, u_up) if tp > 0.0 else face_value(params, u_up2, u_up, u_f)
    vm = face_value(params, u_dn2, u_dn, u_f) if tm > 0.0 else face_value(params, u_up, u_f, u_dn)
    return vp, vm


@njit
def reciprocal(m, out):
    """out = 1 / m where m > 0, +inf elsewhere (``edge_viscosity``: a cell without viscosity
    makes its edges' harmonic mean 0)."""
    a, b = m.reshape(-1), out.reshape(-1)
    for q in range(a.size):
        b[q] = 1.0 / a[q] if a[q] > 0.0 else np.inf


@njit_inline
def edge_viscosity(m1, m2, m3, m4, i1, i2, i3, i4, at_wall):
    """Viscosity on an edge from its four cells [Pa s] (m; i = 1/m, ``reciprocal``): the harmonic
    mean, which keeps the shear stress continuous across the water-air surface (layers in
    series: the stress air exerts on water is set by mu_air, not by the mean of the two), and
    the arithmetic mean on a wall edge, where two of the cells are ghosts that carry the
    wall-function viscosity.  A cell of zero viscosity (i = inf) makes the mean 0."""
    if at_wall:
        return 0.25 * (m1 + m2 + m3 + m4)
    return 4.0 / (i1 + i2 + i3 + i4)


@njit_inline
def density_ratio(r, rf):
    """min(r / rf, 1), the transport's density factor; not divided where it is 1 (the bulk of
    either fluid), the same to the bit."""
    return 1.0 if r >= rf else r / rf


@njit
def _pick(d, I, J, K):
    return I if d == 0 else (J if d == 1 else K)


@njit_parallel
def predictor(params, d, vel, rho_face, void_fraction_face, void_fraction_mu, inv_mu, rho, widths, dists, areas,
              open_face, g_d, source, g, n, active, dt, out):
    """u*_d on every open face of axis d (``void_fraction_mu`` = a (mu + mu_t) at cells [Pa s], ghosts
    filled; ``inv_mu`` its ``reciprocal``)."""
    nx, ny, nz = n
    gx, gy, gz = g
    U = vel[d]
    ni, nj, nk = nx + (d == 0), ny + (d == 1), nz + (d == 2)
    wd = widths[d]
    dd = dists[d]
    mu = void_fraction_mu
    for i in prange(ni):
        for j in range(nj):
            for k in range(nk):
                I, J, K = np.uint64(i + gx), np.uint64(j + gy), np.uint64(k + gz)
                if open_face[I, J, K] <= 0.0:
                    out[I, J, K] = U[I, J, K]       # walls stay 0, inlets keep their velocity
                    continue
                fd = _pick(d, i + gx, j + gy, k + gz)
                lo = _ix(d, d, I, J, K, -1)        # the cell below the face along d
                u_f = U[I, J, K]
                rf = rho_face[I, J, K]
                adv = 0.0
                visc = 0.0
                for e in range(3):
                    if not active[e]:
                        continue
                    if e == d:
                        up = _ix(d, d, I, J, K, 1)
                        up2 = _ix(d, d, I, J, K, 2)
                        dn = _ix(d, d, I, J, K, -1)
                        dn2 = _ix(d, d, I, J, K, -2)
                        u_up, u_dn = U[up], U[dn]
                        # transport at the two cell centres bounding the control volume
                        tp = 0.5 * (u_f + u_up) * density_ratio(rho[I, J, K], rf)
                        tm = 0.5 * (u_dn + u_f) * density_ratio(rho[lo], rf)
                        vp, vm = cv_face_values(params, tp, tm, U[dn2], u_dn, u_f, u_up, U[up2])
                        adv += ((tp * vp - tm * vm) - u_f * (tp - tm)) / dd[fd]
                        # normal stress at the two cell centres, per unit mass of the face's volume:
                        # mu / max(rho_f, rho_cell) keeps a water cell from driving an air face at
                        # mu_water / rho_air (explicitly unstable)
                        tau_hi = 2.0 * mu[I, J, K] / max(rf, rho[I, J, K]) * (u_up - u_f) / wd[fd]
                        tau_lo = 2.0 * mu[lo] / max(rf, rho[lo]) * (u_f - u_dn) / wd[fd - 1]
                        visc += (tau_hi - tau_lo) / dd[fd]
                    else:
                        Ue = vel[e]
                        fe = _pick(e, i + gx, j + gy, k + gz)
                        we = widths[e][fe]
                        up = _ix(d, e, I, J, K, 1)
                        up2 = _ix(d, e, I, J, K, 2)
                        dn = _ix(d, e, I, J, K, -1)
                        dn2 = _ix(d, e, I, J, K, -2)
                        hi_up = _ix(d, e, I, J, K, 1)                 # e-face above the high cell
                        lo_up = _ix(d, e, lo[0], lo[1], lo[2], 1)     # e-face above the low cell
                        w_lo, w_hi = wd[fd - 1], wd[fd]
                        lo_dn = _ix(d, e, lo[0], lo[1], lo[2], -1)
                        r_p = 0.25 * (rho[I, J, K] + rho[lo] + rho[hi_up] + rho[lo_up])
                        r_m = 0.25 * (rho[I, J, K] + rho[lo] + rho[dn] + rho[lo_dn])
                        tp = (w_lo * Ue[lo_up] + w_hi * Ue[hi_up]) / (w_lo + w_hi) * density_ratio(r_p, rf)
                        tm = (w_lo * Ue[lo] + w_hi * Ue[I, J, K]) / (w_lo + w_hi) * density_ratio(r_m, rf)
                        u_up, u_dn = U[up], U[dn]
                        vp, vm = cv_face_values(params, tp, tm, U[dn2], u_dn, u_f, u_up, U[up2])
                        adv += ((tp * vp - tm * vm) - u_f * (tp - tm)) / we
                        # shear stress on the two edges bounding the control volume along e
                        mu_p = edge_viscosity(mu[I, J, K], mu[lo], mu[hi_up], mu[lo_up], inv_mu[I, J, K],
                                              inv_mu[lo], inv_mu[hi_up], inv_mu[lo_up], fe + 1 == g[e] + n[e])
                        mu_m = edge_viscosity(mu[I, J, K], mu[lo], mu[dn], mu[lo_dn], inv_mu[I, J, K],
                                              inv_mu[lo], inv_mu[dn], inv_mu[lo_dn], fe == g[e])
                        de = dists[e]
                        tau_p = mu_p * ((u_up - u_f) / de[fe + 1] + (Ue[hi_up] - Ue[lo_up]) / dd[fd])
                        tau_m = mu_m * ((u_f - u_dn) / de[fe] + (Ue[I, J, K] - Ue[lo]) / dd[fd])
                        visc += (tau_p - tau_m) / (we * rf)
                acc = -adv + visc / void_fraction_face[I, J, K] + g_d
                src = source[I, J, K]
                if src != 0.0:                      # no particles near: nothing to divide
                    acc += src / (rf * void_fraction_face[I, J, K])
                out[I, J, K] = u_f + dt * acc
