"""The outputs dredging engineers use (diagnostics.dump): against constructed clouds and mounds
whose numbers are known, and in a coupled run (the fractions add up, the cloud is where the
beads are)."""
import csv
import json

import numpy as np
import pytest

from dumpflow.diagnostics.dump import bottom_surge_radius, classify, cloud_numbers, mound

from .test_cli import run_cli


def test_a_cloud_of_known_centroid_radius_and_speed():
    rng = np.random.default_rng(0)
    n = 4000
    pos = np.c_[rng.normal(0.1, 0.02, n), rng.normal(0.05, 0.01, n), rng.normal(0.0, 0.02, n)]
    vel = np.c_[np.zeros(n), np.full(n, -0.3), np.zeros(n)]
    vel[:1000, 1] = -0.01                                   # a quarter at rest on the bed
    touching = np.zeros(n, bool)
    touching[:1000] = True                                  # the ones at rest lie on the bed
    air, dep, sus = classify(pos, vel, touching, surface_y=0.2)
    assert not air.any() and dep.sum() == 1000 and sus.sum() == 3000
    assert classify(pos, vel, np.zeros(n, bool), 0.2)[1].sum() == 0      # at rest but touching nothing: released
    depth, radius, speed = cloud_numbers(pos, vel, sus, 0.2, dimension=3)
    assert depth == pytest.approx(0.15, abs=0.001) and speed == pytest.approx(0.3)
    assert radius == pytest.approx(0.02 * np.sqrt(2), rel=0.03)         # RMS of |(x, z)|, sigma 0.02 each
    assert cloud_numbers(pos, vel, sus, 0.2, dimension=2)[1] == pytest.approx(0.02, rel=0.03)
    assert classify(pos + [0, 1, 0], vel, touching, 0.2)[0].all()       # above the water: in the air


def test_a_mound_of_known_height_footprint_slope_and_volume():
    """Beads stacked in columns of a triangular heap 0.05 m high on a 0.3 m footprint (flanks of
    atan(0.05 / 0.15) = 18.4 deg), one bead per 5 mm bin and level, 2D slab 0.01 m deep."""
    d, H, W, depth = 0.005, 0.05, 0.3, 0.01
    xs = np.arange(-W / 2 + d / 2, W / 2, d)
    cols = [(x, np.arange(d / 2, H * (1 - abs(x) / (W / 2)), d)) for x in xs]
    pos = np.array([[x, y, 0.0] for x, ys in cols for y in ys])
    r = np.full(len(pos), d / 2)
    m, profile = mound(pos, r, np.ones(len(pos), bool), 0.0, d, d, (-0.45, 0.45), slab_depth=depth)
    assert m["height_m"] == pytest.approx(H, abs=d)
    assert m["footprint_m"] == pytest.approx(W, abs=3 * d)
    assert m["mean_flank_slope_deg"] == pytest.approx(np.degrees(np.arctan(H / (W / 2))), abs=2.0)
    assert m["max_slope_deg"] == pytest.approx(np.degrees(np.arctan(H / (W / 2))), abs=6.0)
    assert m["bulk_volume_m3_per_m"] == pytest.approx(0.5 * H * W, rel=0.1)
    solid = len(pos) * np.pi / 6 * d ** 3 / depth
    assert m["solid_volume_m3_per_m"] == pytest.approx(solid) and m["porosity"] == pytest.approx(
        1 - solid / m["bulk_volume_m3_per_m"])
    assert mound(pos, r, np.zeros(len(pos), bool), 0.0, d, d, (-0.45, 0.45)) is None


def test_the_hopper_reports_the_cloud_the_surge_and_the_mound(tmp_path):
    code, _, err = run_cli(["run", "hopper", "--out", str(tmp_path), "--no-progress", "--set", "time.end=0.5",
                            "--set", "settle.max_time=0.3", "--set", "output.markers=0",
                            "--set", "output.figures=false"])
    assert code == 0, err
    rows = list(csv.DictReader(open(tmp_path / "timeseries.csv")))
    for r in rows:
        total = sum(float(r[k]) for k in ("fraction_in_air", "fraction_deposited", "fraction_suspended"))
        assert total == pytest.approx(1.0)
    assert float(rows[0]["fraction_in_air"]) == 1.0               # at release every bead is in the hopper
    last = rows[-1]
    assert float(last["fraction_suspended"]) > 0.3                  # at 0.5 s a third has settled, the rest is still sinking
    assert 0.0 < float(last["cloud_centroid_depth_m"]) < 0.17       # between the surface and the floor
    assert float(last["cloud_descent_speed_m_s"]) > 0.05            # sinking
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["cloud"]["descent_speed_max_m_s"] > 1.0               # the beads enter the water at ~1.6 m/s
    prof = np.loadtxt(tmp_path / "deposit_profile.csv", delimiter=",", skiprows=1)   # the mound's profile file
    bin_width = prof[1, 0] - prof[0, 0]
    assert prof[:, 1].sum() * bin_width == pytest.approx(s["mound"]["bulk_volume_m3_per_m"])
    assert prof[:, 1].max() == pytest.approx(s["mound"]["height_m"])


def test_no_surge_in_still_water():
    from dumpflow.case import load_case
    from dumpflow.case.build import build_fluid
    f = build_fluid(load_case("still-water"))
    assert bottom_surge_radius(f, 0.0) == 0.0


def test_a_3d_block_in_simple_cubic_packing_has_its_porosity():
    """A 0.1 x 0.02 x 0.05 m block of beads on a cubic lattice of one diameter: bulk volume the
    block's (to a bin), porosity 1 - pi/6 = 0.476."""
    d = 0.005
    g = np.arange(d / 2, 0.1, d), np.arange(d / 2, 0.02, d), np.arange(d / 2, 0.05, d)
    pos = np.array([[x - 0.05, y, z] for x in g[0] for y in g[1] for z in g[2]])
    r = np.full(len(pos), d / 2)
    m, _ = mound(pos, r, np.ones(len(pos), bool), 0.0, d, d, (-0.45, 0.45))
    assert m["bulk_volume_m3"] == pytest.approx(0.1 * 0.02 * 0.05, rel=1e-6)
    assert m["porosity"] == pytest.approx(1 - np.pi / 6, rel=1e-6)
    assert m["height_m"] == pytest.approx(0.02) and m["footprint_m"] == pytest.approx(0.1)


def test_the_3d_map_file_and_the_figures(tmp_path):
    import xarray as xr
    from dumpflow.plotting.dump import draw_cloud, draw_mound
    from dumpflow.simulation.writers import DumpWriter
    d = 0.005
    g = np.arange(d / 2, 0.1, d), np.arange(d / 2, 0.02, d), np.arange(d / 2, 0.05, d)
    pos = np.array([[x - 0.05, y, z] for x in g[0] for y in g[1] for z in g[2]])
    m, profile = mound(pos, np.full(len(pos), d / 2), np.ones(len(pos), bool), 0.0, d, d, (-0.45, 0.45))
    DumpWriter._write_map(tmp_path / "deposit_map.nc", profile, "block")
    ds = xr.open_dataset(tmp_path / "deposit_map.nc", engine="h5netcdf")
    assert ds["thickness"].dims == ("x", "z") and ds["thickness"].attrs["units"] == "m"
    assert float(ds["thickness"].sum()) * d * d == pytest.approx(m["bulk_volume_m3"])
    t = np.linspace(0, 1, 11)
    table = {"t_s": t, "cloud_centroid_depth_m": t, "cloud_radius_m": t / 2, "cloud_descent_speed_m_s": 1 - t,
             "bottom_surge_radius_m": t, "fraction_in_air": 1 - t, "fraction_suspended": t / 2,
             "fraction_deposited": t / 2}
    for path in (draw_cloud(tmp_path / "cloud.png", "x", table), draw_mound(tmp_path / "mound.png", "x", profile, m)):
        assert path.stat().st_size > 10_000
