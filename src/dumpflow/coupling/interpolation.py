"""Cloud-in-cell (linear per axis) interpolation between particles and the grid.

The same weights carry the fluid to a particle (velocity on the staggered
faces, pressure gradient, water and void fraction at the centres) and the
particle back to the grid (its solid measure, the reaction of its drag), so
what one side gains the other loses to round-off.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from .._numba import njit, njit_inline

CICGrid = namedtuple("CICGrid", "cx cy cz fx fy fz g flat")
"""What the interpolation needs of a grid: cell centres and faces along x, y, z (compact,
without ghosts) [m], the ghost widths ``g`` and whether z is flat."""


def cic_grid(grid) -> CICGrid:
    c = [np.ascontiguousarray(a) for a in grid.centres]
    f = [np.ascontiguousarray(a) for a in grid.faces]
    return CICGrid(*c, *f, np.array(grid.g, np.int64), bool(grid.flat_z))


@njit_inline
def uniform_scale(f):
    """(len(f) - 1) / (f[-1] - f[0]) [1/m]: the intervals per metre of a uniform spacing of the nodes
    f (faces or centres), the factor of the first guess of ``_cell_of`` and ``axis_weights``.  The
    markers compute it once a step, not at each search: their loop writes arrays that may alias f,
    so the compiler did not hoist the division
    (the 2D hopper's 38,000 markers 5.2-6.1 -> 4.5-4.9 ms a step, the same to the bit)."""
    n = len(f) - 1
    return n / (f[n] - f[0])


@njit_inline
def axis_weights(coords, x):
    """(i0, i1, w1) such that x ~ (1 - w1) coords[i0] + w1 coords[i1], clamped to the ends."""
    n = len(coords)
    if x <= coords[0]:
        return 0, 0, 0.0
    if x >= coords[n - 1]:
        return n - 1, n - 1, 0.0
    # the node a uniform spacing gives, kept when it is the search's (as in ``_cell_of``)
    i = int((x - coords[0]) * uniform_scale(coords))
    if not (0 <= i < n - 1 and coords[i] < x <= coords[i + 1]):
        i = np.searchsorted(coords, x) - 1
        if i < 0:
            i = 0
    w = (x - coords[i]) / (coords[i + 1] - coords[i])
    return i, i + 1, w


@njit_inline
def _cell_of(f, x, scale):
    """The cell i with f[i] <= x < f[i+1] on the faces f, clamped to [0, len(f) - 2];
    ``scale`` = ``uniform_scale(f)``.

    A binary search without branches (each halving's step is a product, not a jump: the
    branch was as random as the point): with the interpolation inlined into its callers
    (``njit_inline``: an array argument of a call is a reference count up and down), the
    hopper's 38,000 markers 10.9 -> 9.4 ms a step inlined, 8.5 ms without the branch.

    First the cell a uniform grid would put x in, kept when it holds x (always on a uniform
    grid, to the bit the search's cell; most cells of a gently stretched one): the markers'
    search was most of their step (the 2D hopper's 38,000 on its 90 x 30 cells, one step alone:
    6.96 -> 4.13 ms; its run with markers 5.4-6.0 -> 4.3-5.0 s, three alternated pairs; the
    same markers and fluid to the bit)."""
    n = len(f) - 1
    guess = int((x - f[0]) * scale)
    if 0 <= guess < n and f[guess] <= x < f[guess + 1]:
        return guess
    base = 0
    length = n
    while length > 1:
        half = length >> 1
        base += half * (f[base + half] <= x)
        length -= half
    return base


@njit_inline
def face_and_centre_weights(f, c, x, scale):
    """``axis_weights`` of x on both the faces f and the centres c of one axis, from one
    search (``scale`` = ``uniform_scale(f)``): (i0, i1, wi) on the faces, (j0, j1, wj) on the centres.  The staggered
    velocity needs both for every component; one search instead of two per component
    made the markers 1.7x faster (2D hopper, 38,000 markers: 12.5 -> 7.3 ms a step)."""
    n = len(c)
    i = _cell_of(f, x, scale)
    if x <= f[0]:
        i0, i1, wi = 0, 0, 0.0
    elif x >= f[n]:
        i0, i1, wi = n, n, 0.0
    else:
        i0, i1, wi = i, i + 1, (x - f[i]) / (f[i + 1] - f[i])
    if x <= c[0]:
        j0, j1, wj = 0, 0, 0.0
    elif x >= c[n - 1]:
        j0, j1, wj = n - 1, n - 1, 0.0
    else:
        j = i if x >= c[i] else i - 1
        j0, j1, wj = j, j + 1, (x - c[j]) / (c[j + 1] - c[j])
    return i0, i1, wi, j0, j1, wj


@njit_inline
def point_weights(ax, ay, az, x, y, z, flat):
    """Linear (CIC) weights of a point on the nodes ax, ay, az (a flat axis: node 0 only):
    (i0, i1, wx, j0, j1, wy, k0, k1, wz), the weight of node 1 along each axis."""
    i0, i1, wx = axis_weights(ax, x)
    j0, j1, wy = axis_weights(ay, y)
    if flat:
        return i0, i1, wx, j0, j1, wy, 0, 0, 0.0
    k0, k1, wz = axis_weights(az, z)
    return i0, i1, wx, j0, j1, wy, k0, k1, wz


@njit_inline
def inside(x, y, z, fx, fy, fz, flat):
    """Whether a point lies in the box of the grid's faces (a flat axis is ignored)."""
    return fx[0] <= x <= fx[-1] and fy[0] <= y <= fy[-1] and (flat or fz[0] <= z <= fz[-1])


@njit_inline
def face_stencil(d, x, y, z, cx, cy, cz, fx, fy, fz, g, open_face, flat, idx, w):
    """Padded indices (into ``idx``, 8 x 3) and weights (``w``, 8) of the faces of axis d
    around a point, closed faces dropped and the rest renormalised; all 0 if all are closed.
    Inlined, as ``inside``: as calls, their eight array arguments were a reference count up
    and down each, twice a particle (the hopper's exchange, reaction and void fraction
    0.74 -> 0.61 s a run, three alternated pairs, bitwise the same)."""
    gx, gy, gz = g
    if d == 0:                  # each axis's nodes named, not chosen as arrays (a reference count each)
        i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(fx, cy, cz, x, y, z, flat)
    elif d == 1:
        i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(cx, fy, cz, x, y, z, flat)
    else:
        i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(cx, cy, fz, x, y, z, flat)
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
    if tot > 0.0 and tot != 1.0:    # w / 1.0 is w to the bit: none where the weights sum to 1 exactly
        for q in range(8):
            w[q] /= tot
