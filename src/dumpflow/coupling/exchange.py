"""Between the grid and the particles: void fraction, interpolation, forces.

Void fraction.  Each particle's solid measure is spread over the cells
around its centre with cloud-in-cell (linear per axis) weights, the weights
that also interpolate the fluid to it.  Why CIC and not the cell that holds
the centre: with cells of 2-3 diameters a bead crossing a face would switch
a cell's solid fraction by a whole bead at once (a 10-30 % jump in the
paper's 2D tank), and the pressure equation sees that jump as a source
d(a)/dt; CIC makes a(t) continuous and keeps it within [1 - packing, 1]
as long as cells are at least ~1.5 d (``check_cell_size``).
  3D: a = 1 - sum_p w V_p / V_cell.
  2D (SPEC §2, Kawaguchi et al. 1995): areal e2 = 1 - sum_p w pi r^2 / A_cell,
      then e3 = 1 - 2 / sqrt(pi sqrt 3) (1 - e2)^(3/2).
The fluid sees a = 1 - F (1 - a_particles) (``coupler``): particles take the
place of water, not of air, whose flow around falling beads is not modelled.

Forces (SPEC §2, with the pressure-gradient force).  On particle p, with
u_f, grad P and the water fraction F_p interpolated to it,

    f_p = F_p [ K (u_f - u_p) - V_p grad P ],    K from the drag law,

and the fluid receives -F_p K (u_f - u_p), spread back on the velocity faces
with the interpolation weights, so what the particles gain the fluid loses
to round-off.  The pressure-gradient force needs no reaction term: the fluid
feels a grad P (SPEC eq. 7), the particles (1 - a) grad P.

A finding, measured on the packed bed (validation/packed-bed): SPEC §2's
beta times the relative velocity is Ergun's whole pressure gradient, so with
eq. (7)'s a grad P and the separate -V_p grad P the bed's pressure gradient
comes out Ergun / a (2.5 x at a = 0.4): the pressure-gradient force is
counted twice.  ``drag_form = "model-a"`` multiplies K by a (Gidaspow's
model A), which is consistent and gives Ergun; the default stays the
paper's law as printed (``"spec"``).  Particles outside
the grid (the hopper) or in air (F_p = 0) feel no water; air drag is neglected.
In 2D the force density on the fluid is per slab of depth ``slab_depth``
(one particle layer), the depth the Kawaguchi conversion assumes.
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import njit
from ..fluid.pressure.operator import face_gradient
from .drag import drag_coefficient

KAWAGUCHI = 2.0 / math.sqrt(math.pi * math.sqrt(3.0))


@njit
def axis_weights(coords, x):
    """(i0, i1, w1) such that x ~ (1 - w1) coords[i0] + w1 coords[i1], clamped to the ends."""
    n = len(coords)
    if x <= coords[0]:
        return 0, 0, 0.0
    if x >= coords[n - 1]:
        return n - 1, n - 1, 0.0
    i = np.searchsorted(coords, x) - 1
    if i < 0:
        i = 0
    w = (x - coords[i]) / (coords[i + 1] - coords[i])
    return i, i + 1, w


@njit
def point_weights(ax, ay, az, x, y, z, flat):
    """Linear (CIC) weights of a point on the nodes ax, ay, az (a flat axis: node 0 only):
    (i0, i1, wx, j0, j1, wy, k0, k1, wz), the weight of node 1 along each axis."""
    i0, i1, wx = axis_weights(ax, x)
    j0, j1, wy = axis_weights(ay, y)
    if flat:
        return i0, i1, wx, j0, j1, wy, 0, 0, 0.0
    k0, k1, wz = axis_weights(az, z)
    return i0, i1, wx, j0, j1, wy, k0, k1, wz


@njit
def inside(x, y, z, fx, fy, fz, flat):
    """Whether a point lies in the box of the grid's faces (a flat axis is ignored)."""
    return fx[0] <= x <= fx[-1] and fy[0] <= y <= fy[-1] and (flat or fz[0] <= z <= fz[-1])


@njit
def kawaguchi_void_fraction(e2):
    """Volumetric void fraction of a 2D (one-layer) bed from the areal one, SPEC §2."""
    s = max(1.0 - e2, 0.0)
    return 1.0 - KAWAGUCHI * s ** 1.5


@njit
def void_fraction(pos, radius, active, cx, cy, cz, fx, fy, fz, area_xy, volume, flat, alpha_min, alpha):
    """alpha (compact cells) from the particles; returns how many cells were raised to alpha_min."""
    nx, ny, nz = alpha.shape
    solid = np.zeros(alpha.shape)
    for p in range(len(radius)):
        if not active[p]:
            continue
        x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
        if not inside(x, y, z, fx, fy, fz, flat):
            continue
        r = radius[p]
        m = math.pi * r * r if flat else 4.0 / 3.0 * math.pi * r ** 3
        i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(cx, cy, cz, x, y, z, flat)
        for a, wa in ((i0, 1.0 - wx), (i1, wx)):
            for b, wb in ((j0, 1.0 - wy), (j1, wy)):
                for c, wc in ((k0, 1.0 - wz), (k1, wz)):
                    solid[a, b, c] += m * wa * wb * wc
    raised = 0
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                if flat:
                    a = kawaguchi_void_fraction(1.0 - solid[i, j, k] / area_xy[i, j])
                else:
                    a = 1.0 - solid[i, j, k] / volume[i, j, k]
                if a < alpha_min:
                    a = alpha_min
                    raised += 1
                alpha[i, j, k] = a
    return raised


@njit
def _face_stencil(d, x, y, z, cx, cy, cz, fx, fy, fz, g, open_face, flat, idx, w):
    """Padded indices (into ``idx``, 8 x 3) and weights (``w``, 8) of the faces of axis d
    around a point, closed faces dropped and the rest renormalised; all 0 if all are closed."""
    gx, gy, gz = g
    i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(fx if d == 0 else cx, fy if d == 1 else cy,
                                                        fz if d == 2 else cz, x, y, z, flat)
    q = 0
    tot = 0.0
    for a, wa in ((i0, 1.0 - wx), (i1, wx)):
        for b, wb in ((j0, 1.0 - wy), (j1, wy)):
            for c, wc in ((k0, 1.0 - wz), (k1, wz)):
                I, J, K = a + gx, b + gy, c + gz
                ww = wa * wb * wc * open_face[I, J, K]
                idx[q, 0], idx[q, 1], idx[q, 2] = I, J, K
                w[q] = ww
                tot += ww
                q += 1
    if tot > 0.0:
        for q in range(8):
            w[q] /= tot


@njit
def fluid_forces(law, alpha_power, pos, vel, volume_p, mass, radius, mobile, active, u0, u1, u2, gp0, gp1, gp2, o0, o1, o2,
                 F, alpha, cx, cy, cz, fx, fy, fz, g, flat, face_vol0, face_vol1, face_vol2,
                 rho_w, mu_w, tmask, force, s0, s1, s2):
    """Fluid force on every particle (into ``force``; a fixed one ignores it) and the drag reaction
    on the faces (added to ``s_d`` [N/m^3]).  Returns (the total drag on the
    particles [N], the largest drag relaxation rate of a particle K / m_p [1/s],
    and of the fluid around it, K / (rho_w a V) [1/s])."""
    vels = (u0, u1, u2)
    grads = (gp0, gp1, gp2)
    opens = (o0, o1, o2)
    srcs = (s0, s1, s2)
    fvols = (face_vol0, face_vol1, face_vol2)
    gx, gy, gz = g
    total = np.zeros(3)
    rate_p = 0.0
    # sum of K per cell: the fluid of a cell relaxes towards all of its beads at once
    ksum = np.zeros(alpha.shape)
    # the face stencils of one particle, per axis: gathered from, then scattered back to
    idx = np.zeros((3, 8, 3), np.int64)
    w = np.zeros((3, 8))
    uf = np.zeros(3)
    gp = np.zeros(3)
    for p in range(len(radius)):
        force[p, 0] = 0.0
        force[p, 1] = 0.0
        force[p, 2] = 0.0
        if not active[p]:          # fixed beads too: they hold the water back (their force is not used)
            continue
        x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
        if not inside(x, y, z, fx, fy, fz, flat):
            continue
        # water fraction and void fraction at the particle (cell-centred CIC)
        i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(cx, cy, cz, x, y, z, flat)
        Fp = 0.0
        ap = 0.0
        for a, wa in ((i0, 1.0 - wx), (i1, wx)):
            for b, wb in ((j0, 1.0 - wy), (j1, wy)):
                for c, wc in ((k0, 1.0 - wz), (k1, wz)):
                    Fp += wa * wb * wc * F[a + gx, b + gy, c + gz]
                    ap += wa * wb * wc * alpha[a + gx, b + gy, c + gz]
        Fp = min(max(Fp, 0.0), 1.0)
        if Fp <= 0.0:
            continue
        # fluid velocity and pressure gradient at the particle (staggered CIC)
        uf[:] = 0.0
        gp[:] = 0.0
        ndim = 2 if flat else 3
        for d in range(ndim):
            _face_stencil(d, x, y, z, cx, cy, cz, fx, fy, fz, g, opens[d], flat, idx[d], w[d])
            for q in range(8):
                if w[d, q] > 0.0:
                    uf[d] += w[d, q] * vels[d][idx[d, q, 0], idx[d, q, 1], idx[d, q, 2]]
                    gp[d] += w[d, q] * grads[d][idx[d, q, 0], idx[d, q, 1], idx[d, q, 2]]
        rel = 0.0
        for d in range(3):
            rel += (tmask[d] * (uf[d] - vel[p, d])) ** 2
        rel = math.sqrt(rel)
        K = drag_coefficient(law, ap, 2.0 * radius[p], volume_p[p], rel, mu_w, rho_w) * ap ** alpha_power
        if mobile[p]:
            rate_p = max(rate_p, Fp * K / mass[p])
        for a, wa in ((i0, 1.0 - wx), (i1, wx)):
            for b, wb in ((j0, 1.0 - wy), (j1, wy)):
                for c, wc in ((k0, 1.0 - wz), (k1, wz)):
                    ksum[a + gx, b + gy, c + gz] += Fp * K * wa * wb * wc
        for d in range(ndim):
            fd = Fp * K * (uf[d] - vel[p, d])
            force[p, d] = fd - Fp * volume_p[p] * gp[d]
            total[d] += fd
            # the reaction on the faces, with the same weights
            for q in range(8):
                if w[d, q] > 0.0:
                    I, J, K3 = idx[d, q, 0], idx[d, q, 1], idx[d, q, 2]
                    srcs[d][I, J, K3] -= fd * w[d, q] / fvols[d][I, J, K3]
    rate_f = 0.0
    for I in range(ksum.shape[0]):
        for J in range(ksum.shape[1]):
            for K3 in range(ksum.shape[2]):
                if ksum[I, J, K3] > 0.0:
                    vc = face_vol0[I, J, K3]
                    rate_f = max(rate_f, ksum[I, J, K3] / (rho_w * max(alpha[I, J, K3], 1e-3) * vc))
    return total, rate_p, rate_f


@njit
def pressure_gradient(p, d, pdist, open_face, g, n, out):
    """dP/dx_d on the faces of axis d [Pa/m] (p = 0 beyond an open side; 0 on closed faces)."""
    nx, ny, nz = n
    gx, gy, gz = g
    out[...] = 0.0
    for i in range(nx + (d == 0)):
        for j in range(ny + (d == 1)):
            for k in range(nz + (d == 2)):
                I, J, K = i + gx, j + gy, k + gz
                if open_face[I, J, K] <= 0.0:
                    continue
                idx = I if d == 0 else (J if d == 1 else K)
                out[I, J, K] = face_gradient(p, d, i, j, k, n, pdist[idx])
