"""The coupling against exact statements: the drag laws against SPEC §2
formulas, the 2D void-fraction conversion, the momentum the particles gain
against what the fluid loses, a settling bead's terminal velocity, and the
cell-size check."""
import math

import numpy as np
import pytest

from dumpflow.coupling.drag import (DiFelice, ErgunWenYu, SchillerNaumann, di_felice, ergun_wen_yu,
                                    schiller_naumann)
from dumpflow.coupling.void_fraction import Kawaguchi
from dumpflow.errors import DumpflowError

MU, RHO, D = 1.0e-3, 1000.0, 0.005
VP = math.pi * D ** 3 / 6


def spec_beta(a, rel):
    """SPEC §2, written out independently: beta per unit volume of mixture."""
    re = rel * a * D / (MU / RHO)
    if a <= 0.8:
        return MU * (1 - a) / (D ** 2 * a ** 2) * (150 * (1 - a) + 1.75 * re)
    cd = 24 / re * (1 + 0.15 * re ** 0.687) if re <= 1000 else 0.43
    return 0.75 * cd * MU * (1 - a) / D ** 2 * a ** -2.7 * re


@pytest.mark.parametrize("a", [0.4, 0.6, 0.8, 0.81, 0.9, 0.999])
@pytest.mark.parametrize("rel", [1e-3, 0.05, 0.5, 3.0])
def test_ergun_wen_yu_is_spec_section_2(a, rel):
    K = ergun_wen_yu(ErgunWenYu(form="as-printed").params(), a, D, VP, rel, MU, RHO)
    assert K == pytest.approx(spec_beta(a, rel) * VP / (1 - a), rel=1e-12)
    # model A (the default): the Ergun branch times a (Gidaspow), Wen-Yu as printed
    K_a = ergun_wen_yu(ErgunWenYu().params(), a, D, VP, rel, MU, RHO)
    assert K_a == pytest.approx(K * (a if a <= 0.8 else 1.0), rel=1e-12)


def test_arctan_blend_is_continuous_and_joins_the_branches():
    """Huilin & Gidaspow (2003): at the switch the blend is the mean of the two branches;
    0.1 away it is within 5 % of the branch on that side (1.2 % weight of the other);
    it has no jump (the step drops K 3.4x at a = 0.8 for these beads)."""
    law_b = ErgunWenYu(blend="arctan").params()
    law_s = ErgunWenYu().params()
    rel = 0.2
    below = ergun_wen_yu(law_s, 0.8, D, VP, rel, MU, RHO)
    above = ergun_wen_yu(law_s, 0.8 + 1e-12, D, VP, rel, MU, RHO)
    assert below / above > 3.0                      # the step's jump
    from dumpflow.coupling.drag import ergun_wen_yu_blend
    mid = ergun_wen_yu_blend(law_b, 0.8, D, VP, rel, MU, RHO)
    assert mid == pytest.approx(0.5 * (below + above), rel=1e-9)
    assert ergun_wen_yu_blend(law_b, 0.7, D, VP, rel, MU, RHO) == pytest.approx(
        ergun_wen_yu(law_s, 0.7, D, VP, rel, MU, RHO), rel=0.05)
    assert ergun_wen_yu_blend(law_b, 0.9, D, VP, rel, MU, RHO) == pytest.approx(
        ergun_wen_yu(law_s, 0.9, D, VP, rel, MU, RHO), rel=0.05)
    a = np.linspace(0.6, 0.95, 3501)
    k = np.array([ergun_wen_yu_blend(law_b, x, D, VP, rel, MU, RHO) for x in a])
    assert np.abs(np.diff(k) / k[1:]).max() < 0.02         # steepest: ~1 % per 1e-4 of a (the step: 240 %)


def test_single_sphere_limits_agree():
    """At a -> 1 Wen-Yu is Schiller-Naumann; Di Felice's single-sphere limit is the
    Dallavalle C_D = (0.63 + 4.8/sqrt(Re))^2, within 30 % of Schiller-Naumann at Re 10-2500."""
    for rel in (0.01, 0.1, 0.47):
        k_sn = schiller_naumann(SchillerNaumann().params(), 1.0, D, VP, rel, MU, RHO)
        k_wy = ergun_wen_yu(ErgunWenYu().params(), 1.0 - 1e-12, D, VP, rel, MU, RHO)
        k_df = di_felice(DiFelice().params(), 1.0, D, VP, rel, MU, RHO)
        assert k_wy == pytest.approx(k_sn, rel=1e-9)
        assert k_df == pytest.approx(k_sn, rel=0.3)
    # Stokes: K -> 3 pi mu d
    assert schiller_naumann(SchillerNaumann().params(), 1.0, D, VP, 1e-9, MU, RHO) == \
        pytest.approx(3 * math.pi * MU * D, rel=1e-4)          # (1 + 0.15 Re^0.687), Re = 5e-6


def test_kawaguchi_conversion():
    """e3 = 1 - 2/sqrt(pi sqrt 3) (1 - e2)^1.5: empty stays 1; hexagonal packing of
    circles (1 - e2 = pi / (2 sqrt 3)) gives the 3D close packing of spheres, pi / (3 sqrt 2)."""
    conv = Kawaguchi(D).convert
    assert conv(np.array(1.0)) == 1.0
    hex2 = math.pi / (2 * math.sqrt(3))
    assert 1 - conv(np.array(1 - hex2)) == pytest.approx(math.pi / (3 * math.sqrt(2)), rel=1e-3)


def _coupled_box(n=30, seed=3):
    """A 2D water tank with a loose cloud of beads moving through it."""
    from dumpflow.case import build_model
    from dumpflow.case.loading import validate_case
    case = validate_case({
        "name": "t", "dimension": 2, "domain": {"lower": [0, 0, 0], "upper": [0.2, 0.3, 0.0]},
        "particles": {"count": n, "diameter": 0.005, "density": 2500.0,
                      "insertion": {"type": "random", "lower": [0.05, 0.08, 0], "upper": [0.15, 0.16, 0], "seed": seed}},
        "walls": [{"type": "box", "lower": [0, 0, 0], "upper": [0.2, 0.3, 0.0], "open": ["+y"]}],
        "fluid": {"grid": {"cell_size": 0.01}, "water": [{"type": "level", "level": 0.2}],
                  "turbulence": {"type": "laminar"}},
        "time": {"end": 0.1}})
    return case, build_model(case)


def test_particles_gain_the_momentum_the_fluid_loses():
    """The drag impulse the beads received in their DEM sub-steps (implicit, with u_f
    and K frozen) is what the fluid's faces lose in the same step, to round-off."""
    case, m = _coupled_box()
    rng = np.random.default_rng(0)
    p = m.dem.particles
    p.vel[p.mobile, :2] = rng.normal(0, 0.2, (p.n_mobile, 2))
    m.advance_to(0.03)                                  # a moving fluid and moving beads
    m.step()
    dt = m.dt
    fluid_gain = np.array([(m.fluid.state.source[d] * m.face_volume[d]).sum() for d in range(3)]) * dt
    bead_gain = p.drag_impulse[p.mobile & p.active].sum(axis=0)
    assert np.abs(bead_gain).max() > 1e-6                 # there is an exchange to balance
    assert np.allclose(bead_gain, m.drag_total, rtol=1e-12, atol=1e-18)
    assert np.allclose(fluid_gain, -m.drag_total, rtol=1e-12, atol=1e-18)


def test_implicit_drag_relaxes_a_bead_without_overshoot():
    """A bead in still water with gravity off, given 1 m/s: each DEM sub-step is
    v <- v / (1 + dt K/m), so after the step v = v0 / (1 + c)^n exactly, even at
    c = dt K / m = 5 where an explicit step would reverse the bead (1 - 5 < -1)."""
    from dumpflow.models import DEMModel
    from dumpflow.particles.particle_set import ParticleSet
    p = ParticleSet(np.array([[0.05, 0.05, 0.0]]), 0.0025, 2500.0, vel=np.array([[1.0, 0.0, 0.0]]))
    dem = DEMModel(p, [], gravity=(0, 0, 0), dimension=2, domain=((0, 0, 0), (0.1, 0.1, 0)))
    K = 5.0 * p.mass[0] / dem.dt
    p.drag_k[0] = K
    dem.step(4)
    c = dem.dt * K / p.mass[0]
    assert p.vel[0, 0] == pytest.approx(1.0 / (1 + c) ** 4, rel=1e-12) and p.vel[0, 0] > 0
    # and the impulse it reports is the momentum it lost
    assert p.drag_impulse[0, 0] == pytest.approx(p.mass[0] * (p.vel[0, 0] - 1.0), rel=1e-12)


def test_settling_bead_reaches_the_terminal_velocity_of_its_drag_law(tmp_path):
    """analytic_terminal_velocity.csv: 5 mm glass bead in water, Schiller-Naumann 0.473 m/s, within 2 %."""
    import dumpflow
    from .conftest import data_file
    path = data_file("analytic_terminal_velocity.csv")
    rows = [ln.split(",") for ln in path.read_text().splitlines() if ln and not ln.startswith("#")]
    ref = float(next(r for r in rows if r[0] == "glass_5mm")[5])          # w_SN [m/s]
    assert ref == pytest.approx(0.473, abs=1e-3)
    s = dumpflow.run("settling-sphere", out=tmp_path)
    assert s["n_particles_lost"] == 0 and abs(s["water_volume_rel_error"]) < 1e-6
    assert s["terminal_velocity_m_s"] == pytest.approx(ref, rel=0.02)
    assert s["terminal_velocity_spread_rel"] < 0.01              # steady, not still accelerating



def test_cells_too_small_for_the_void_fraction_are_refused():
    from dumpflow.case import build_model, load_case
    with pytest.raises(DumpflowError, match="smaller than 1.5 particle diameters"):
        build_model(load_case("hopper", ["fluid.grid.cell_size=0.005"]))


def test_packed_bed_pressure_gradient_against_ergun():
    """A fixed lattice bed (porosity 0.40) under a uniform upflow: the default law
    (Di Felice) and the paper's Ergun / Wen-Yu in its consistent model-A form give
    Ergun's gradient (analytic_ergun.csv, U = 0.02 m/s: 1986.49 Pa/m) within 5 %;
    SPEC §2 as printed gives Ergun / porosity (the double count the validation
    report states)."""
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation" / "packed-bed"))
    from bed import pressure_gradient
    ref = 1986.49
    g_d, eps, a_grid = pressure_gradient(0.02, 0.40, t_end=0.2)          # the default: Di Felice
    assert eps == pytest.approx(0.40) and a_grid == pytest.approx(0.40, abs=0.005)
    assert g_d == pytest.approx(ref, rel=0.05)
    g_a, _, _ = pressure_gradient(0.02, 0.40, t_end=0.2, drag=ErgunWenYu())   # model A
    assert g_a == pytest.approx(ref, rel=0.05)
    g_s, _, _ = pressure_gradient(0.02, 0.40, t_end=0.2, drag=ErgunWenYu(form="as-printed"))
    assert g_s == pytest.approx(ref / 0.40, rel=0.05)


def test_hopper_water_fraction_stays_in_bounds_while_the_beads_enter():
    """The hopper at smoke size, from release until the cloud is in the water (0.28 s):
    0 <= F <= 1 to 1e-9 in every cell after every fluid step (the free surface carries
    a F between the void fractions of one water content: it reached 1.44 when the step's
    start took the last step's F), and the water is conserved to 1e-3."""
    from dumpflow.case import build_model, load_case
    from dumpflow.case.build import build_simulation
    case = load_case("hopper", ["settle.max_time=0.2", "time.end=0.28", "output.markers=0"])
    m = build_model(case)
    build_simulation(case, None, progress=False, model=m).settle()
    f = m.fluid
    sl = f.grid.interior()
    worst_hi, worst_lo, wet_beads = 0.0, 0.0, 0
    while m.time < 0.28 - 1e-12:
        m.step(0.28)
        F = f.state.F[sl]
        worst_hi, worst_lo = max(worst_hi, float(F.max()) - 1.0), min(worst_lo, float(F.min()))
    p = m.dem.particles
    wet_beads = int(((p.pos[:, 1] < 0.17) & p.mobile).sum())
    assert wet_beads > 100                           # the cloud has entered the water
    assert worst_hi <= 1e-9 and worst_lo >= -1e-9
    assert abs(m.water_volume_error()) < 1e-3


def test_hopper_smoke_with_markers_snapshots_and_figures(tmp_path):
    """The default case at smoke size: settle, release, a coupled stretch with
    markers and a snapshot; figures and snapshots written."""
    import json
    from .test_cli import run_cli
    code, _, err = run_cli(["run", "--out", str(tmp_path), "--no-progress", "--set", "settle.max_time=0.2",
                            "--set", "time.end=0.04", "--set", "output.markers=500",
                            "--set", "output.snapshot_times=[0.02]", "--set", "output.contact_force_times=[0.02]",
                            "--set", "output.paraview_interval=0.02", "--set", "output.animation_interval=0.02"])
    assert code == 0, err
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["case"] == "hopper" and s["n_particles"] == 660 and s["fluid_steps"] > 0 and s["dem_steps"] > 0
    assert s["n_particles_lost"] == 0 and set(s["gauges"]) == {"C", "L15", "R15", "L30", "A"}
    # at 0.04 s every bead is still above the still water: no deposit yet (not the hopper's width)
    # (its bound kept, the still water of the case's level, for ``dumpflow plot`` to draw it again)
    assert s["deposit"] == {"n_particles": 0, "max_y_m": pytest.approx(0.17, abs=1e-12)}
    for f in ("snapshot_0.02.png", "vectors_0.02.png", "contact_forces_0.02.png", "gauges.png", "deposit.png",
              "animation.mp4"):
        assert (tmp_path / "figures" / f).stat().st_size > 1000, f
    import imageio_ffmpeg                         # H.264, a frame every 0.02 s from t = 0 to 0.04 s
    assert imageio_ffmpeg.count_frames_and_secs(str(tmp_path / "figures" / "animation.mp4"))[0] == 3
    snaps = np.load(tmp_path / "snapshots.npz")
    assert snaps["s0_markers"].shape == (500, 2) and float(snaps["s0_t"]) == pytest.approx(0.02)
    # ParaView: three series, frames at 0, 0.02, 0.04 s, headers that say what they hold
    pv = tmp_path / "paraview"
    for series in ("fields", "particles", "markers"):
        pvd = (pv / f"{series}.pvd").read_text()
        assert pvd.count("<DataSet") == 3 and 'timestep="0.04"' in pvd
    head = (pv / "fields_00001.vtr").read_bytes()[:2000].decode("latin-1")
    assert 'WholeExtent="0 90 0 30 0 1"' in head and 'Name="water_fraction"' in head and 'Name="velocity"' in head
    from dumpflow.output.vtk import read_vtk
    fields, beads = read_vtk(pv / "fields_00001.vtr"), read_vtk(pv / "particles_00001.vtu")
    # 2D: the grid one cell (0.01 m) thick, centred on the beads' plane
    assert fields["z"] == pytest.approx([-0.005, 0.005]) and np.all(beads["points"][:, 2] == 0.0)
    assert fields["water_fraction"].shape == (2700,) and beads["velocity"].shape == (700, 3)
    head = (pv / "particles_00001.vtu").read_bytes()[:3000].decode("latin-1")
    assert 'NumberOfPoints="700"' in head and 'Name="contact_force"' in head
    assert 'Name="id" NumberOfComponents="1" type="Int64"' in head                # integers as integers
    assert 'Name="fixed" NumberOfComponents="1" type="Int32"' in head
    # dumpflow plot redraws the same figures from the outputs alone
    import shutil
    drawn = {f.name: f.read_bytes() for f in (tmp_path / "figures").glob("*.png")}
    shutil.rmtree(tmp_path / "figures")
    code, out, err = run_cli(["plot", str(tmp_path)])
    assert code == 0, err
    # the snapshot's figures from snapshots.npz, the gauges from history.h5's doubles (the table's 9
    # digits had moved them by a pixel) and the deposit's "no deposit yet" with its bound (a redraw
    # had said "below y = -inf m") are the run's to the byte
    for name in ("snapshot_0.02.png", "vectors_0.02.png", "contact_forces_0.02.png", "deposit.png", "gauges.png"):
        assert (tmp_path / "figures" / name).read_bytes() == drawn[name], name


def test_hopper_bad_input_is_one_clear_message():
    from .test_cli import run_cli
    # the hopper (its insertion region) outside the domain
    code, _, err = run_cli(["check", "--set", "domain.upper=[0.45, 0.35, 0.0]"])
    assert code == 0                      # check only validates keys; building the particles refuses it
    code, _, err = run_cli(["run", "--no-progress", "--set", "domain.upper=[0.45, 0.35, 0.0]"])
    assert code == 2 and "starts outside the domain" in err and "Traceback" not in err and "np.float64" not in err
    # fluid cells too small for the void fraction
    code, _, err = run_cli(["run", "--no-progress", "--set", "fluid.grid.cell_size=0.005"])
    assert code == 2 and "coarsen fluid.grid" in err
    # a drag law that does not exist
    code, _, err = run_cli(["check", "--set", "coupling.drag.type='stokes'"])
    assert code == 2 and "coupling.drag" in err


def test_beads_overlapping_the_door_leaves_are_refused():
    from dumpflow.case import load_case
    from dumpflow.case.build import check_particles
    from dumpflow.particles.particle_set import ParticleSet
    case = load_case("hopper")
    door = np.array(case.fixed_particles[0].positions())
    p = ParticleSet(np.vstack([door[3] + [0.002, 0.0, 0.0], door]), 0.0025, 2500.0,
                    mobile=np.r_[True, np.zeros(len(door), bool)])
    with pytest.raises(DumpflowError, match="overlaps fixed particle .*door-left"):
        check_particles(p, case)
