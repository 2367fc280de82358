"""The fluid cases through the command line: the user's contract
(summary.json, timeseries.csv with gauges and the dam-break front), --set on
the scenario, a run that diverges, and one clear message per bad input."""
import csv
import json

import numpy as np
import pytest

from dumpflow.cli import main

from .test_cli import run_cli


def read_series(path):
    rows = list(csv.DictReader(path.open()))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_fluid_cases_are_listed_and_checked(capsys):
    assert main(["cases"]) == 0
    names = {line.split()[0] for line in capsys.readouterr().out.splitlines()}
    assert {"still-water", "sloshing", "dam-break", "dam-break-obstacle"} <= names
    assert main(["check", "dam-break-obstacle"]) == 0
    out = capsys.readouterr().out
    assert "46 x 50 x 1 cells (2300, 32 solid)" in out and "+y open" in out


def test_dam_break_contract_and_overrides(tmp_path):
    out = tmp_path / "db"
    code, _, err = run_cli(["run", "dam-break", "--out", str(out), "--no-progress",
                            "--set", "fluid.grid.cell_size=0.01", "--set", "time.end=0.1",
                            "--set", "time.output_interval=0.02",
                            "--set", "dam_break.column_width=0.06",
                            "--set", 'gauges=[{name="G1", x=0.03}, {name="far", x=0.8}]'])
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    for k in ["case", "version", "dimension", "sim_time_s", "wall_time_s", "fluid_steps", "dem_steps",
              "n_particles", "n_particles_lost", "water_volume_rel_error", "column_width_m", "column_height_m",
              "gauges"]:
        assert k in s, k
    assert s["column_width_m"] == 0.06 and s["dem_steps"] == 0 and s["n_particles"] == 0
    assert s["fluid_steps"] > 0 and abs(s["water_volume_rel_error"]) < 1e-6
    assert set(s["gauges"]) == {"G1", "far", "x2a", "x4a"}
    assert s["gauges"]["far"]["max_level_m"] == 0.0            # the surge has not got there in 0.1 s
    ts = read_series(out / "timeseries.csv")
    assert list(ts)[0] == "t_s"
    for col in ("front_x_m", "column_height_m", "gauge_G1_m", "gauge_far_m", "water_volume_m3"):
        assert col in ts
    assert np.allclose(np.diff(ts["t_s"]), 0.02)
    assert ts["front_x_m"][0] == pytest.approx(0.06) and ts["front_x_m"][-1] > 0.1     # the surge moves out
    assert ts["column_height_m"][0] == pytest.approx(0.1143, abs=0.01)
    assert ts["column_height_m"][-1] < ts["column_height_m"][0]                           # the column falls
    assert "column_width = 0.06" in (out / "case.toml").read_text()
    import h5py
    with h5py.File(out / "history.h5") as h:                 # the same history, self-describing
        assert h["front_x_m"].attrs["units"] == "m" and h["time"].attrs["units"] == "s"
        assert np.allclose(h["front_x_m"][:], ts["front_x_m"], rtol=1e-8)
        assert json.loads(h.attrs["summary_json"])["column_width_m"] == 0.06
    import xarray as xr                                       # and it round-trips through xarray
    with xr.open_dataset(out / "history.h5", engine="h5netcdf") as d:
        assert d["time"].attrs["standard_name"] == "time" and np.allclose(d["time"], ts["t_s"])
        for col in ts:
            if col != "t_s":
                assert np.allclose(d[col], ts[col], rtol=1e-8, atol=0), col
        assert "Martin and Moyce" in d["front_x_m"].attrs["long_name"]
        assert d["gauge_G1_m"].attrs["long_name"] == "water level at gauge G1 (x = 0.03 m)"
        assert float(d["gauge_far_x_m"]) == 0.8 and d["gauge_far_x_m"].attrs["units"] == "m"
    code, _, err = run_cli(["check", str(out / "case.toml")])                          # resolved case re-reads
    assert code == 0, err


def test_a_run_that_blows_up_says_when_and_where(tmp_path):
    out = tmp_path / "boom"
    code, _, err = run_cli(["run", "dam-break-obstacle", "--out", str(out), "--no-progress",
                            "--set", "fluid.v_max=0.5", "--set", "time.output_interval=0.01"])
    assert code == 3
    assert "diverged at t =" in err and "m/s at (" in err and "fluid.v_max" in err
    assert "Traceback" not in err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "diverged" and "diverged" in s["message"]
    ts = read_series(out / "timeseries.csv")
    assert len(ts["t_s"]) >= 2 and ts["t_s"][-1] < 1.0            # what was written so far is kept


BAD = [
    (["--set", "fluid.grid.cell_size=0.2"], "at least 3 cells"),
    (["--set", "fluid.grid={cells=[2, 30, 1]}"], "at least 3 cells"),
    (["--set", "fluid.cfl=1.5"], "fluid.cfl"),
    (["--set", "fluid.vof_courant=0.8"], "fluid.vof_courant"),
    (["--set", "fluid.water=[{type=\"box\", lower=[0.5, 0, 0], upper=[0.6, 0.1, 0]}]"], "outside the fluid domain"),
    (["--set", "fluid.water=[{type=\"level\", level=0.35}]"], "outside the fluid domain"),
    (["--set", "fluid.properties.water_viscosity=-1e-3"], "fluid.properties.water_viscosity"),
    (["--set", "fluid.properties.air_density=0"], "fluid.properties.air_density"),
    (["--set", "fluid.pressure.type='amg'"], "fluid.pressure"),
    (["--set", "fluid.advection.type='central'"], "fluid.advection"),
    (["--set", "fluid.sides={\"+y\"=\"porous\"}"], "fluid.sides"),
    (["--set", "fluid.grid={cells=[30, 30, 1], cell_size=0.01}"], "one way"),
    (["--set", 'gauges=[{name="G", x=2.0}]'], "outside the domain"),
]


@pytest.mark.parametrize("args,expect", BAD, ids=[b[1] + str(i) for i, b in enumerate(BAD)])
def test_bad_fluid_input_is_one_clear_message(args, expect, tmp_path):
    code, _, err = run_cli(["check", "still-water", *args])
    assert code == 2, err
    assert expect in err and "Traceback" not in err
    assert len(err.strip().splitlines()) <= 3


def test_dam_break_column_that_does_not_fit(tmp_path):
    code, _, err = run_cli(["check", "dam-break", "--set", "dam_break.column_width=0.6", "--set",
                            "dam_break.tank_length=0.5"])
    assert code == 2 and "dam_break.column_width" in err and "outside the tank" in err


@pytest.mark.parametrize("name", ["still-water", "sloshing", "dam-break", "dam-break-obstacle"])
def test_every_fluid_case_runs_at_smoke_size(name, tmp_path):
    import dumpflow
    s = dumpflow.run(name, out=tmp_path, overrides=["time.end=0.02", "time.output_interval=0.01"])
    assert s["status"] == "completed" and s["fluid_steps"] > 0
    assert abs(s["water_volume_rel_error"]) < 1e-8
    assert (tmp_path / "timeseries.csv").exists() and (tmp_path / "case.toml").exists()


def test_plot_and_validate_refuse_what_they_cannot_use(tmp_path):
    code, _, err = run_cli(["plot", str(tmp_path / "nothing")])
    assert code == 2 and "is not a folder" in err
    code, _, err = run_cli(["plot", str(tmp_path)])
    assert code == 2 and "is not a dumpflow run" in err
    code, _, err = run_cli(["validate", "--cases", "no-such-case"])
    assert code == 2 and "unknown case" in err and "settling-sphere" in err


def test_the_animation_as_gif_when_asked(tmp_path):
    from PIL import Image
    code, _, err = run_cli(["run", "dam-break-obstacle", "--out", str(tmp_path), "--no-progress",
                            "--set", "time.end=0.06", "--set", "time.output_interval=0.02",
                            "--set", "output.animation_interval=0.02", "--set", 'output.animation_format="gif"'])
    assert code == 0, err
    assert not (tmp_path / "figures" / "animation.mp4").exists()
    with Image.open(tmp_path / "figures" / "animation.gif") as im:
        assert im.n_frames == 4 and im.size[0] > 400                   # t = 0, 0.02, 0.04, 0.06 s
    code, _, err = run_cli(["check", "dam-break-obstacle", "--set", 'output.animation_format="avi"'])
    assert code == 2 and "animation_format" in err and "Traceback" not in err
