"""The deposit profile and its width, height and centroid (SPEC §4).

The bed surface over x is the top (y + r - floor) of the highest particle in
each x bin.  Width: the extent in x over which that thickness is at least one
particle diameter; height: the greatest thickness; centroid: the mean x of
the deposited particle volume [m].

The width is set by the outermost bins: one bead lying alone far out, or one
resting on another, counts (a measured 0.48 m in the 2D hopper against 0.39 m
for the central 90 %).  ``span90_m``, the x range holding the central 90 % of
the deposited particles (5th to 95th percentile of x), is the robust measure
of how far the mound spreads; ``span_fraction`` sets the share.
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


def central_span(x, fraction: float = 0.9) -> float:
    """The x range [m] holding the central ``fraction`` of the points (equal tails)."""
    if len(x) < 2:
        return 0.0
    lo, hi = np.percentile(x, [50.0 * (1.0 - fraction), 50.0 * (1.0 + fraction)])
    return float(hi - lo)


def deposit_metrics(x, y, r, floor_y: float, bin_width: float, min_thickness: float, x_range=None) -> dict:
    centres, thick = deposit_profile(x, y, r, floor_y, bin_width, x_range)
    thick_bins = np.flatnonzero(thick >= min_thickness)
    if len(thick_bins) == 0:
        width = 0.0
    else:
        width = (thick_bins[-1] - thick_bins[0] + 1) * bin_width
    vol = r ** 3
    return {"width_m": float(width), "span90_m": central_span(x, 0.9),
            "height_m": float(thick.max() if len(thick) else 0.0), "n_particles": int(len(x)),
            "centroid_x_m": float(np.sum(vol * x) / np.sum(vol)) if len(x) else 0.0}
