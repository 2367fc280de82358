"""The liquid phase against physics: still water stays still (2D, 3D, with
k-epsilon), the first sloshing mode has the period of linear theory, a
closed tank keeps its water through a violent collapse, 3D reproduces 2D
when nothing varies across, homogeneous turbulence decays as the k-epsilon
equations say, and the two pressure solvers give the same flow."""
import numpy as np
import pytest

from dumpflow.case.build import build_fluid
from dumpflow.diagnostics.free_surface import column_level, front_position

from .conftest import data_file, fluid_case, tank_case


@pytest.mark.parametrize("dimension,turbulence", [(2, "laminar"), (2, "k-epsilon"), (3, "k-epsilon")])
def test_still_water_stays_still(dimension, turbulence):
    m = build_fluid(tank_case(nx=30, ny=12, nz=4 if dimension == 3 else 1, dimension=dimension, turbulence=turbulence))
    m.advance_to(0.5)
    assert m.max_speed() < 1e-4
    for x in (-0.3, 0.0, 0.3):
        assert column_level(m, x) == pytest.approx(0.17, abs=1e-6)
    assert abs(m.water_volume_error()) < 1e-9


def test_sloshing_period_matches_linear_theory():
    """First mode of the hopper tank, a/h = 0.02, on a coarse 90 x 30 grid: period within 1 %."""
    # the reference row: project_tank, mode 1 (L = 0.9 m, h = 0.17 m)
    path = data_file("analytic_sloshing_modes.csv")
    rows = [ln.split(",") for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    ref = next(float(r[6]) for r in rows[1:] if r[0] == "project_tank" and r[3] == "1")
    assert ref == pytest.approx(1.4716, abs=1e-3)
    m = build_fluid(tank_case(nx=90, ny=30, amplitude=0.0034))
    t, h = [], []
    while m.time < 3.2:
        m.advance_to(m.time + 0.005)
        t.append(m.time)
        h.append(column_level(m, -0.445) - 0.17)
    t, h = np.array(t), np.array(h)
    down = np.where((h[:-1] > 0) & (h[1:] <= 0))[0]
    crossings = t[down] - h[down] * (t[down + 1] - t[down]) / (h[down + 1] - h[down])
    assert len(crossings) >= 2
    period = float(np.diff(crossings).mean())
    assert period == pytest.approx(ref, rel=0.01)
    # the wave neither grows nor dies: the amplitude of the last half period is within 5 % of the first
    assert np.abs(h[t > 2.4]).max() == pytest.approx(0.0034, rel=0.05)


COLUMN = [{"type": "box", "lower": [0, 0, 0], "upper": [0.1, 0.15, 1]}]
TWO_COLUMNS = COLUMN + [{"type": "box", "lower": [0.3, 0, 0], "upper": [0.4, 0.15, 1]}]


@pytest.mark.parametrize("water", [COLUMN, TWO_COLUMNS], ids=["collapse", "head-on collision"])
def test_closed_tank_keeps_its_water_through_a_collapse(water):
    """A column collapses, hits the far wall and splashes in a closed box (or
    two columns run into each other and throw a jet up the middle): water
    volume to 1e-6 relative and 0 <= F <= 1 within 1e-6 the whole run."""
    case = fluid_case(domain={"lower": [0, 0, 0], "upper": [0.4, 0.2, 0.0]},
                      fluid={"grid": {"cells": [60, 30, 1]}, "sides": {"+y": "no-slip"},
                             "water": water, "turbulence": {"type": "k-epsilon"}})
    m = build_fluid(case)
    v0 = m.water_volume()
    worst = 0.0
    lo, hi = 0.0, 1.0
    while m.time < 0.6:
        m.advance_to(m.time + 0.02)
        worst = max(worst, abs(m.water_volume() / v0 - 1.0))
        F = m.water_fraction()
        lo, hi = min(lo, F.min()), max(hi, F.max())
    assert m.singular                       # no open side: the pressure is fixed up to a constant
    assert worst < 1e-6
    assert lo > -1e-6 and hi < 1 + 1e-6
    assert m.water_outflow == 0.0
    if water is TWO_COLUMNS:
        assert column_level(m, 0.2) > 0.0          # the masses met in the middle


def _dam_break(dimension, **fluid):
    f = {"grid": {"cells": [40, 16, 3 if dimension == 3 else 1]}, "turbulence": {"type": "laminar"}}
    f.update(fluid)
    return fluid_case(dimension=dimension, fluid=f,
                      dam_break={"column_width": 0.05, "column_height": 0.1, "tank_length": 0.4,
                                 "tank_height": 0.16, "tank_depth": 0.06 if dimension == 3 else 0.0})


def test_3d_reproduces_2d_when_nothing_varies_across():
    m2 = build_fluid(_dam_break(2))
    m3 = build_fluid(_dam_break(3, sides={"-z": "free-slip", "+z": "free-slip"}))
    m2.advance_to(0.15)
    m3.advance_to(0.15)
    F2, F3 = m2.water_fraction(), m3.water_fraction()
    for k in range(3):
        assert np.abs(F3[:, :, k] - F2[:, :, 0]).max() < 1e-6
    assert np.abs(m3.state.vel[2]).max() < 1e-6 * m3.max_speed()      # solver-tolerance noise only
    assert front_position(m3) == pytest.approx(front_position(m2), abs=1e-9)
    assert front_position(m2) > 0.1                        # it did move


def test_hsmac_gives_the_flow_of_multigrid():
    """The paper's pressure iteration and the fast solver: the same dam-break flow."""
    runs = []
    for pressure in ({"type": "mg-pcg", "tolerance": 1e-10}, {"type": "hsmac", "tolerance": 1e-10}):
        m = build_fluid(_dam_break(2, grid={"cells": [24, 10, 1]}, pressure=pressure))
        m.advance_to(0.1)
        runs.append(m)
    a, b = runs
    assert a.steps == b.steps
    assert np.abs(a.water_fraction() - b.water_fraction()).max() < 1e-5
    for d in range(2):
        assert np.abs(a.state.vel[d] - b.state.vel[d]).max() < 1e-5
    assert b.solve_iterations > 5 * a.solve_iterations


def test_homogeneous_turbulence_decays_as_k_epsilon_says():
    """Uniform k, eps in water at rest with free-slip sides (no walls, no
    production): dk/dt = -eps, deps/dt = -C2 eps^2/k, so
    k = k0 (1 + (C2 - 1) eps0 t / k0)^(-1/(C2 - 1))."""
    case = fluid_case(domain={"lower": [0, 0, 0], "upper": [0.2, 0.2, 0.0]},
                      fluid={"grid": {"cells": [8, 8, 1]},
                             "sides": {"-x": "free-slip", "+x": "free-slip", "-y": "free-slip", "+y": "free-slip"},
                             "water": [{"type": "box", "lower": [0, 0, 0], "upper": [0.2, 0.2, 1]}],
                             "turbulence": {"type": "k-epsilon", "reference_speed": 1.0},
                             "max_dt": 2e-3})
    m = build_fluid(case)
    s = m.state
    k0, e0 = s.initial_k, s.initial_eps
    C2 = 1.92
    m.advance_to(0.5)
    k = s.k[m.grid.interior()]
    exact = k0 * (1 + (C2 - 1) * e0 * 0.5 / k0) ** (-1 / (C2 - 1))
    assert k0 == pytest.approx(0.03 * 0.5 * 1.0 ** 2)                  # SPEC §3 initial state
    assert np.allclose(k, k.mean(), rtol=1e-9)                         # stays homogeneous
    assert k.mean() == pytest.approx(exact, rel=0.02)                  # first-order implicit decay
    assert k.mean() < 0.5 * k0                                        # and it did decay


def test_log_law_wall_function_gives_the_log_law_stress():
    """With k = u_tau^2 / sqrt(C_mu) and U_P on the log law at y_P, the wall
    viscosity returns tau_w = rho u_tau^2 (Launder & Spalding 1974); in the
    viscous sublayer it is the molecular viscosity."""
    from dumpflow.fluid.turbulence import E_LOG, KAPPA, log_law_wall
    nu, C_mu, y = 1e-6, 0.09, 2e-3
    for u_tau in (0.01, 0.05, 0.2):
        k = u_tau ** 2 / np.sqrt(C_mu)
        ut, yp, nu_w = log_law_wall(k, nu, y, C_mu)
        assert ut == pytest.approx(u_tau) and yp == pytest.approx(u_tau * y / nu)
        U = u_tau / KAPPA * np.log(E_LOG * yp)
        assert nu_w * U / y == pytest.approx(u_tau ** 2, rel=1e-12)
    _, yp, nu_w = log_law_wall((1e-4) ** 2 / np.sqrt(C_mu), nu, y, C_mu)
    assert yp < 11.06 and nu_w == nu


def test_time_step_keeps_the_courant_limits():
    """Every step obeys sum_d |u_d| dt / h_d <= cfl; every VOF sub-step |u_d| dt / h_d <= vof_courant."""
    from dumpflow.fluid.timestep import max_courant_rate
    m = build_fluid(_dam_break(2, cfl=0.8, vof_courant=0.4))
    gr, s = m.grid, m.state
    limited = set()
    while m.time < 0.2:
        rate_sum, rate_axis = max_courant_rate(*s.vel, *gr.width, m._g, m._n)
        subs0 = m.vof_substeps
        dt = m.step()
        limited.add(m.dt_limited_by.split(" (")[0])
        assert rate_sum * dt <= 0.8 * (1 + 1e-9)
        assert rate_axis * dt / (m.vof_substeps - subs0) <= 0.4 * (1 + 1e-9)
    assert "advective CFL" in limited          # the flow got fast enough to be limited by it
