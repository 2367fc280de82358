"""Every Numba kernel against a plain NumPy reference on a random pack."""
import numpy as np
import pytest

from dumpflow.particles import (HertzMindlin, LinearSpringDashpot, ParticleSet, PlaneWall, PolygonWall,
                                SegmentWall)
from dumpflow.particles.dashpot import DASHPOTS
from dumpflow.particles.forces import contact_forces
from dumpflow.particles.neighbors import CellGrid, empty_neighbor_list, lists_hold
from dumpflow.particles.tangential import NoRollingResistance
from dumpflow.particles.walls import wall_arrays

from . import reference_numpy as ref
from .conftest import R


def random_pack(n=300, seed=0):
    rng = np.random.default_rng(seed)
    # a dense random cloud: many overlaps, some deep
    pos = rng.random((n, 3)) * np.array([0.04, 0.04, 0.02])
    radius = R * (0.8 + 0.4 * rng.random(n))
    mobile = rng.random(n) > 0.1
    p = ParticleSet(pos, radius, 2500.0, mobile=mobile, vel=rng.normal(0, 0.3, (n, 3)),
                    omega=rng.normal(0, 50.0, (n, 3)))
    return p, rng


WALLS = [PlaneWall(point=(0, 0.001, 0), normal=(0, 1, 0)),
         SegmentWall(a=(0.0, 0.02, 0.01), b=(0.04, 0.025, 0.01)),
         PolygonWall(vertices=[(0.0, 0.0, 0.018), (0.04, 0.0, 0.018), (0.04, 0.04, 0.018), (0.0, 0.04, 0.018)])]


@pytest.mark.parametrize("law", [LinearSpringDashpot(), LinearSpringDashpot(friction=0.05),
                                 HertzMindlin(youngs_modulus=5e6, restitution=0.5)],
                         ids=["linear", "linear-sliding", "hertz"])
def test_contact_kernel_matches_numpy_reference(law):
    p, rng = random_pack()
    skin = 0.0005
    grid = CellGrid((0, 0, 0), (0.04, 0.04, 0.02), p.radius.max(), skin, len(p))
    walls, _ = wall_arrays(WALLS)
    nl = grid.build(p.arrays(), empty_neighbor_list(len(p)), walls)
    owner = np.repeat(np.arange(len(p)), np.diff(nl.offsets))
    key = {(a, b): s for a, b, s in zip(owner, nl.index, range(len(nl.index)))}
    pairs = np.array([(s, key[(b, a)]) for (a, b), s in key.items() if a < b and (b, a) in key])
    s1, s2 = pairs.T
    # random histories, opposite in the two entries of a pair as the kernel keeps them
    nl.history[:] = rng.normal(0, 2e-5, nl.history.shape)
    nl.history[s2] = -nl.history[s1]
    # random wall histories where the list names the wall (elsewhere a history is 0: no contact)
    listed = np.zeros((len(p), len(walls.kind)), bool)
    for i in range(len(p)):
        listed[i, nl.wall_index[nl.wall_offsets[i]:nl.wall_offsets[i + 1]]] = True
    wall_hist = rng.normal(0, 2e-5, (len(p), len(walls.kind), 3)) * listed[..., None]
    hist0, whist0 = nl.history.copy(), wall_hist.copy()
    dt = 1e-5
    g = np.array([0, -9.81, 0])
    ext = rng.normal(0, 1e-3, (len(p), 3))
    force, torque, csum = np.zeros((len(p), 3)), np.zeros((len(p), 3)), np.zeros((len(p), 3))
    contact_forces(p.arrays(), nl, walls, wall_hist, law.params(), np.array([law.params()]), p.material,
                   NoRollingResistance().params(), dt, g,
                   ext, force, torque, csum, DASHPOTS["explicit"], np.zeros((0, 2)))

    # reference: every listed pair in contact, then every wall contact
    lawfn = ref.linear_law if law.type == "linear" else ref.hertz_law
    prm = law.params()
    F = np.zeros_like(force)
    T = np.zeros_like(torque)
    H = hist0.copy()
    j = nl.index
    d = p.pos[j] - p.pos[owner]
    dist = np.linalg.norm(d, axis=1)
    rs = p.radius[owner] + p.radius[j]
    touch = dist < rs
    H[~touch] = 0.0
    i, jj = owner[touch], j[touch]
    n = d[touch] / dist[touch, None]
    m_eff = 1.0 / (p.inv_mass[i] + p.inv_mass[jj])
    r_eff = p.radius[i] * p.radius[jj] / rs[touch]
    f, t, h = ref.contact_batch(lawfn, prm, dt, n, rs[touch] - dist[touch], p.radius[i], p.radius[jj], m_eff, r_eff,
                                p.vel[i] - p.vel[jj], p.omega[i], p.omega[jj], hist0[touch])
    np.add.at(F, i, f)
    np.add.at(T, i, t)
    H[touch] = h
    WH = whist0.copy()
    for a in range(len(p)):
        for w in range(len(walls.kind)):
            nv, dd = ref.closest_point(walls.kind[w], walls.point[w], walls.normal[w],
                                       walls.verts[w, :walls.nverts[w]], p.pos[a])
            if dd >= p.radius[a]:
                WH[a, w] = 0.0
                continue
            f, t, h = ref.contact_batch(lawfn, prm, dt, nv[None], np.array([p.radius[a] - dd]), p.radius[a:a + 1],
                                        np.zeros(1), p.mass[a:a + 1], p.radius[a:a + 1], p.vel[a:a + 1],
                                        p.omega[a:a + 1], np.zeros((1, 3)), whist0[a, w][None])
            F[a] += f[0]
            T[a] += t[0]
            WH[a, w] = h[0]
    mob = p.mobile
    C = F.copy()
    F = F + p.mass[:, None] * g + ext
    assert touch.sum() > 500 and (np.abs(WH - whist0).max() > 0)      # the test exercises contacts
    scale = np.abs(F[mob]).max()
    np.testing.assert_allclose(force[mob], F[mob], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(csum[mob], C[mob], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(torque[mob], T[mob], rtol=0, atol=1e-12 * np.abs(T[mob]).max())
    rows = np.repeat(mob, np.diff(nl.offsets))
    np.testing.assert_allclose(nl.history[rows], H[rows], rtol=0, atol=1e-12 * np.abs(H).max())
    np.testing.assert_allclose(wall_hist[mob], WH[mob], rtol=0, atol=1e-12 * np.abs(WH).max())
    # the two list entries of a mobile pair stay exactly opposite, and so do the forces
    assert len(s1) > 300
    assert np.array_equal(nl.history[s1], -nl.history[s2])


def test_neighbor_list_matches_brute_force_and_keeps_history():
    p, rng = random_pack(400, seed=3)
    skin = 0.0004
    grid = CellGrid((0, 0, 0), (0.04, 0.04, 0.02), p.radius.max(), skin, len(p))
    walls, _ = wall_arrays(WALLS)
    nl = grid.build(p.arrays(), empty_neighbor_list(len(p)), walls)
    # a first build keeps 14 pairs a particle owns in its scan's rows (``_build``): this pack has a
    # longer row, so the path that scans such a row again is checked below too
    assert np.diff(nl.own_offsets).max() > 14
    d = np.linalg.norm(p.pos[:, None] - p.pos[None], axis=2)
    cut = p.radius[:, None] + p.radius[None] + skin
    n_walls = 0
    for i in range(len(p)):
        listed = set(nl.index[nl.offsets[i]:nl.offsets[i + 1]])
        expect = set(np.flatnonzero((d[i] < cut[i]) & (np.arange(len(p)) != i))) if p.mobile[i] else set()
        assert listed == expect
        # the walls within radius + skin, in wall order
        near = [w for w in range(len(walls.kind))
                if ref.closest_point(walls.kind[w], walls.point[w], walls.normal[w],
                                     walls.verts[w, :walls.nverts[w]], p.pos[i])[1] < p.radius[i] + skin]
        assert list(nl.wall_index[nl.wall_offsets[i]:nl.wall_offsets[i + 1]]) == (near if p.mobile[i] else [])
        n_walls += len(near) if p.mobile[i] else 0
    assert n_walls > 50
    # each entry's mirror is the partner's entry for the same pair (-1: the partner has no list),
    # and the entries the particles own (``own``) hold every pair exactly once
    owner = np.repeat(np.arange(len(p)), np.diff(nl.offsets))
    for s, (i, j) in enumerate(zip(owner, nl.index)):
        t = nl.mirror[s]
        if p.mobile[j]:
            assert t >= 0 and owner[t] == j and nl.index[t] == i and nl.mirror[t] == s
        else:
            assert t == -1
    owned = [(owner[s], nl.index[s]) for s in nl.own]
    assert all(owner[s] == i for i in range(len(p)) for s in nl.own[nl.own_offsets[i]:nl.own_offsets[i + 1]])
    pairs = {tuple(sorted(ij)) if p.mobile[ij[1]] else ij for ij in zip(owner, nl.index)}
    assert len(owned) == len(set(owned)) == len(pairs)
    assert {tuple(sorted(ij)) if p.mobile[ij[1]] else ij for ij in owned} == pairs
    # the history and the last step's force buffer (the contact network's source) move with
    # their pair to its new entry; a new pair starts from zeros
    nl.history[:] = rng.normal(size=nl.history.shape)
    nl.pair[:] = rng.normal(size=nl.pair.shape)
    before = {(i, j): (nl.history[s].copy(), nl.pair[s].copy()) for i in range(len(p))
              for s, j in zip(range(nl.offsets[i], nl.offsets[i + 1]), nl.index[nl.offsets[i]:nl.offsets[i + 1]])}
    p.pos += rng.normal(0, 1e-4, p.pos.shape)        # move, then rebuild
    nl2 = grid.build(p.arrays(), nl, walls)
    kept = new = 0
    for i in range(len(p)):
        for s in range(nl2.offsets[i], nl2.offsets[i + 1]):
            j = nl2.index[s]
            if (i, j) in before:
                assert np.array_equal(nl2.history[s], before[(i, j)][0])
                assert np.array_equal(nl2.pair[s], before[(i, j)][1])
                kept += 1
            else:
                assert np.all(nl2.history[s] == 0.0) and np.all(nl2.pair[s] == 0.0)
                new += 1
    assert kept > 1000 and new > 10


def test_lists_hold_only_while_no_unlisted_pair_or_wall_can_touch():
    """The rebuild test (``lists_hold``) against the pairs themselves: whenever it says the lists
    hold, no two particles' displacements differ by more than the skin and none moved more than
    the skin less a moving body's reach, so no pair or wall left out can touch; it says so
    wherever every particle moved less than half the skin (never more rebuilds than that test),
    and where a cloud fell past beads at rest by more than half the skin and less than the skin."""
    p, rng = random_pack(400, seed=7)
    skin = 0.0004
    grid = CellGrid((0, 0, 0), (0.04, 0.04, 0.02), p.radius.max(), skin, len(p))
    walls, _ = wall_arrays(WALLS)
    nl = grid.build(p.arrays(), empty_neighbor_list(len(p)), walls)
    ref_pos = p.pos.copy()
    mob = np.flatnonzero(p.mobile & p.active)
    owner = np.repeat(np.arange(len(p)), np.diff(nl.offsets))
    listed = set(zip(owner, nl.index))
    held = {"cloud": 0, "random": 0}
    refused = 0
    for trial in range(400):
        kind = ("cloud", "random")[trial % 2]
        disp = np.zeros_like(ref_pos)
        if kind == "cloud":                  # a part falls together, the rest stays (a little noise)
            part = mob[rng.random(len(mob)) < 0.5]
            disp[part] = rng.uniform(0.2, 1.3) * skin * np.array([0.1, -1.0, 0.05]) / np.linalg.norm([0.1, -1.0, 0.05])
            disp[mob] += rng.normal(0, 0.02 * skin, (len(mob), 3))
        else:                                # each its own way, of a random size
            disp[mob] = rng.normal(0, rng.uniform(0.05, 0.5) * skin, (len(mob), 3))
        reach = rng.choice([0.0, rng.uniform(0, 0.6) * skin])
        pos = ref_pos + disp
        holds = lists_hold(pos, p.mobile, p.active, ref_pos, reach, skin)
        move = np.linalg.norm(disp[mob], axis=1)
        if move.max() <= 0.5 * skin and reach <= 0.5 * skin:
            assert holds                      # the half-skin test would not have rebuilt
        if not holds:
            refused += 1
            continue
        held[kind] += 1
        spread = np.linalg.norm(disp[mob][:, None] - disp[mob][None], axis=2).max()
        assert spread <= skin and move.max() + reach <= skin
        # and so every pair touching now is listed
        d = np.linalg.norm(pos[:, None] - pos[None], axis=2)
        touch = (d < p.radius[:, None] + p.radius[None]) & ~np.eye(len(p), dtype=bool)
        touch[~p.mobile] = False
        assert all((i, j) in listed for i, j in zip(*np.nonzero(touch)))
    assert held["cloud"] > 20 and held["random"] > 20 and refused > 20
    # a cloud 0.8 skin down past beads at rest: the half-skin test would rebuild, the lists hold
    disp = np.zeros_like(ref_pos)
    disp[mob[: len(mob) // 2], 1] = -0.8 * skin
    assert lists_hold(ref_pos + disp, p.mobile, p.active, ref_pos, 0.0, skin)
    assert not lists_hold(ref_pos + disp, p.mobile, p.active, ref_pos, 0.3 * skin, skin)   # a body closing in
    disp[mob[-1], 1] = 0.3 * skin            # one bead the other way: 1.1 skin between the two
    assert not lists_hold(ref_pos + disp, p.mobile, p.active, ref_pos, 0.0, skin)


def test_lists_are_in_index_order_whatever_the_cell_grid_and_an_unordered_old_list_keeps_its_history():
    """The rows are sorted, so the lists (and the order the forces are summed in) do not depend
    on the cell size the grid picks; a rebuild carries the history from an old row in any order."""
    p, rng = random_pack(400, seed=5)
    skin = 0.0004
    walls, _ = wall_arrays(WALLS)
    lists = []
    for r_cell in (p.radius.max(), 2.5 * p.radius.max()):        # cells of the cut-off, and larger ones
        grid = CellGrid((0, 0, 0), (0.04, 0.04, 0.02), r_cell, skin, len(p))
        lists.append(grid.build(p.arrays(), empty_neighbor_list(len(p)), walls))
    a, b = lists
    assert not np.isclose(CellGrid((0, 0, 0), (0.04, 0.04, 0.02), p.radius.max(), skin, len(p)).size,
                          CellGrid((0, 0, 0), (0.04, 0.04, 0.02), 2.5 * p.radius.max(), skin, len(p)).size)
    assert np.array_equal(a.offsets, b.offsets) and np.array_equal(a.index, b.index)
    assert all(np.all(np.diff(a.index[a.offsets[i]:a.offsets[i + 1]]) > 0) for i in range(len(p)))
    assert np.array_equal(a.mirror, b.mirror) and np.array_equal(a.own, b.own)
    # an old list whose rows are reversed (as no build writes them): its history still carried
    a.history[:] = rng.normal(size=a.history.shape)
    rev_index, rev_hist = a.index.copy(), a.history.copy()
    for i in range(len(p)):
        lo, hi = a.offsets[i], a.offsets[i + 1]
        rev_index[lo:hi], rev_hist[lo:hi] = a.index[lo:hi][::-1], a.history[lo:hi][::-1]
    grid = CellGrid((0, 0, 0), (0.04, 0.04, 0.02), p.radius.max(), skin, len(p))
    ordered = grid.build(p.arrays(), a, walls)
    reversed_ = grid.build(p.arrays(), a._replace(index=rev_index, history=rev_hist), walls)
    assert np.array_equal(ordered.index, reversed_.index) and np.array_equal(ordered.history, a.history)
    assert np.array_equal(reversed_.history, a.history) and np.abs(a.history).sum() > 0
