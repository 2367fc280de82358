"""Contact statistics from the neighbour lists: number of contacts and the
largest overlap relative to the pair's mean diameter."""
from __future__ import annotations

import math

from .._numba import njit
from ..particles.walls import wall_direction


@njit
def contact_stats(p, nl, walls):
    """(number of bead-bead contacts counted once, max overlap / mean diameter,
    number of bead-wall contacts)."""
    n = p.pos.shape[0]
    count = 0
    wall_count = 0
    worst = 0.0
    for i in range(n):
        if not (p.mobile[i] and p.active[i]):
            continue
        for s in range(nl.offsets[i], nl.offsets[i + 1]):
            j = nl.index[s]
            if not p.active[j]:
                continue
            d = math.sqrt((p.pos[j, 0] - p.pos[i, 0]) ** 2 + (p.pos[j, 1] - p.pos[i, 1]) ** 2
                          + (p.pos[j, 2] - p.pos[i, 2]) ** 2)
            rs = p.radius[i] + p.radius[j]
            if d < rs:
                # a mobile-mobile pair is listed twice, a mobile-fixed one once
                count += 1 if (not p.mobile[j] or j > i) else 0
                worst = max(worst, (rs - d) / rs)
        for w in range(walls.kind.shape[0]):
            if walls.enabled[w]:
                _, _, _, dist = wall_direction(w, walls, p.pos[i, 0], p.pos[i, 1], p.pos[i, 2])
                if dist < p.radius[i]:
                    wall_count += 1
                    worst = max(worst, (p.radius[i] - dist) / (2.0 * p.radius[i]))
    return count, worst, wall_count
