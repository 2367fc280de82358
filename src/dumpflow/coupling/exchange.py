"""Between the grid and the particles: the fluid's force and its reaction.

Forces (SPEC §2, with the pressure-gradient force).  On particle p, with
u_f, grad P and the water fraction F_p interpolated to it (``interpolation``)
at the start of the coupled step,

    f_p = K_p (u_f - u_p) - F_p V_p grad P,     K_p = F_p n K,  K from the drag law,

with n the grains a coarse-grained parcel stands for (1 for a plain particle) and K the drag of
one of them (its diameter and volume): a parcel settles at its grains' speed, and its volume,
n grains', is what it displaces (Sakai & Koshizuka 2009 and Radl et al. 2011 do the same),

The drag is semi-implicit: K_p and u_f are frozen over the step, and each DEM
sub-step advances u_p with the drag implicit (``particles.integrator``), so a
bead relaxes towards the water at any K_p dt / m_p without overshoot; the
sub-steps add up the impulse J_p = sum K_p (u_f - u_p^(m+1)) dt_DEM that the
bead really received.  The fluid then receives -J_p / dt, spread back on the
velocity faces with the weights that interpolated u_f, so what the particles
gain the fluid loses to round-off (``spread_reaction``).  The pressure-gradient
force needs no reaction term: the fluid feels a grad P (SPEC eq. 7), the
particles (1 - a) grad P.  The drag laws are all in model-A form (``drag``).
Particles outside the grid (the hopper) or in air (F_p = 0) feel no water;
air drag is neglected.  In 2D the force density on the fluid is per slab
(``void_fraction.Slab``), the volume the void fraction refers to.
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import njit
from ..fluid.pressure.operator import face_gradient
from .drag import drag_coefficient
from .interpolation import face_stencil, inside, point_weights

@njit
def fluid_at_particles(law, pos, vel, volume_p, radius, active, vels, grads, opens, F, void_fraction, cic,
                       cell_volume, rho_w, mu_w, tmask, drag_k, drag_vel, pressure_force, grains, grain_diameter):
    """The fluid seen by every particle: ``drag_k`` = F_p K [kg/s], ``drag_vel`` = u_f [m/s] and
    ``pressure_force`` = -F_p V_p grad P [N] (all 0 for a particle outside the water).  Returns
    the largest drag relaxation rate of the water of a cell towards all of its beads,
    sum K_p w / (rho_w max(F, 0.0012) a V) [1/s] (the cell's mixture, water and air) (a bead's own, K_p / m_p, needs no limit: its drag is implicit)."""
    gx, gy, gz = cic.g
    flat = cic.flat
    ksum = np.zeros(void_fraction.shape)
    idx = np.zeros((8, 3), np.int64)
    w = np.zeros(8)
    ndim = 2 if flat else 3
    for p in range(len(radius)):
        for d in range(3):
            drag_vel[p, d] = 0.0
            pressure_force[p, d] = 0.0
        drag_k[p] = 0.0
        if not active[p]:          # fixed beads too: they hold the water back
            continue
        x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
        if not inside(x, y, z, cic.fx, cic.fy, cic.fz, flat):
            continue
        # water fraction and void fraction at the particle (cell-centred CIC)
        i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(cic.cx, cic.cy, cic.cz, x, y, z, flat)
        Fp = 0.0
        ap = 0.0
        for a, wa in ((i0, 1.0 - wx), (i1, wx)):
            for b, wb in ((j0, 1.0 - wy), (j1, wy)):
                for c, wc in ((k0, 1.0 - wz), (k1, wz)):
                    Fp += wa * wb * wc * F[a + gx, b + gy, c + gz]
                    ap += wa * wb * wc * void_fraction[a + gx, b + gy, c + gz]
        Fp = min(max(Fp, 0.0), 1.0)
        if Fp <= 0.0:
            continue
        # fluid velocity and pressure gradient at the particle (staggered CIC)
        rel = 0.0
        for d in range(ndim):
            face_stencil(d, x, y, z, cic.cx, cic.cy, cic.cz, cic.fx, cic.fy, cic.fz, cic.g, opens[d], flat, idx, w)
            vd, gd = vels[d], grads[d]       # once an axis: from the tuple, an array is counted up and down
            uf = 0.0
            gp = 0.0
            for q in range(8):
                if w[q] > 0.0:
                    uf += w[q] * vd[idx[q, 0], idx[q, 1], idx[q, 2]]
                    gp += w[q] * gd[idx[q, 0], idx[q, 1], idx[q, 2]]
            drag_vel[p, d] = uf
            pressure_force[p, d] = -Fp * volume_p[p] * gp
            rel += (tmask[d] * (uf - vel[p, d])) ** 2
        rel = math.sqrt(rel)
        # a parcel of n grains feels n times a grain's drag at the same slip (1 for a plain particle)
        n = grains[p]
        K = Fp * n * drag_coefficient(law, ap, grain_diameter[p], volume_p[p] / n, rel, mu_w, rho_w)
        drag_k[p] = K
        for a, wa in ((i0, 1.0 - wx), (i1, wx)):
            for b, wb in ((j0, 1.0 - wy), (j1, wy)):
                for c, wc in ((k0, 1.0 - wz), (k1, wz)):
                    ksum[a, b, c] += K * wa * wb * wc
    rate_f = 0.0
    for i in range(ksum.shape[0]):
        for j in range(ksum.shape[1]):
            for k in range(ksum.shape[2]):
                if ksum[i, j, k] > 0.0:
                    # the mass the reaction pushes is the cell's mixture, F rho_w + (1 - F) rho_air ~
                    # rho_w max(F, rho_air / rho_w): with rho_w alone a parcel at the surface of a 3D
                    # barge's flooded hold put its reaction into half-dry cells at 16x the limit's rate
                    # and the flow blew up at 0.67 s (fluid.max_dt 0.05 s)
                    a = max(void_fraction[i + gx, j + gy, k + gz], 1e-3) * max(F[i + gx, j + gy, k + gz], 0.0012)
                    rate_f = max(rate_f, ksum[i, j, k] / (rho_w * a * cell_volume[i, j, k]))
    return rate_f


@njit
def spread_reaction(pos, vel, drag_k, drag_vel, drag_impulse, mobile, active, dt, opens, cic, face_vols, srcs):
    """The drag reaction on the velocity faces: each particle's impulse J_p over the step (a
    mobile one: what its DEM sub-steps added up; a fixed one: K_p u_f dt) is taken from the
    faces that gave it u_f, with the same weights, as the force density -J_p w / (dt V_face)
    [N/m^3] added to ``srcs``.  ``pos`` must be where u_f was interpolated.  Returns the total
    impulse the particles received [N s]."""
    flat = cic.flat
    total = np.zeros(3)
    idx = np.zeros((8, 3), np.int64)
    w = np.zeros(8)
    ndim = 2 if flat else 3
    for p in range(len(drag_k)):
        if not active[p] or drag_k[p] == 0.0:
            continue
        x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
        for d in range(ndim):
            if mobile[p]:
                J = drag_impulse[p, d]
            else:
                J = dt * drag_k[p] * (drag_vel[p, d] - vel[p, d])
            total[d] += J
            face_stencil(d, x, y, z, cic.cx, cic.cy, cic.cz, cic.fx, cic.fy, cic.fz, cic.g, opens[d], flat, idx, w)
            # the axis's arrays taken from their tuples once, not at each of the 8 faces (each time an
            # array's reference count up and down): hopper-3d's 7,140 beads 4.7 -> 3.4 ms a step
            sd, vd = srcs[d], face_vols[d]
            for q in range(8):
                if w[q] > 0.0:
                    I, J3, K3 = idx[q, 0], idx[q, 1], idx[q, 2]
                    sd[I, J3, K3] -= J * w[q] / (dt * vd[I, J3, K3])
    return total


@njit
def pressure_gradient(p, d, pdist, open_face, g, n, out):
    """dP/dx_d on the faces of axis d [Pa/m] (p = 0 beyond an open side; 0 on closed faces)."""
    nx, ny, nz = n
    gx, gy, gz = g
    out[...] = 0.0
    for i in range(nx + (d == 0)):
        for j in range(ny + (d == 1)):
            for k in range(nz + (d == 2)):
                I, J, K = np.uint64(i + gx), np.uint64(j + gy), np.uint64(k + gz)   # no wraparound
                if open_face[I, J, K] <= 0.0:
                    continue
                idx = I if d == 0 else (J if d == 1 else K)
                out[I, J, K] = face_gradient(p, d, i, j, k, nx, ny, nz, pdist[idx])
