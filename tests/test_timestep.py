"""The DEM time step: the stability bound is where the scheme really goes unstable."""
import math

import numpy as np
import pytest

from dumpflow.models import DEMModel
from dumpflow.particles import LinearSpringDashpot, ParticleSet, PlaneWall
from dumpflow.particles.timestep import stability_bound

from .conftest import MASS, R


def bead_on_floor_settles(dt):
    """A bead on the floor under gravity, released 3x its static overlap deep:
    True if it stays on the floor and comes to rest."""
    law = LinearSpringDashpot()
    p = ParticleSet(np.array([[0.0, R - 3 * MASS * 9.81 / law.k_n, 0.0]]), R, 2500.0)
    m = DEMModel(p, [PlaneWall(point=(0, 0, 0), normal=(0, 1, 0))], contact=law,
                 dimension=3, domain=((-1, -1, -1), (1, 1, 1)), safety=1.0, dt=None)
    m.dt = dt
    for _ in range(3000):
        m.step(1)
        if p.pos[0, 1] > R:          # jumped off the floor
            return False
    return abs(p.vel[0, 1]) < 1e-9


def test_stability_bound_of_the_normal_bead_wall_mode():
    dt_b = stability_bound(254.35, 0.46, MASS)
    zeta = 0.46 / (2 * math.sqrt(254.35 * MASS))
    assert dt_b == pytest.approx(2 * (math.sqrt(1 + zeta ** 2) - zeta) / math.sqrt(254.35 / MASS))
    # 2 % below the bound the bead settles; 2 % above, the contact oscillation grows
    # until it throws the bead off the floor
    assert bead_on_floor_settles(0.98 * dt_b)
    assert not bead_on_floor_settles(1.02 * dt_b)


def test_auto_step_and_refusal_above_the_limit():
    from dumpflow.errors import DumpflowError
    p = ParticleSet(np.zeros((1, 3)), R, 2500.0)
    m = DEMModel(p, [], dimension=3)
    lim = m.time_step_limit
    assert m.dt == lim.dt_max
    # the paper's constants: the bead-bead tangential mode (zeta ~ 2.9) sets it
    assert "tangential" in lim.limited_by
    assert lim.damping_ratio_normal == pytest.approx(1.59, abs=0.01)
    assert lim.damping_ratio_tangential == pytest.approx(2.93, abs=0.01)
    with pytest.raises(DumpflowError, match=r"dem.dt = .* above the stable limit"):
        DEMModel(ParticleSet(np.zeros((1, 3)), R, 2500.0), [], dt=2 * lim.dt_max)


def test_a_diverging_run_stops_with_when_and_where():
    from dumpflow.errors import SimulationDiverged
    law = LinearSpringDashpot()
    p = ParticleSet(np.array([[0.0, R - 3 * MASS * 9.81 / law.k_n, 0.0], [0.0, 3 * R - 1e-4, 0.0]]), R, 2500.0)
    m = DEMModel(p, [PlaneWall(point=(0, 0, 0), normal=(0, 1, 0))], contact=law, dimension=3,
                 domain=((-1, -1, -1), (1, 1, 1)), v_max=5.0)
    m.dt = 20 * stability_bound(254.35, 0.46, 0.5 * MASS)     # far past the limit
    with pytest.raises(SimulationDiverged, match=r"diverged at t = .* particle \d+ at"):
        m.step(10000)
