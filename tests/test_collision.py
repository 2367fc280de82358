"""Head-on binary collisions against the analytic linear spring-dashpot.

The code ends a contact when the normal force would become attractive (the
force is clipped at zero: contacts resist no tension), so the reference is the
``e_forceclip`` column of analytic_spring_dashpot_restitution.csv (Schwager &
Poeschel 2007), with the contact duration ``tc_omega0_forceclip`` (time with a
non-zero force)."""
import math

import numpy as np
import pytest

from dumpflow.models import DEMModel
from dumpflow.particles import LinearSpringDashpot, ParticleSet

from .conftest import MASS, R, data_file, read_csv_comments

K = 254.35


def collide(zeta, dimension, v0=0.1, omega_dt=0.005, law=None, direction=(1.0, 0.0, 0.0)):
    m_eff = 0.5 * MASS
    c = 2.0 * zeta * math.sqrt(K * m_eff)
    law = law or LinearSpringDashpot(k_n=K, c_n=c, k_s=97.82, c_s=0.0, friction=0.577)
    d = np.asarray(direction) / np.linalg.norm(direction)
    gap = 1e-6
    x1 = -(R + gap / 2) * d
    p = ParticleSet(np.array([x1, -x1]), R, 2500.0, vel=np.array([v0 / 2 * d, -v0 / 2 * d]))
    omega0 = math.sqrt(K / m_eff)
    dt = omega_dt / omega0
    m = DEMModel(p, [], contact=law, gravity=(0, 0, 0), dimension=dimension,
                 domain=((-1, -1, -1 if dimension == 3 else 0), (1, 1, 1 if dimension == 3 else 0)),
                 dt=None, safety=1.0)
    m.dt = dt                                 # resolve the contact finely (below the stable limit)
    p0 = p.momentum().copy()
    in_contact = 0
    max_drift = 0.0
    for _ in range(int(20 * math.pi / omega_dt)):
        m.step(1)
        f = np.linalg.norm(p.contact_force[0])
        if f > 0:
            in_contact += 1
        max_drift = max(max_drift, np.abs(p.momentum() - p0).max())
        sep = np.linalg.norm(p.pos[1] - p.pos[0]) - 2 * R
        if in_contact and sep > 0:
            break
    vrel = (p.vel[1] - p.vel[0]) @ d
    return vrel / v0, in_contact * dt * omega0, max_drift, MASS * v0


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.2, 0.5, 0.7])
def test_restitution_matches_force_clipped_linear_dashpot(zeta, dimension):
    table = read_csv_comments(data_file("analytic_spring_dashpot_restitution.csv"))
    k = int(np.argmin(np.abs(table["zeta"] - zeta)))
    row = {name: col[k] for name, col in table.items()}
    e, tc, drift, p_scale = collide(zeta, dimension)
    assert e == pytest.approx(row["e_forceclip"], abs=1e-3)
    assert tc == pytest.approx(row["tc_omega0_forceclip"], abs=2e-2)  # one step is 0.005
    # momentum: each pair force is evaluated from both sides as exact negatives
    assert drift <= 1e-15 * p_scale


def test_oblique_collision_conserves_momentum_to_roundoff():
    e, _, drift, p_scale = collide(0.3, 3, direction=(1.0, 0.7, -0.4))
    assert 0 < e < 1
    assert drift <= 1e-15 * p_scale


def test_paper_constants_do_not_rebound_measurably(dimension):
    """With the paper's constants (zeta ~ 1.6, over-damped) a bead-bead impact
    loses all but a small fraction of its approach speed."""
    law = LinearSpringDashpot()              # k_n 254.35, c_n 0.46 ...
    e, *_ = collide(0.0, dimension, law=law)
    zeta = 0.46 / (2 * math.sqrt(254.35 * 0.5 * MASS))
    assert zeta == pytest.approx(1.59, abs=0.01)
    assert 0.0 <= e < 0.15
