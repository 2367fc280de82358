"""The deposit profile and its width, height and centroid (SPEC §4).

The bed surface over x is the top (y + r - floor) of the highest particle in
each x bin.  Width: the extent in x over which that thickness is at least one
particle diameter; height: the greatest thickness; centroid: the mean x of
the deposited particle volume [m].
"""
from __future__ import annotations

import numpy as np


def deposit_profile(x, y, r, floor_y: float, bin_width: float, x_range=None):
    """(bin centres [m], bed thickness [m]) of the particles (x, y, r)."""
    lo, hi = x_range if x_range is not None else (x.min() - r.max(), x.max() + r.max())
    nb = max(1, int(np.ceil((hi - lo) / bin_width)))
    edges = lo + np.arange(nb + 1) * bin_width
    idx = np.clip(((x - lo) / bin_width).astype(int), 0, nb - 1)
    top = np.zeros(nb)
    np.maximum.at(top, idx, y + r - floor_y)
    return 0.5 * (edges[:-1] + edges[1:]), top


def deposit_metrics(x, y, r, floor_y: float, bin_width: float, min_thickness: float, x_range=None) -> dict:
    centres, thick = deposit_profile(x, y, r, floor_y, bin_width, x_range)
    thick_bins = np.flatnonzero(thick >= min_thickness)
    if len(thick_bins) == 0:
        width = 0.0
    else:
        width = (thick_bins[-1] - thick_bins[0] + 1) * bin_width
    vol = r ** 3
    return {"width_m": float(width), "height_m": float(thick.max() if len(thick) else 0.0),
            "centroid_x_m": float(np.sum(vol * x) / np.sum(vol)) if len(x) else 0.0}
