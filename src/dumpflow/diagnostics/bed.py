"""Statistics of a settled bed, as the peers' ``dem_bed.py`` computes them.

* ``bed_height``: 99th percentile of the particle tops y + r [m] (robust to
  a few beads resting on the pile).
* ``solid_fraction``: volume of sphere caps inside the band 0.2 h .. 0.8 h,
  divided by the band's volume over the whole cross-section [-].
"""
from __future__ import annotations

import numpy as np


def sphere_slab_volume(y0, r, a, b):
    """Volume [m^3] of spheres (centres y0, radii r) between the planes y = a and y = b."""
    lo = np.clip(np.maximum(a, y0 - r), None, np.minimum(b, y0 + r))
    hi = np.minimum(b, y0 + r)
    lo = np.minimum(lo, hi)

    def prim(y):
        return r * r * (y - y0) - (y - y0) ** 3 / 3.0

    return np.pi * (prim(hi) - prim(lo))


def bed_height(y, r) -> float:
    """99th percentile of y + r [m]."""
    return float(np.percentile(y + r, 99))


def solid_fraction(y, r, cross_section_area: float, height: float) -> float:
    """Solid fraction in the band 0.2..0.8 of ``height`` over ``cross_section_area`` [m^2]."""
    a, b = 0.2 * height, 0.8 * height
    return float(np.sum(sphere_slab_volume(y, r, a, b)) / (cross_section_area * (b - a)))
