"""The fluid's numerical parts against exact answers: the pressure solvers
against a dense direct solve and each other, the THINC flux against its
defining integral, the VOF transport of a blob (conservation, bounds,
sharpness), the grid's geometry."""
import math

import numpy as np
import pytest

from dumpflow.case.build import build_fluid, build_grid
from dumpflow.fluid.free_surface import thinc_flux_fraction
from dumpflow.fluid.pressure import HSMAC, MultigridPCG

from .conftest import fluid_case, tank_case


def dense_matrix(pb):
    """The pressure operator of ``PressureProblem`` as a dense matrix (compact cells, C order)."""
    n = pb.grid.n
    N = int(np.prod(n))
    A = np.diag(pb.diag.ravel()).astype(float)
    idx = np.arange(N).reshape(n)
    for d, c in enumerate(pb.coef):
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[d], hi[d] = slice(0, n[d] - 1), slice(1, n[d])
        inner = [slice(None)] * 3
        inner[d] = slice(1, n[d])
        cc = c[tuple(inner)].ravel()
        a, b = idx[tuple(lo)].ravel(), idx[tuple(hi)].ravel()
        A[a, b] -= cc
        A[b, a] -= cc
    return A


def two_phase_problem(dimension=2):
    """A pressure system with a wavy water surface (density ratio 833), an
    obstacle and an open top, with a random right-hand side."""
    nz = 4 if dimension == 3 else 1
    case = fluid_case(dimension=dimension,
                      domain={"lower": [0, 0, 0], "upper": [0.3, 0.2, 0.05 if dimension == 3 else 0.0]},
                      fluid={"grid": {"cells": [15, 10, nz]},
                             "water": [{"type": "level", "level": 0.1, "amplitude": 0.02}],
                             "obstacles": [{"lower": [0.1, 0.0, 0.0], "upper": [0.14, 0.04, 0.05]}]})
    m = build_fluid(case)
    pb = m.problem
    dt = 1e-3
    pb.assemble(m.state.rho_face, m.state.void_fraction_face, dt)
    rng = np.random.default_rng(3)
    pb.rhs[...] = rng.standard_normal(pb.rhs.shape) * 1e-5 * (pb.diag > 0)
    return m, pb, dt


@pytest.mark.parametrize("dimension", [2, 3])
def test_multigrid_pcg_matches_direct_solve(dimension):
    m, pb, dt = two_phase_problem(dimension)
    A = dense_matrix(pb)
    act = pb.diag.ravel() > 0
    exact = np.zeros(A.shape[0])
    exact[act] = np.linalg.solve(A[np.ix_(act, act)], pb.rhs.ravel()[act])
    pb.p[...] = 0.0
    it, err = MultigridPCG(tolerance=1e-13).solve(pb, dt)
    assert err <= 1e-13 and it < 60
    scale = np.abs(exact).max()
    assert np.abs(pb.p.ravel() - exact).max() < 1e-7 * scale
    assert np.all(pb.p[pb.diag == 0] == 0.0)            # solid cells are not part of the system


def test_hsmac_and_multigrid_give_the_same_velocity():
    """Both solvers project the same predicted velocity onto the same divergence-free field."""
    m, pb, dt = two_phase_problem(2)
    s = m.state
    rng = np.random.default_rng(1)
    ustar = [rng.standard_normal(u.shape) * 0.1 * m.grid.open_face[d] for d, u in enumerate(s.vel)]
    results = []
    for solver in (MultigridPCG(tolerance=1e-12), HSMAC(tolerance=1e-12, max_iterations=200000)):
        pb.p[...] = 0.0
        vel = tuple(u.copy() for u in ustar)
        if isinstance(solver, HSMAC):
            it, err = solver.solve_velocity(pb, vel, s.rho_face, s.void_fraction_face, s.dvoid_dt, dt)
        else:
            pb.divergence(vel, s.void_fraction_face, s.dvoid_dt, out=pb.rhs)
            pb.rhs *= -1.0
            it, err = solver.solve(pb, dt)
            pb.correct(vel, s.rho_face, dt)
        assert err <= 1e-12
        div = pb.divergence(vel, s.void_fraction_face, s.dvoid_dt, out=np.zeros(m.grid.n))
        assert np.abs(div * dt / m.grid.volume[m.grid.interior()]).max() < 2e-12
        results.append((vel, pb.p.copy(), it))
    (v1, p1, it_mg), (v2, p2, it_hs) = results
    for d in range(2):
        assert np.abs(v1[d] - v2[d]).max() < 1e-7 * np.abs(ustar[d]).max()
    assert it_hs > 10 * it_mg                           # why multigrid is the default


def test_thinc_flux_is_the_integral_of_its_profile():
    """Flux fraction = integral of H over the swept part, H the tanh profile whose mean is F."""
    beta = 3.5
    xs = (np.arange(20000) + 0.5) / 20000
    for F in (0.05, 0.3, 0.5, 0.83):
        for f_lo, f_hi in ((0.0, 1.0), (1.0, 0.0)):
            gamma = 1.0 if f_hi > f_lo else -1.0
            # xi_c by bisection on the mean of H
            lo, hi = -5.0, 6.0
            for _ in range(200):
                xc = 0.5 * (lo + hi)
                mean = np.mean(0.5 * (1 + gamma * np.tanh(beta * (xs - xc))))
                if (mean > F) == (gamma > 0):
                    lo = xc
                else:
                    hi = xc
            H = 0.5 * (1 + gamma * np.tanh(beta * (xs - xc)))
            for c in (0.1, 0.45, 1.0):
                high = np.mean(H * (xs >= 1 - c))
                low = np.mean(H * (xs <= c))
                assert thinc_flux_fraction(F, f_lo, f_hi, c, beta, True) == pytest.approx(high, abs=2e-4)
                assert thinc_flux_fraction(F, f_lo, f_hi, c, beta, False) == pytest.approx(low, abs=2e-4)
            # the whole cell leaves: all of its water
            assert thinc_flux_fraction(F, f_lo, f_hi, 1.0, beta, True) == pytest.approx(F, abs=1e-12)
    assert thinc_flux_fraction(1.0, 1.0, 1.0, 0.3, beta, True) == pytest.approx(0.3)


def test_vof_transport_of_a_blob_is_conservative_bounded_and_sharp():
    """A square of water carried diagonally by a uniform flow in a closed box
    (no gravity effect: the velocity is imposed, the pressure is not solved)."""
    case = fluid_case(domain={"lower": [0, 0, 0], "upper": [1.0, 1.0, 0.0]},
                      fluid={"grid": {"cells": [50, 50, 1]},
                             "water": [{"type": "box", "lower": [0.1, 0.1, 0], "upper": [0.35, 0.35, 1]}],
                             "sides": {"+y": "free-slip"}})
    m = build_fluid(case)
    gr, s = m.grid, m.state
    for d, u in ((0, 1.0), (1, 0.5)):
        s.vel[d][gr.interior_faces(d)] = u
        s.vel[d][...] *= (np.arange(s.vel[d].shape[d]) >= gr.g[d]).reshape([-1 if e == d else 1 for e in range(3)])
        # faces on the walls carry nothing
        sl = [slice(None)] * 3
        sl[d] = gr.g[d]
        s.vel[d][tuple(sl)] = 0.0
        sl[d] = gr.g[d] + gr.n[d]
        s.vel[d][tuple(sl)] = 0.0
    v0 = m.water_volume()
    h = 1.0 / 50
    dt = 0.4 * h / 1.0
    work = {"indicator": s.work["indicator"], "flux": s.work["flux"]}
    for _ in range(int(0.4 / dt)):              # moves by (0.4, 0.2): stays clear of the walls
        m.free_surface.advect(gr, s.F, s.vel, dt, work)
    F = m.water_fraction()
    # uniform translation is divergence-free on the interior; the dilation term keeps volume exactly
    assert abs(m.water_volume() / v0 - 1.0) < 1e-12
    assert F.min() > -1e-6 and F.max() < 1 + 1e-6
    # sharp: cells strictly between 0.01 and 0.99 lie within ~3 cells of the square's outline
    mixed = (F[:, :, 0] > 0.01) & (F[:, :, 0] < 0.99)
    assert mixed.sum() < 4 * 3 * (0.25 / h)
    # centroid moved by u t
    xc = gr.centres[0][:, None]
    yc = gr.centres[1][None, :]
    cx = (F[:, :, 0] * xc).sum() / F.sum()
    cy = (F[:, :, 0] * yc).sum() / F.sum()
    assert cx == pytest.approx(0.225 + 0.4, abs=0.5 * h)
    assert cy == pytest.approx(0.225 + 0.2, abs=0.5 * h)


def test_grid_blocks_areas_and_open_faces():
    case = fluid_case(domain={"lower": [0, 0, 0], "upper": [0.584, 0.584, 0.0]},
                      fluid={"grid": {"x": [{"length": 0.292, "cells": 23}, {"length": 0.024, "cells": 4},
                                            {"length": 0.268, "cells": 19}],
                                      "y": [{"length": 0.048, "cells": 8}, {"length": 0.536, "cells": 42}]},
                             "obstacles": [{"lower": [0.292, 0, 0], "upper": [0.316, 0.048, 0]}]})
    gr = build_grid(case)
    assert gr.n == (46, 50, 1) and int((~gr.solid).sum()) == 2268      # interFoam's damBreak mesh
    assert np.diff(gr.faces[0])[23:27] == pytest.approx(0.006)
    assert gr.volume[gr.interior()].sum() == pytest.approx(0.584 ** 2)   # unit depth in 2D
    # walls closed, top open over fluid cells, obstacle faces closed
    top = gr.open_face[1][gr.g[0]:gr.g[0] + 46, gr.g[1] + 50, 0]
    assert top.min() == 1.0
    assert gr.open_face[0][gr.g[0], gr.g[1]:gr.g[1] + 50, 0].max() == 0.0
    assert gr.open_face[0][gr.g[0] + 23, gr.g[1], 0] == 0.0 and gr.open_face[0][gr.g[0] + 22, gr.g[1], 0] == 1.0
    assert gr.open_face[2].max() == 0.0                                 # a flat axis carries nothing


def test_tank_helper_is_the_hopper_tank():
    m = build_fluid(tank_case())
    assert m.water_volume() == pytest.approx(0.9 * 0.17)
    assert math.isclose(m.grid.upper[0] - m.grid.lower[0], 0.9)


def test_momentum_means_and_ratios_are_the_divisions_they_replace_to_the_bit():
    """The predictor's edge viscosity from stored reciprocals, and its density ratio that skips
    the division where it is 1, give what the divisions they replaced give, bit for bit: the
    harmonic mean of four cells (0 when a cell has no viscosity), the arithmetic mean on a wall
    edge, min(rho / rho_f, 1)."""
    from dumpflow.fluid.momentum import density_ratio, edge_viscosity, reciprocal
    rng = np.random.default_rng(4)
    # viscosities of water, air and turbulent water side by side, some cells without any
    m = 10.0 ** rng.uniform(-5.5, 0.5, (40, 30, 4))
    m[rng.random(m.shape) < 0.05] = 0.0
    inv = np.empty_like(m)
    reciprocal(m, inv)
    assert np.array_equal(inv[m > 0], 1.0 / m[m > 0]) and np.all(np.isposinf(inv[m == 0]))
    q = m.reshape(-1, 4)
    iq = inv.reshape(-1, 4)
    for (m1, m2, m3, m4), (i1, i2, i3, i4) in zip(q, iq):
        h = 0.0 if min(m1, m2, m3, m4) <= 0.0 else 4.0 / (1.0 / m1 + 1.0 / m2 + 1.0 / m3 + 1.0 / m4)
        assert edge_viscosity(m1, m2, m3, m4, i1, i2, i3, i4, False) == h
        assert edge_viscosity(m1, m2, m3, m4, i1, i2, i3, i4, True) == 0.25 * (m1 + m2 + m3 + m4)
    assert (q.min(axis=1) == 0).sum() > 10
    # densities across the surface: water, air and the mixtures between, equal ones included
    r = np.concatenate([rng.uniform(1.2, 1000.0, 3000), np.full(50, 1000.0), np.full(50, 1.2)])
    rf = np.concatenate([rng.uniform(1.2, 1000.0, 3000), np.full(50, 1000.0), np.full(50, 1.2)])
    got = np.array([density_ratio(a, b) for a, b in zip(r, rf)])
    assert np.array_equal(got, np.minimum(r / rf, 1.0)) and (got == 1.0).sum() > 1000
