"""The exponential dashpots (``dem.dashpot = "exponential"`` and ``"exponential-tangential"``,
particles/dashpot.py) against the explicit one and the exact ODE: what a six (two) times longer
step keeps and what it changes.

The reference for a head-on impact is the linear spring-dashpot with the force clipped at zero
integrated at omega dt = 0.005 (the explicit scheme converged: test_collision.py checks it against
Schwager & Poeschel 2007)."""
import math

import numpy as np
import pytest

import dumpflow
from dumpflow.models import DEMModel
from dumpflow.particles import LinearSpringDashpot, ParticleSet, PlaneWall
from dumpflow.particles.dashpot import decay_factor

from .conftest import MASS, R

LAW = LinearSpringDashpot()                      # the paper's constants: over-damped


def impact(dashpot, wall, phase, v0=0.5, dt=None):
    """Restitution of a bead hitting a wall (or a bead, head-on) at v0 [m/s], the first contact
    step's overlap being ``phase`` [0, 1) of one step's travel (at a coarse step the restitution
    depends on it); the scheme's automatic step, or ``dt`` [s]."""
    probe = DEMModel(ParticleSet(np.zeros((1, 3)), R, 2500.0), [], contact=LAW, dashpot=dashpot)
    dt = dt or probe.dt
    gap = 1e-9 + phase * v0 * dt
    if wall:
        p = ParticleSet(np.array([[0.0, R + gap, 0.0]]), R, 2500.0, vel=np.array([[0.0, -v0, 0.0]]))
        walls = [PlaneWall(point=(0, 0, 0), normal=(0, 1, 0))]
    else:
        p = ParticleSet(np.array([[-R - gap / 2, 0.0, 0.0], [R + gap / 2, 0.0, 0.0]]), R, 2500.0,
                        vel=np.array([[v0 / 2, 0.0, 0.0], [-v0 / 2, 0.0, 0.0]]))
        walls = []
    m = DEMModel(p, walls, contact=LAW, gravity=(0, 0, 0), dimension=3, domain=((-1, -1, -1), (1, 1, 1)),
                 dashpot=dashpot, safety=1.0)
    m.dt = dt
    speed = (lambda: p.vel[0, 1]) if wall else (lambda: p.vel[1, 0] - p.vel[0, 0])
    gap_now = (lambda: p.pos[0, 1] - R) if wall else (lambda: p.pos[1, 0] - p.pos[0, 0] - 2 * R)
    n = 0
    while n < 3 or gap_now() < 0 or speed() < 0:
        m.step(1)
        n += 1
    return speed() / v0


def mean_restitution(dashpot, wall, dt=None):
    return float(np.mean([impact(dashpot, wall, q, dt=dt) for q in np.linspace(0.0, 0.95, 8)]))


def exact(wall):
    omega = math.sqrt(LAW.k_n / (MASS if wall else MASS / 2))
    return impact("explicit", wall, 0.0, dt=0.002 / omega)


def test_the_exponential_step_is_the_springs():
    """Six times the explicit step for the paper's beads, set by the spring (safety x 2 / omega of
    the bead-bead tangential mode), not by the over-damped dashpot."""
    p = ParticleSet(np.array([[0.0, 0.0, 0.0]]), R, 2500.0)
    ex, xp = (DEMModel(p, [], contact=LAW, dashpot=d).time_step_limit for d in ("explicit", "exponential"))
    m_t = MASS / 2 * 2 / 7
    assert xp.dt_max == pytest.approx(0.25 * 2 / math.sqrt(LAW.k_s / m_t), rel=1e-12)
    assert xp.dt_max / ex.dt_max == pytest.approx(6.0, rel=0.03)
    assert "tangential" in xp.limited_by


def test_the_tangential_scheme_takes_the_normal_modes_explicit_step():
    """exponential-tangential: the tangential dashpot decays exactly, so the step is safety x the
    explicit bound of the bead-bead normal mode (zeta ~ 1.6), twice the explicit scheme's for the
    paper's beads (whose step the over-damped tangential mode, zeta ~ 2.9, sets)."""
    p = ParticleSet(np.array([[0.0, 0.0, 0.0]]), R, 2500.0)
    ex, ht = (DEMModel(p, [], contact=LAW, dashpot=d).time_step_limit for d in ("explicit", "exponential-tangential"))
    m_n = MASS / 2
    zeta = LAW.c_n / (2 * math.sqrt(LAW.k_n * m_n))
    a = min(2 * (math.sqrt(1 + zeta ** 2) - zeta), 1 / zeta)
    assert ht.dt_max == pytest.approx(0.25 * a / math.sqrt(LAW.k_n / m_n), rel=1e-12)
    assert ht.dt_max / ex.dt_max == pytest.approx(2.0, rel=0.03)
    assert "bead-bead normal" in ht.limited_by


@pytest.mark.parametrize("wall", [True, False], ids=["bead-wall", "bead-bead"])
def test_the_tangential_schemes_head_on_impact_is_the_explicit_one_at_its_step(wall):
    """A head-on impact has no tangential motion: exponential-tangential is the explicit scheme at
    its (twice longer) step, to round-off.  Averaged over the phase, measured: e = 0.106 (wall) and
    0.057 (pair), against the explicit scheme's 0.111 and 0.063 at its own step and the exact ODE's
    0.115 and 0.069 -- a longer step of the same explicit dashpot damps a little more."""
    dt = DEMModel(ParticleSet(np.zeros((1, 3)), R, 2500.0), [], contact=LAW, dashpot="exponential-tangential").dt
    for q in (0.0, 0.4, 0.8):
        assert impact("exponential-tangential", wall, q) == pytest.approx(impact("explicit", wall, q, dt=dt), abs=1e-12)
    e_0, e_x = exact(wall), mean_restitution("explicit", wall)
    e_h = mean_restitution("exponential-tangential", wall)
    assert e_h < e_x and e_h == pytest.approx(e_0, rel=0.2)


def oblique(dashpot, angle, phase, v0=0.5, dt=None):
    """A bead hitting a wall at ``angle`` [deg] from the normal: (v_n / v_n0 rebound, v_t / v_t0,
    omega R / v_t0) after the contact; ``phase`` as in ``impact``."""
    a = math.radians(angle)
    vn, vt = v0 * math.cos(a), v0 * math.sin(a)
    probe = DEMModel(ParticleSet(np.zeros((1, 3)), R, 2500.0), [], contact=LAW, dashpot=dashpot)
    dt = dt or probe.dt
    p = ParticleSet(np.array([[0.0, R + 1e-9 + phase * vn * dt, 0.0]]), R, 2500.0, vel=np.array([[vt, -vn, 0.0]]))
    m = DEMModel(p, [PlaneWall(point=(0, 0, 0), normal=(0, 1, 0))], contact=LAW, gravity=(0, 0, 0), dimension=3,
                 domain=((-1, -1, -1), (1, 1, 1)), dashpot=dashpot, safety=1.0)
    m.dt = dt
    n = 0
    while n < 3 or p.pos[0, 1] < R or p.vel[0, 1] < 0:
        m.step(1)
        n += 1
    return np.array([p.vel[0, 1] / vn, p.vel[0, 0] / vt, -p.omega[0, 2] * R / vt])


@pytest.mark.parametrize("angle", [20, 70], ids=["sticking", "sliding"])
def test_an_oblique_impact_with_the_tangential_scheme_spins_and_slides_as_the_explicit_one(angle):
    """Where the contact sticks (20 deg from the normal) or slides (70 deg), the rebound's tangential
    velocity and spin within 2.5 % of the converged explicit scheme (omega dt ~ 0.0008), averaged over
    the phase (measured: at most 1.95 %, the spin at 20 deg).  Near 45 deg, where the contact
    passes from sticking to sliding, the weaker tangential dashpot (c phi(X), X ~ 0.5) moves the
    passage: at 45 deg v_t / v_t0 0.697 and omega R / v_t0 0.758 against 0.594 and 1.014 converged
    (README)."""
    ref = oblique("explicit", angle, 0.0, dt=2e-6)
    got = np.mean([oblique("exponential-tangential", angle, q) for q in np.linspace(0.0, 0.95, 8)], axis=0)
    assert got[1:] == pytest.approx(ref[1:], rel=0.025)


@pytest.mark.parametrize("wall, most", [(True, 1.45), (False, 2.1)], ids=["bead-wall", "bead-bead"])
def test_restitution_at_the_longer_step(wall, most):
    """The paper's beads at each scheme's own step, averaged over where in a step the contact
    begins (a contact lasts 6 exponential steps): the explicit scheme within 10 % of the exact
    ODE; the exponential one above it, by +33 % (wall: 0.152 against 0.115) and +93 % (pair:
    0.133 against 0.069) measured, bounded here -- the price of the step, stated in README: the
    beads still lose over 80 % of their approach speed."""
    e_0 = exact(wall)
    e_x = mean_restitution("explicit", wall)
    e_e = mean_restitution("exponential", wall)
    assert e_x == pytest.approx(e_0, rel=0.10)
    assert e_0 < e_e < most * e_0 and e_e < 0.2


def test_decay_factor():
    """phi(x) = (1 - exp(-x)) / x, continuous across its series branch; x phi(x) < 1 for all x, the
    bound that keeps a particle's damping stable at any step."""
    for x in (0.0, 1e-8, 9.99e-5, 1e-4, 0.3, 1.0, 5.0, 50.0):
        exact_phi = 1.0 if x == 0 else -math.expm1(-x) / x
        assert decay_factor(x) == pytest.approx(exact_phi, rel=1e-12)
        assert x * decay_factor(x) <= 1.0


@pytest.mark.parametrize("dashpot", ["explicit", "exponential", "exponential-tangential"])
def test_touching_beads_pushed_together_accelerate_as_one_body(dashpot):
    """A force F on one of two touching beads: both at F / 2m (a pairwise dashpot feels no common
    motion).  The block-Jacobi implicit dashpot, tried first, gave 0.60 of it at this step."""
    p = ParticleSet(np.array([[-R, 0.0, 0.0], [R, 0.0, 0.0]]), R, 2500.0)
    p.external_force[0, 0] = 0.01
    m = DEMModel(p, [], contact=LAW, gravity=(0, 0, 0), dimension=2, domain=((-1, -1, 0), (1, 1, 0)),
                 dashpot=dashpot)
    m.step(int(0.02 / m.dt))
    assert p.vel[:, 0] == pytest.approx(0.01 / (2 * MASS) * m.time, rel=1e-6)
    assert np.linalg.norm(p.pos[1] - p.pos[0]) < 2 * R


@pytest.mark.parametrize("dashpot", ["exponential", "exponential-tangential"])
def test_an_oblique_collision_keeps_momentum_to_round_off(dashpot):
    d = np.array([1.0, 0.7, -0.4]) / np.linalg.norm([1.0, 0.7, -0.4])
    x = (R + 5e-7) * d
    p = ParticleSet(np.array([-x, x]), R, 2500.0, vel=np.array([0.2 * d + [0, 0.05, 0], -0.2 * d]),
                    omega=np.array([[0, 0, 30.0], [10.0, 0, 0]]))
    m = DEMModel(p, [], contact=LAW, gravity=(0, 0, 0), dimension=3, domain=((-1, -1, -1), (1, 1, 1)),
                 dashpot=dashpot)
    p0 = p.momentum().copy()
    for _ in range(100):
        m.step(1)
        assert np.abs(p.momentum() - p0).max() <= 1e-15 * MASS * 0.4


@pytest.mark.parametrize("dashpot", ["exponential", "exponential-tangential"])
def test_a_sliding_sphere_decelerates_at_mu_g_and_rolls_at_five_sevenths(dashpot):
    """Coulomb sliding is the same force in both schemes: mu g, then v = 5/7 v0 (solid sphere)."""
    law = LinearSpringDashpot()
    y0 = R - MASS * 9.81 / law.k_n
    p = ParticleSet(np.array([[0.0, y0, 0.0]]), R, 2500.0, vel=np.array([[0.5, 0.0, 0.0]]))
    m = DEMModel(p, [PlaneWall(point=(0, 0, 0), normal=(0, 1, 0))], contact=law, dimension=3,
                 domain=((-5, -1, -1), (5, 1, 1)), dashpot=dashpot)
    m.step(20)
    t1, v1 = m.time, p.vel[0, 0]
    m.step(60)
    assert -(p.vel[0, 0] - v1) / (m.time - t1) == pytest.approx(0.577 * 9.81, rel=0.01)
    m.step(int(0.1 / m.dt))
    assert p.vel[0, 0] == pytest.approx(5 / 7 * 0.5, rel=0.01)
    assert p.vel[0, 0] == pytest.approx(-p.omega[0, 2] * R, rel=1e-3)


def test_the_settled_slab_is_the_explicit_schemes():
    """settle-slab (660 beads, 1 s), the means of 3 seeds at each scheme's own step: the exponential
    scheme's bed within 3 % of the explicit scheme's, height and solid fraction, the tangential one's
    within 1 %.  It is lower and denser, beyond the
    seeds' spread: h99 -2.2 % here, and in settle-box (6,100 beads, 3 seeds each) h99 0.02901 against
    0.02937 m (-1.2 %), solid fraction 0.607 against 0.599 (+1.3 %; LIGGGHTS 0.0297 m, 0.589).
    No bead lost, in 1/6 of the steps; it comes to rest more slowly (the dashpots of a dense bed are
    slowed): kinetic energy at 1 s up to 8e-8 J (1 mm/s rms), the explicit scheme's ~1e-9 J."""
    beds = {}
    for dashpot in ("explicit", "exponential", "exponential-tangential"):
        # no run folder: the beds are what is compared (files cost ~10 % of a slab's run)
        runs = [dumpflow.run("settle-slab", out=None, overrides=[
            f"dem.dashpot={dashpot}", "dem.dt=auto", f"particles.insertion.seed={seed}"]) for seed in (1, 2, 3)]
        beds[dashpot] = (np.mean([s["bed_height_m"] for s in runs]), np.mean([s["solid_fraction"] for s in runs]),
                         runs[0]["dem_steps"], max(s["kinetic_energy_J"] for s in runs),
                         sum(s["n_particles_lost"] for s in runs))
    (hx, fx, nx, _, _), (he, fe, ne, ke, lost) = beds["explicit"], beds["exponential"]
    assert he == pytest.approx(hx, rel=0.03) and fe == pytest.approx(fx, rel=0.03)
    assert ne < nx / 5 and lost == 0 and ke < 2e-7
    # the tangential scheme: the explicit scheme's bed within the seeds' spread (5 seeds: h99
    # 0.08034 +- 0.00043 against 0.08046 +- 0.00064 m, solid fraction 0.504 both) in half the steps
    ht, ft, nt, kt, lost_t = beds["exponential-tangential"]
    assert ht == pytest.approx(hx, rel=0.01) and ft == pytest.approx(fx, rel=0.01)
    assert nt < 0.55 * nx and lost_t == 0 and kt < 2e-8
