"""Graded material (particles.grading, particles.materials): the drawn particles follow the
sieve curve by mass, the materials by their mass fractions, and a graded bed settles with its
step set by its lightest particle."""
import json

import numpy as np
import pytest

from dumpflow.case.loading import validate_case
from dumpflow.errors import DumpflowError
from dumpflow.particles.grading import LogNormal, Material, SieveCurve, draw_diameters, draw_materials, mass_passing

from .test_cli import run_cli

SIEVE = SieveCurve(sizes=[0.002, 0.003, 0.005, 0.008], passing=[0.0, 0.2, 0.6, 1.0])


def test_drawn_particles_follow_the_sieve_curve_by_mass():
    """20,000 particles drawn from a three-class sieve curve pass each sieve with the curve's mass
    fraction within 0.01 (the draw's sampling error is ~0.005)."""
    rng = np.random.default_rng(3)
    d = draw_diameters(SIEVE, 20000, rng)
    assert d.min() >= 0.002 and d.max() <= 0.008
    got = mass_passing(d, np.full(len(d), 2650.0), SIEVE.sizes)
    assert got == pytest.approx(SIEVE.passing, abs=0.01)


def test_lognormal_grading_has_its_median_and_spread_by_mass():
    g = LogNormal(d50=0.004, sigma_g=1.5)
    d = draw_diameters(g, 40000, np.random.default_rng(4))
    m = d ** 3
    order = np.argsort(d)
    cum = np.cumsum(m[order]) / m.sum()
    d16, d50, d84 = (d[order][np.searchsorted(cum, q)] for q in (0.16, 0.5, 0.84))
    assert d50 == pytest.approx(0.004, rel=0.03)
    assert d84 / d50 == pytest.approx(1.5, rel=0.05) and d50 / d16 == pytest.approx(1.5, rel=0.05)


def test_materials_are_drawn_by_their_mass_fractions():
    mats = [Material(name="sand", density=2650.0, mass_fraction=0.7), Material(name="shell", density=1800.0,
                                                                               mass_fraction=0.3)]
    rng = np.random.default_rng(5)
    d = np.full(30000, 0.004)
    rho = np.array([m.density for m in mats])[draw_materials(mats, d, rng)]
    assert (rho * d ** 3)[rho == 2650.0].sum() / (rho * d ** 3).sum() == pytest.approx(0.7, abs=0.01)


def _graded_box(**particles):
    p = {"count": 400, "grading": {"type": "sieve", "sizes": [0.003, 0.005, 0.008], "passing": [0.0, 0.5, 1.0]},
         "density": 2500.0, "insertion": {"type": "random", "lower": [0, 0, 0], "upper": [0.1, 0.2, 0.05], "seed": 2}}
    p.update(particles)
    return {"name": "g", "dimension": 3, "domain": {"lower": [0, 0, 0], "upper": [0.1, 0.3, 0.05]},
            "particles": p, "walls": [{"type": "box", "lower": [0, 0, 0], "upper": [0.1, 0.3, 0.05]}],
            "metrics": ["bed"], "time": {"end": 0.4, "output_interval": 0.05}}


def test_a_graded_bed_settles_with_the_step_of_its_lightest_particle(tmp_path):
    """400 spheres of 3-8 mm settle in a box: all at rest on the floor, none lost, the DEM step is the
    one of the smallest sphere (the same law with the 3 mm sphere's mass), and grading.png is drawn."""
    import tomli_w
    from dumpflow.particles import LinearSpringDashpot
    from dumpflow.particles.timestep import dem_time_step_limit
    (tmp_path / "g.toml").write_text(tomli_w.dumps(_graded_box()))
    code, _, err = run_cli(["run", str(tmp_path / "g.toml"), "--out", str(tmp_path / "r"), "--no-progress"])
    assert code == 0, err
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["n_particles_lost"] == 0
    r = 0.0015
    lim = dem_time_step_limit(LinearSpringDashpot(), 2500.0 * 4 / 3 * np.pi * r ** 3, r, 2.0, 0.25, 20.0)
    assert s["dem_dt_s"] == pytest.approx(lim.dt_max, rel=0.05)       # the drawn smallest is just above 3 mm
    assert (tmp_path / "r" / "figures" / "grading.png").exists()
    import csv
    rows = list(csv.DictReader((tmp_path / "r" / "particles_final.csv").open()))
    d = np.array([float(q["diameter_m"]) for q in rows])
    assert d.min() >= 0.003 and d.max() <= 0.008 and d.max() / d.min() > 2


@pytest.mark.parametrize("grading, words", [
    ({"type": "sieve", "sizes": [0.003, 0.005], "passing": [0.0, 0.9]}, "must end at 1"),
    ({"type": "sieve", "sizes": [0.005, 0.003], "passing": [0.0, 1.0]}, "positive and increasing"),
    ({"type": "sieve", "sizes": [0.003, 0.005, 0.008], "passing": [0.0, 0.7, 0.5, 1.0]}, "one per size"),
    ({"type": "sieve", "sizes": [0.003, 0.005, 0.008], "passing": [0.0, 0.7, 0.5]}, "must not decrease"),
])
def test_bad_sieve_curves_are_refused_with_the_reason(grading, words):
    with pytest.raises(DumpflowError, match=words):
        validate_case(_graded_box(grading=grading))


def test_a_material_without_density_or_fractions_that_do_not_add_up_are_refused():
    with pytest.raises(DumpflowError, match=r"materials\.0\.density"):
        validate_case(_graded_box(density=None, materials=[{"name": "sand", "mass_fraction": 1.0}]))
    with pytest.raises(DumpflowError, match="add up to 0.9"):
        validate_case(_graded_box(density=None, materials=[{"density": 2650.0, "mass_fraction": 0.9}]))
    with pytest.raises(DumpflowError, match="particles.density .one material. or particles.materials"):
        validate_case(_graded_box(materials=[{"density": 2650.0, "mass_fraction": 1.0}]))


def test_lattice_insertion_places_many_spheres_apart_inside_the_box():
    """The lattice insertion (for large counts): every sphere inside the box, clear of its walls
    and of every other sphere, filled from the floor up; too many for the box is refused."""
    from dumpflow.particles.insertion import LatticeFill, lattice_fill
    from dumpflow.particles.walls import BoxWalls
    spec = LatticeFill(lower=(0, 0, 0), upper=(0.1, 0.1, 0.05), seed=3)
    walls = [BoxWalls(lower=(0, 0, 0), upper=(0.1, 0.2, 0.05))]
    x = lattice_fill(spec, 3000, 0.0025, walls)
    assert len(x) == 3000
    assert np.all(x >= 0.0025 - 1e-12) and np.all(x[:, [0, 2]] <= np.array([0.1, 0.05]) - 0.0025 + 1e-12)
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)
    np.fill_diagonal(d2, 1.0)
    assert d2.min() >= 0.005 ** 2
    assert x[:, 1].max() < 0.1                     # a bed from the floor, not the whole box
    with pytest.raises(DumpflowError, match="holds"):
        lattice_fill(spec, 100000, 0.0025, walls)


def test_each_material_collides_by_its_own_law_and_a_mixed_pair_by_their_mean():
    """Two materials: one elastic (no dashpot), one the paper's over-damped law.  A head-on pair of
    the elastic one rebounds (e of the undamped spring, 1), a pair of the damped one barely does
    (< 0.15, test_collision), and a mixed pair takes the mean of the two laws' constants."""
    from dumpflow.models import DEMModel
    from dumpflow.particles import HertzMindlin, LinearSpringDashpot, ParticleSet
    elastic, damped = LinearSpringDashpot(c_n=0.0, c_s=0.0), LinearSpringDashpot()

    def e(mi, mj):
        R = 0.0025
        p = ParticleSet(np.array([[-R - 1e-7, 0, 0], [R + 1e-7, 0, 0]]), R, 2500.0,
                        vel=np.array([[0.05, 0, 0], [-0.05, 0, 0]]))
        p.material[:] = (mi, mj)
        m = DEMModel(p, [], contact=elastic, materials=[damped], gravity=(0, 0, 0), dimension=3,
                     domain=((-1, -1, -1), (1, 1, 1)))
        m.dt /= 10
        for _ in range(20000):
            m.step(1)
            if np.linalg.norm(p.pos[1] - p.pos[0]) > 2 * R + 1e-6 and p.vel[1, 0] > p.vel[0, 0]:
                break
        return (p.vel[1, 0] - p.vel[0, 0]) / 0.1, m
    e00, m = e(0, 0)
    e11, _ = e(1, 1)
    e01, _ = e(0, 1)
    assert e00 == pytest.approx(1.0, abs=2e-3) and e11 < 0.15 and e11 < e01 < e00
    assert m.contact_table[1].c_n == pytest.approx(0.5 * damped.c_n)       # the mixed pair's law
    with pytest.raises(DumpflowError, match="different kinds"):
        DEMModel(ParticleSet(np.zeros((1, 3)), 0.0025, 2500.0), [], contact=elastic,
                 materials=[HertzMindlin(youngs_modulus=1e8)])


def test_particles_are_numbered_along_a_space_filling_curve_each_with_its_own_size_and_material():
    """The inserted particles are renumbered so that neighbours in space are near in number (the
    force kernel's memory traffic, ``insertion.spatial_order``): consecutive particles lie a few
    diameters apart instead of a box's width, and each keeps the diameter and material it was
    inserted with (no two graded spheres overlap, the sizes and materials are the drawn ones)."""
    from dumpflow.case.build import _sizes_and_densities, build_particles
    from dumpflow.particles.insertion import insert, spatial_order
    case = validate_case(_graded_box(density=None, materials=[
        {"name": "sand", "density": 2650.0, "mass_fraction": 0.6},
        {"name": "shell", "density": 1800.0, "mass_fraction": 0.4}]))
    p = build_particles(case)
    r, rho, mat = _sizes_and_densities(case.particles)
    drawn = insert(case.particles.insertion, case.particles.count, r, case.walls)
    step = np.linalg.norm(np.diff(p.pos, axis=0), axis=1)
    step_drawn = np.linalg.norm(np.diff(drawn, axis=0), axis=1)
    assert np.median(step) < 0.3 * np.median(step_drawn)
    # the same spheres: each drawn (centre, radius, material, density) is one of the built ones
    key = lambda x, rr, m, d: sorted(zip(*(np.round(x, 12).T), np.round(rr, 12), m, d))
    assert key(p.pos, p.radius, p.material, p.density) == key(drawn, r, mat, rho)
    d2 = ((p.pos[:, None, :] - p.pos[None, :, :]) ** 2).sum(axis=2)
    reach = (p.radius[:, None] + p.radius[None, :]) ** 2
    np.fill_diagonal(d2, np.inf)
    assert np.all(d2 >= reach * (1 - 1e-12))
    # the order itself: a permutation, and centres in one cube keep their order
    x = np.array([[0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [0.01, 0.0, 0.0]])
    assert spatial_order(x, 0.02).tolist() == [1, 3, 2, 0]
    assert sorted(spatial_order(drawn, 0.01)) == list(range(len(drawn)))
