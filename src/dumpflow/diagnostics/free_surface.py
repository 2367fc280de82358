"""Measurements of the free surface: water levels and the dam-break front.

* level at a gauge: the water height of the column of cells that holds
  (x, z), sum_j F_j h_j [m] (0 in a solid column); above the floor y0.
* front: along the bottom row of cells, from the left wall, the first place
  where F falls through 1/2, interpolated linearly between cell centres (as
  ``../shared/peers/dambreak_front.py`` does for interFoam) [m].
* leading edge: the same crossing scanned from the far end, so the farthest
  water on the floor; it differs from the front when the thin tip of the
  surge breaks into pieces (a film of one or two cells does) [m].
"""
from __future__ import annotations

import math

import numpy as np


def _column_index(grid, x, z):
    i = int(np.clip(np.searchsorted(grid.faces[0], x, side="right") - 1, 0, grid.n[0] - 1))
    if grid.n[2] == 1:
        k = 0
    else:
        zz = 0.5 * (grid.faces[2][0] + grid.faces[2][-1]) if z is None else z
        k = int(np.clip(np.searchsorted(grid.faces[2], zz, side="right") - 1, 0, grid.n[2] - 1))
    return i, k


def column_level(model, x, z=None) -> float:
    """Water height [m] of the column of cells at (x, z)."""
    gr = model.grid
    i, k = _column_index(gr, x, z)
    F = model.water_fraction()[i, :, k]
    h = np.diff(gr.faces[1])
    return float((F * h * (~gr.solid[i, :, k])).sum())


def front_position(model, z=None) -> float:
    """x [m] of the surge front along the floor (the left wall if the bottom cell is dry)."""
    gr = model.grid
    _, k = _column_index(gr, gr.faces[0][0], z)
    F = model.water_fraction()[:, 0, k]
    xc = gr.centres[0]
    solid = gr.solid[:, 0, k]
    if F[0] < 0.5:
        return float(gr.faces[0][0])
    for i in range(1, len(F)):
        if solid[i]:
            return float(gr.faces[0][i])          # blocked by an obstacle: its face
        if F[i] < 0.5:
            return float(xc[i - 1] + (F[i - 1] - 0.5) / (F[i - 1] - F[i]) * (xc[i] - xc[i - 1]))
    return float(gr.faces[0][-1])


def leading_edge(model, z=None) -> float:
    """x [m] of the farthest place on the floor where F falls through 1/2."""
    gr = model.grid
    _, k = _column_index(gr, gr.faces[0][0], z)
    F = model.water_fraction()[:, 0, k]
    xc = gr.centres[0]
    wet = np.flatnonzero((F >= 0.5) & ~gr.solid[:, 0, k])
    if len(wet) == 0:
        return float(gr.faces[0][0])
    i = int(wet[-1])
    if i == len(F) - 1:
        return float(gr.faces[0][-1])
    if gr.solid[i + 1, 0, k]:
        return float(gr.faces[0][i + 1])
    return float(xc[i] + (F[i] - 0.5) / (F[i] - F[i + 1]) * (xc[i + 1] - xc[i]))


def linear_sloshing_period(length: float, depth: float, mode: int, g: float) -> float:
    """Period [s] of the n-th standing wave in a tank of ``length`` [m] and water ``depth`` [m],
    linear potential theory: omega^2 = g k tanh(k h), k = n pi / L (Lamb 1932, art. 257)."""
    k = mode * math.pi / length
    return 2.0 * math.pi / math.sqrt(g * k * math.tanh(k * depth))


def zero_crossing_period(t, eta):
    """(mean period [s], number of periods) from the downward zero crossings of eta(t),
    each found by linear interpolation; (nan, 0) with fewer than two crossings."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    down = np.where((eta[:-1] > 0) & (eta[1:] <= 0))[0]
    tc = t[down] - eta[down] * (t[down + 1] - t[down]) / (eta[down + 1] - eta[down])
    if len(tc) < 2:
        return float("nan"), 0
    return float(np.diff(tc).mean()), len(tc) - 1
