"""Contact statistics from the neighbour lists: number of contacts and the
largest overlap relative to the pair's mean diameter; the contact network for the figures."""
from __future__ import annotations

import math

import numpy as np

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


def contact_network(dem) -> tuple:
    """The contacts of the last DEM step, each once: (pairs (k, 2) of particle indices, the normal
    force [N] of each), from the force buffer of the neighbour lists (``particles.forces``)."""
    nl, p = dem.neighbors, dem.particles
    owner = np.repeat(np.arange(len(nl.offsets) - 1), np.diff(nl.offsets))
    j = nl.index
    once = (nl.mirror < 0) | (j > owner)                 # a mobile pair by its lower index
    f = nl.pair[:, :3]
    touching = once & np.any(f != 0.0, axis=1)
    i, j, f = owner[touching], j[touching], f[touching]
    d = p.pos[j] - p.pos[i]
    n = d / np.maximum(np.linalg.norm(d, axis=1), 1e-300)[:, None]
    fn = -(f * n).sum(axis=1)                            # the force on i pushes it away from j
    return np.stack([i, j], axis=1).astype(np.int32), np.maximum(fn, 0.0)
