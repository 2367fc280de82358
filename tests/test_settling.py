"""The hopper pack settles at rest; no bead crosses a wall; overlaps stay small."""
import numpy as np

from dumpflow.case import build_model, load_case
from dumpflow.case.build import build_simulation


def test_hopper_pack_comes_to_rest_inside_the_hopper(tmp_path):
    case = load_case("hopper-dem", ["time.end=0.02"])
    model = build_model(case)
    sim = build_simulation(case, None, progress=False, model=model)
    info = sim.settle()
    p = model.particles
    mob = p.mobile
    assert info["at_rest"] and info["kinetic_energy_J"] < 1e-6 * info["peak_kinetic_energy_J"]
    x, y, r = p.pos[mob, 0], p.pos[mob, 1], p.radius[mob]
    # inside the hopper, above the gate, between the side walls
    assert np.all(y - r > 0.3 - 0.05 * 2 * r) and np.all(np.abs(x) + r < 0.1 + 0.05 * 2 * r)
    assert np.all(p.pos[mob, 2] == 0.0)                      # 2D: the plane z = 0
    assert info["max_overlap_rel"] < 0.06                    # a few percent of d
    assert p.lost.sum() == 0
    # the pack is in the hopper, not heaped: it fills 0.2 m at an areal fraction ~0.8
    height = np.percentile(y + r, 99) - 0.3
    assert 0.06 < height < 0.1


def test_settle_box_small_keeps_every_bead_in_the_box():
    case = load_case("settle-box", ["particles.count=400", "time.end=0.25",
                                    "particles.insertion.upper=[0.2, 0.05, 0.13]"])
    model = build_model(case)
    build_simulation(case, None, progress=False, model=model).run()
    p = model.particles
    assert p.lost.sum() == 0
    lo = p.pos - p.radius[:, None]
    hi = p.pos + p.radius[:, None]
    tol = 0.05 * 0.005
    assert lo.min() > -tol and hi[:, 0].max() < 0.2 + tol and hi[:, 2].max() < 0.13 + tol
