"""Void fraction: the share of a fluid cell that the particles leave to the fluid.

Each particle's solid measure is spread over the cells around its centre with
cloud-in-cell (linear per axis) weights, the weights that also interpolate the
fluid to it (``exchange``).  Why CIC and not the cell that holds the centre:
with cells of 2-3 diameters a bead crossing a face would switch a cell's solid
fraction by a whole bead at once (a 10-30 % jump in the paper's 2D tank), and
the pressure equation sees that jump as a source d(a)/dt; CIC makes a(t)
continuous and keeps it within [1 - packing, 1] as long as cells are at least
~1.5 d (``check_cell_size``).

What a particle stands for decides the measure, one rule per object:

* ``Volume`` (3D): a = 1 - sum_p w V_p / V_cell.
* ``Slab`` (2D, default): each 2D particle is a sphere that stands for the
  material of a slab of depth D across the flat axis, so the void fraction,
  the drag, the pressure-gradient force and the reaction on the water all
  refer to one volume, A_cell x D:  a = 1 - sum_p w V_p / (A_cell D).
  The paper's 660 beads stand for the experiment's ~6,100 in the 0.13 m tank
  (SPEC §2, §4): D = 0.13 m x 660 / 6100 = 0.0141 m, which carries the
  experiment's glass per metre of depth (one bead deep, D = d, carried 2.8x).
* ``Kawaguchi`` (2D, Kawaguchi, Tanaka & Tsuji 1995): the areal e2 = 1 - sum_p
  w pi r^2 / A_cell converted to e3 = 1 - 2 / sqrt(pi sqrt 3) (1 - e2)^(3/2);
  the reaction is spread over a slab of depth D.  It implies a bead spacing in
  depth of 0.78 d / sqrt(1 - e2) while the force goes into the slab D: the two
  are not one volume (kept as a named option, our earlier default; the paper
  cites Kawaguchi et al. for the Ergun / Wen-Yu switch only).
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import njit
from ..errors import DumpflowError
from .interpolation import inside, point_weights

KAWAGUCHI = 2.0 / math.sqrt(math.pi * math.sqrt(3.0))


@njit
def spread_solid(pos, measure, active, cx, cy, cz, fx, fy, fz, flat, solid):
    """solid[i, j, k] = sum_p w_p(i, j, k) measure_p over the particles inside the grid (CIC)."""
    solid[...] = 0.0
    for p in range(len(measure)):
        if not active[p]:
            continue
        x, y, z = pos[p, 0], pos[p, 1], pos[p, 2]
        if not inside(x, y, z, fx, fy, fz, flat):
            continue
        i0, i1, wx, j0, j1, wy, k0, k1, wz = point_weights(cx, cy, cz, x, y, z, flat)
        m = measure[p]
        for a, wa in ((i0, 1.0 - wx), (i1, wx)):
            for b, wb in ((j0, 1.0 - wy), (j1, wy)):
                for c, wc in ((k0, 1.0 - wz), (k1, wz)):
                    solid[a, b, c] += m * wa * wb * wc


class Volume:
    """3D: the particles' volume over the cell's volume."""

    name = "volume"
    depth = None

    def particle_measure(self, particles):
        return particles.volume

    def cell_measure(self, grid):
        return np.ascontiguousarray(grid.volume[grid.interior()])

    def convert(self, e):
        return e


class Slab:
    """2D: each particle stands for the material of a slab ``depth`` [m] deep."""

    name = "slab"

    def __init__(self, depth: float):
        self.depth = float(depth)

    def particle_measure(self, particles):
        return particles.volume

    def cell_measure(self, grid):
        sl = grid.interior()
        return np.ascontiguousarray(grid.volume[sl] / grid.width[2][grid.g[2]] * self.depth)

    def convert(self, e):
        return e


class Kawaguchi(Slab):
    """2D: areal void fraction converted by Kawaguchi et al. (1995); the force per slab ``depth``."""

    name = "kawaguchi"

    def particle_measure(self, particles):
        return np.pi * particles.radius ** 2

    def cell_measure(self, grid):
        sl = grid.interior()
        return np.ascontiguousarray(grid.volume[sl] / grid.width[2][grid.g[2]])

    def convert(self, e):
        s = np.maximum(1.0 - e, 0.0)
        return 1.0 - KAWAGUCHI * s ** 1.5


def cell_size_ok(h: float, diameter: float, min_diameters: float) -> bool:
    """The cloud-in-cell void fraction stays bounded for cells of at least ~1.5 particle
    diameters: h >= min_diameters d (h the smallest cell [m], d the largest particle [m])."""
    return bool(h >= min_diameters * diameter)


def check_cell_size(grid, diameter: float, min_diameters: float) -> None:
    h = min(float(np.diff(f).min()) for f, a in zip(grid.faces, grid.active) if a)
    if not cell_size_ok(h, diameter, min_diameters):
        raise DumpflowError(
            f"fluid cells of {h:.4g} m are smaller than {min_diameters:g} particle diameters "
            f"({min_diameters * diameter:.4g} m): the cloud-in-cell void fraction needs cells of at least "
            f"~1.5 d to stay bounded; coarsen fluid.grid (e.g. cell_size = {2 * diameter:.3g}) or lower "
            f"coupling.min_cell_diameters knowingly")
