"""Neighbour search: Verlet lists built from a cell list, O(N).

Each mobile particle owns the list of every particle (mobile or fixed) whose
surface lies within ``skin`` of its own; the list is rebuilt only once two
particles may have closed the skin between them since the last build (Verlet
1967): once some particle has moved more than ``skin / 2``, the bounds of
``lists_hold`` decide.  The lists
are *full* (a pair appears in the lists of both its particles) so that the
force kernel can gather: each particle reads its neighbours and writes only
itself, which needs no locks and runs in parallel.

The tangential history of a contact is stored per list entry; a rebuild
copies it to the pair's new entry, so contacts keep their spring across
rebuilds.  Lists are compressed rows: ``offsets[i]:offsets[i+1]`` indexes
``index`` (the neighbour ids, in increasing order: the forces are summed in that order, so a
run does not depend on the cell grid) and ``history`` (xi, 3 components, [m]).

Each entry also knows its mirror (``mirror[s]``: the partner's entry for the same
pair, -1 against a fixed particle), so that the force kernel evaluates a pair once
and writes both sides; ``pair`` (entries x 6) holds each entry's force and torque
between the kernel's two passes.  ``own_offsets[i]:own_offsets[i+1]`` of ``own`` are the
entries particle i evaluates (its partner is fixed or of higher index): the kernel loops
over them alone instead of testing every entry, a branch as random as the particles'
order (settle-box's force kernel, a settling bed of 6,100 beads on one thread: ~1,100 -> ~800 us).
The build finds each pair once too, from the particle that owns it, and writes both of its
entries and their mirrors as it places it (``_build``): hopper-3d's build (7,140 particles,
50,034 entries, one process, two alternated pairs) 6.1-6.6 -> 4.3-4.7 ms, the same lists to the
bit; its scan's two tests taken without a branch (``_scan_block``), 5.0-5.3 -> 3.6-4.6 ms (three
alternated pairs).  A half-stencil build tried before this (on particles in random order, and
still searching each mirror) had been no faster.

The walls near a particle are listed the same way (``wall_offsets``,
``wall_index``: every wall whose closest point lies within radius + skin, in
wall order, enabled or not).  The skin argument holds for them too: a wall or a
fixed particle that moves (``motion``) is tested by how far its points have moved since the
last build (``lists_hold``, called by ``stepper``).  Testing every wall against every particle each step was half
of the contact kernel in the 2D hopper (6 walls, 700 beads: 175 -> 75 us).
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from .._numba import njit, njit_inline, njit_parallel, prange
from .walls import PLANE, wall_direction

NeighborList = namedtuple("NeighborList",
                          "offsets index history ref_pos wall_offsets wall_index mirror pair own_offsets own")


def empty_neighbor_list(n: int, pair_columns: int = 6) -> NeighborList:
    """No neighbours yet; ``pair`` keeps ``pair_columns`` per entry across rebuilds (force and
    torque, and what the dashpots' scheme adds: ``dashpot.PAIR_COLUMNS``)."""
    return NeighborList(np.zeros(n + 1, np.int64), np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((n, 3)),
                        np.zeros(n + 1, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64),
                        np.zeros((0, pair_columns)), np.zeros(n + 1, np.int64), np.zeros(0, np.int64))


@njit
def lists_hold(pos, mobile, active, ref, reach, skin):
    """Whether lists built with the mobile particles at ``ref`` still hold every pair and wall
    that can touch, once some particle has moved more than ``skin / 2`` (or a moving body's point
    has, by ``reach`` [m]).

    A pair missing from the lists was more than ``skin`` apart (surface to surface) at the
    build; it can touch only if the two displacements differ by more than ``skin``.  Half the
    skin each is the usual sufficient test, and the costly one where a cloud falls past beads at
    rest: the pair then closes by the fall of one of them, not by twice the fastest fall.
    Bounds on |d_i - d_j| that hold for every pair: the sum of the two largest displacements,
    and the diagonal of the box of all displacements with the origin in it (the walls and the
    fixed particles, which do not move).  A wall or fixed particle that moves closes on a
    particle by at most the largest displacement plus ``reach``.  Each bound is at most what
    the half-skin test allows, so it never rebuilds more often than that test."""
    n = pos.shape[0]
    a1 = 0.0                                     # the two largest squared displacements
    a2 = 0.0
    lo0 = lo1 = lo2 = 0.0                        # the box of the displacements and the origin
    hi0 = hi1 = hi2 = 0.0
    for i in range(n):
        if not (mobile[i] and active[i]):
            continue
        d0, d1, d2 = pos[i, 0] - ref[i, 0], pos[i, 1] - ref[i, 1], pos[i, 2] - ref[i, 2]
        s = d0 * d0 + d1 * d1 + d2 * d2
        if s > a2:
            if s > a1:
                a2 = a1
                a1 = s
            else:
                a2 = s
        lo0, hi0 = min(lo0, d0), max(hi0, d0)
        lo1, hi1 = min(lo1, d1), max(hi1, d1)
        lo2, hi2 = min(lo2, d2), max(hi2, d2)
    m1 = math.sqrt(a1)
    box = math.sqrt((hi0 - lo0) ** 2 + (hi1 - lo1) ** 2 + (hi2 - lo2) ** 2)
    return min(m1 + math.sqrt(a2), box) <= skin and m1 + reach <= skin


@njit
def _cell_coord(x, lo, inv_h, nc):
    c = int(math.floor((x - lo) * inv_h))
    # Clamping is 1-Lipschitz, so particles within one cell size of each other
    # stay in the same or adjacent cells even when they are off the grid.
    return min(nc - 1, max(0, c))


@njit
def bin_particles(pos, radius, active, lo, inv_h, nc):
    """Counting sort of the active particles into cells: (cell_start, items, near), ``near[k]``
    the position and radius of particle ``items[k]`` (x, y, z, r), so that a scan of a cell
    reads one contiguous block instead of gathering from the particles' order."""
    n = pos.shape[0]
    ncell = nc[0] * nc[1] * nc[2]
    cell = np.full(n, -1, np.int64)
    start = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        if active[i]:
            c = (_cell_coord(pos[i, 0], lo[0], inv_h, nc[0]) * nc[1]
                 + _cell_coord(pos[i, 1], lo[1], inv_h, nc[1])) * nc[2] + _cell_coord(pos[i, 2], lo[2], inv_h, nc[2])
            cell[i] = c
            start[c + 1] += 1
    for c in range(ncell):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    items = np.empty(start[ncell], np.int64)
    near = np.empty((start[ncell], 4))
    for i in range(n):
        if cell[i] >= 0:
            k = fill[cell[i]]
            items[k] = i
            near[k, 0], near[k, 1], near[k, 2], near[k, 3] = pos[i, 0], pos[i, 1], pos[i, 2], radius[i]
            fill[cell[i]] += 1
    return start, items, near


@njit_inline
def _scan_block(i, xi, yi, zi, ri, s0, s1, items, near, mobile, skin, out, k, limit, count):
    """The particles s0..s1 of the cell sort within ri + r_j + skin of particle i that i owns (a
    fixed one, or a mobile one of higher index: see ``_build``; see ``_scan_cells``); returns
    the count so far."""
    for s in range(s0, s1):
        j = items[s]
        dx, dy, dz = near[s, 0] - xi, near[s, 1] - yi, near[s, 2] - zi
        cut = ri + near[s, 3] + skin
        # i owns the pair unless j is mobile of lower index (or i itself): j is written where the
        # next neighbour goes and counted only if it is one, without a branch on either test (two
        # branches as random as the pack, mispredicted about once a candidate: ~15 % of a build)
        hit = (dx * dx + dy * dy + dz * dz < cut * cut) & ((j > i) | (not mobile[j]))
        if k >= 0 and count < limit:
            out[k + count] = j
        count += np.int64(hit)
    return count


@njit_inline
def _scan_cells(i, p, start, items, near, lo, inv_h, nc, skin, out, k, limit):
    """Visit the 27 cells around particle i and count the neighbours it owns (``_scan_block``);
    unless k < 0, write the first ``limit`` of them into out from k.  Cells adjacent along the last axis with
    more than one cell (z in 3D, y in 2D) are one run of the cell sort, scanned as one
    block: 9 blocks (2D: 3) instead of 27 cells, the same particles in the same order; and
    the block is read from ``near``, contiguous, not from the particles' arrays.  Measured,
    this was worth little (hopper-3d's settled pack, 7,140 beads, one process: 9.3 -> 8.6 ms
    a build, within the noise); kept as it is no slower and gives the same lists."""
    pos, radius = p.pos, p.radius
    xi, yi, zi, ri = pos[i, 0], pos[i, 1], pos[i, 2], radius[i]
    cx = _cell_coord(xi, lo[0], inv_h, nc[0])
    cy = _cell_coord(yi, lo[1], inv_h, nc[1])
    cz = _cell_coord(zi, lo[2], inv_h, nc[2])
    count = 0
    y0, y1 = max(cy - 1, 0), min(cy + 2, nc[1])
    z0, z1 = max(cz - 1, 0), min(cz + 2, nc[2])
    for ax in range(max(cx - 1, 0), min(cx + 2, nc[0])):
        if nc[2] == 1:                   # flat z: the y-neighbours are one run
            c0 = ax * nc[1] + y0
            count = _scan_block(i, xi, yi, zi, ri, start[c0], start[c0 + (y1 - y0)], items, near, p.mobile, skin,
                                out, k, limit, count)
        else:
            for ay in range(y0, y1):
                c0 = (ax * nc[1] + ay) * nc[2] + z0
                count = _scan_block(i, xi, yi, zi, ri, start[c0], start[c0 + (z1 - z0)], items, near, p.mobile,
                                    skin, out, k, limit, count)
    return count


@njit
def _wall_boxes(walls):
    """Each segment's or polygon's bounding box (lower, upper) [m] where it is now; a plane's
    is everything.  Outside its box widened by radius + skin a sphere cannot be near a wall:
    the box rejects most spheres at the cost of six comparisons (the closest-point test
    costs ~60 ns)."""
    nw = walls.kind.shape[0]
    box = np.empty((nw, 6))
    for w in range(nw):
        for a in range(3):
            box[w, a], box[w, 3 + a] = -np.inf, np.inf
        if walls.kind[w] != PLANE:
            for a in range(3):
                lo = hi = walls.verts[w, 0, a]
                for e in range(1, walls.nverts[w]):
                    lo = min(lo, walls.verts[w, e, a])
                    hi = max(hi, walls.verts[w, e, a])
                box[w, a], box[w, 3 + a] = lo, hi
    return box


@njit_inline
def _scan_walls(i, p, walls, box, skin, out, k, near):
    """Count (k < 0) or write into out from k the walls within radius + skin of particle i.
    Counting returns the walls found as bits too (walls 0-62), so that writing, given them
    as ``near`` (-1: not known), tests only the others: the wall test was two thirds of a
    rebuild in the 2D hopper (6 walls, 700 beads, ~60 ns a test, each done twice)."""
    count = 0
    bits = 0
    reach = p.radius[i] + skin
    for w in range(walls.kind.shape[0]):
        if k >= 0 and near >= 0 and w < 63:
            hit = (near >> w) & 1 == 1
        elif (p.pos[i, 0] < box[w, 0] - reach or p.pos[i, 0] > box[w, 3] + reach
              or p.pos[i, 1] < box[w, 1] - reach or p.pos[i, 1] > box[w, 4] + reach
              or p.pos[i, 2] < box[w, 2] - reach or p.pos[i, 2] > box[w, 5] + reach):
            hit = False
        else:
            _, _, _, dist = wall_direction(w, walls, p.pos[i, 0], p.pos[i, 1], p.pos[i, 2])
            hit = dist < reach
        if hit:
            if k >= 0:
                out[k + count] = w
            elif w < 63:
                bits |= 1 << w
            count += 1
    return count, bits


@njit_inline
def _sort_row(index, a, b):
    """Sort index[a:b] in place (insertion sort: a row is a few to a few tens of entries).
    Lists in index order make the run independent of the cell grid (its cell size and its
    visiting order), so the grid is free to be chosen for speed; and a row's search for an
    index can stop at the first larger one."""
    for s in range(a + 1, b):
        v = index[s]
        t = s - 1
        while t >= a and index[t] > v:
            index[t + 1] = index[t]
            t -= 1
        index[t + 1] = v


@njit_inline
def _carry_pairs(i, index, offsets, history, pair, old):
    """The tangential history of i's contacts that persist, and their force buffer (``pair``),
    from the old list to the new (both in index order: one merge, the old row's length and the
    new's; an old row out of order, as no build writes now, is searched entry by entry).  The
    force kernel writes every entry's buffer before it reads one, so carrying it changes no
    step; it keeps the last step's contact network (``diagnostics.contacts``) whole across a
    rebuild: a build left it empty, and so two of the 2D hopper's six snapshot figures showed
    no contact at all.  Every entry of the row is written, a new pair's zeros too, so the build
    allocates both arrays without zeroing them first (a pass over ~230 kB for the 2D hopper's
    3,161 entries)."""
    a, b = old.offsets[i], old.offsets[i + 1]
    ordered = True
    for t in range(a + 1, b):
        if old.index[t] < old.index[t - 1]:
            ordered = False
            break
    t = a
    for s in range(offsets[i], offsets[i + 1]):
        j = index[s]
        if not ordered:
            t = a
        while t < b and (old.index[t] < j if ordered else old.index[t] != j):
            t += 1
        if t < b and old.index[t] == j:
            history[s, 0] = old.history[t, 0]
            history[s, 1] = old.history[t, 1]
            history[s, 2] = old.history[t, 2]
            for c in range(pair.shape[1]):
                pair[s, c] = old.pair[t, c]
        else:                                    # a new pair: no spring yet, no force
            history[s, 0] = 0.0
            history[s, 1] = 0.0
            history[s, 2] = 0.0
            for c in range(pair.shape[1]):
                pair[s, c] = 0.0


@njit_parallel
def _build(p, old, lo, inv_h, nc, skin, walls):
    n = p.pos.shape[0]
    start, items, near = bin_particles(p.pos, p.radius, p.active, lo, inv_h, nc)
    # 1. each particle's own pairs: its fixed partners and its mobile partners of higher index, in a
    # row of `cap` (the last build's longest and a quarter more), copied once their count is known
    # (a longer row is scanned again).  Counting and writing in two scans was 80 % of a build
    # (settle-box: 2 x 3 ms of 7.6 ms); scanning every partner, as the build did before each pair
    # was found from one side, checked every mobile pair twice.
    cap = 8
    for i in range(n):
        cap = max(cap, old.own_offsets[i + 1] - old.own_offsets[i])
    cap += cap // 4 + 4
    rows = np.empty(n * cap, np.int32)
    own_offsets = np.zeros(n + 1, np.int64)
    for i in prange(n):
        if p.mobile[i] and p.active[i]:
            own_offsets[i + 1] = _scan_cells(i, p, start, items, near, lo, inv_h, nc, skin, rows, i * cap, cap)
    for i in range(n):
        own_offsets[i + 1] += own_offsets[i]
    found = np.empty(own_offsets[n], np.int64)
    for i in prange(n):
        a, m = own_offsets[i], own_offsets[i + 1] - own_offsets[i]
        if m > 0:
            if m <= cap:
                for q in range(m):
                    found[a + q] = rows[i * cap + q]
            else:
                _scan_cells(i, p, start, items, near, lo, inv_h, nc, skin, found, a, m)
            _sort_row(found, a, a + m)
    # 2. the rows: a particle's own pairs, and the pairs of the partners of lower index that own it
    offsets = np.zeros(n + 1, np.int64)
    for i in range(n):
        offsets[i + 1] += own_offsets[i + 1] - own_offsets[i]
        for q in range(own_offsets[i], own_offsets[i + 1]):
            if p.mobile[found[q]]:
                offsets[found[q] + 1] += 1
    for i in range(n):
        offsets[i + 1] += offsets[i]
    # 3. in index order (serial: O(entries)): row i holds, at its start, i's entries from the
    # partners of lower index (written as each of them was placed, so in index order); its own
    # pairs, sorted, are merged in from the back, each pair's two entries written together with
    # their mirrors (j's entry for i goes to j's next free place), and each of i's own entries is
    # listed in ``own``.  The rows come out sorted, each mirror and owned entry found as it is
    # written: a search of the partner's row for each pair (~1.1 of settle-box's ~6 ms build) and
    # a pass for the owned entries are no longer needed.
    index = np.empty(offsets[n], np.int64)
    mirror = np.full(offsets[n], -1, np.int64)
    own = np.empty(own_offsets[n], np.int64)
    fill = offsets[:-1].copy()
    for i in range(n):
        ia, ib, w = fill[i] - 1, own_offsets[i + 1] - 1, offsets[i + 1] - 1
        b0 = own_offsets[i]
        while ib >= b0:
            if ia >= offsets[i] and index[ia] > found[ib]:
                # an entry from a partner of lower index moves up (an own partner below it is fixed)
                index[w] = index[ia]
                t = mirror[ia]
                mirror[w] = t
                mirror[t] = w
                ia -= 1
            else:
                j = found[ib]
                index[w] = j
                own[ib] = w
                if p.mobile[j]:
                    t = fill[j]
                    fill[j] += 1
                    index[t] = i
                    mirror[w] = t
                    mirror[t] = w
                else:                            # (w may hold a moved entry's mirror)
                    mirror[w] = -1
                ib -= 1
            w -= 1
    history = np.empty((offsets[n], 3))          # each entry written by _carry_pairs
    pair = np.empty((offsets[n], old.pair.shape[1]))
    for i in prange(n):
        if offsets[i + 1] > offsets[i]:
            _carry_pairs(i, index, offsets, history, pair, old)
    dummy = np.zeros(1, np.int64)
    wcounts = np.zeros(n + 1, np.int64)
    near = np.zeros(n, np.int64)
    box = _wall_boxes(walls)
    for i in prange(n):
        if p.mobile[i] and p.active[i]:
            wcounts[i + 1], near[i] = _scan_walls(i, p, walls, box, skin, dummy, -1, -1)
    for i in range(n):
        wcounts[i + 1] += wcounts[i]
    wall_index = np.empty(wcounts[n], np.int64)
    for i in prange(n):
        if wcounts[i + 1] > wcounts[i]:
            _scan_walls(i, p, walls, box, skin, wall_index, wcounts[i], near[i])
    return NeighborList(offsets, index, history, p.pos.copy(), wcounts, wall_index, mirror, pair, own_offsets, own)


class CellGrid:
    """The cell list's geometry: cells of size ``2 r_max + skin`` over the domain
    box (one cell across a flat axis)."""

    def __init__(self, lower, upper, r_max: float, skin: float, n_particles: int = 1):
        self.lower = np.asarray(lower, np.float64)
        self.upper = np.asarray(upper, np.float64)
        self.skin = float(skin)
        self.size = 2.0 * r_max + self.skin
        extent = self.upper - self.lower
        # A few particles in a large domain would make a huge, empty grid:
        # cap the cell count at ~32 per particle by enlarging the cells (any
        # size >= the cut-off is correct, and the lists are the same: ``_sort_row``;
        # larger only costs more distance checks, smaller more empty cells).  Measured
        # on the settled packs (2026-12-20, one process, 7 alternations): hopper-3d's
        # 7,140 beads 10.2 mm cells (the cap of 8 per particle before) 8.9 ms a build,
        # 6.5 mm (its own cut-off, 32 per particle) 7.1 ms; the 2D hopper's the same
        # at either (~240 us; an older build, whose scan visited cell by cell, had made
        # its run 20 % slower with 6.5 mm cells: not measured again without the runs).
        max_cells = max(1000, 32 * n_particles)
        while True:
            self.shape = np.maximum(1, np.floor(extent / self.size).astype(np.int64))
            if np.prod(self.shape.astype(float)) <= max_cells:
                break
            self.size *= 1.25

    def build(self, p, old: NeighborList, walls) -> NeighborList:
        return _build(p, old, self.lower, 1.0 / self.size, self.shape, self.skin, walls)


build_neighbor_list = _build
