"""Sweeps on Dask: the plan (members, names, ranges, refusals before any run), the run on a
local cluster and through an external scheduler, the tables against the members' own summaries,
restart, failures that do not stop the others, and Ctrl-C."""
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dumpflow.errors import DumpflowError
from dumpflow.sweeps import make_plan, parse_vary, read_sweep_file
from dumpflow.sweeps.plan import expand_values

from .test_cli import run_cli

QUICK = ["time.end=0.01", "settle.enabled=false", "output.checkpoint_interval=0"]


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


# -- the plan ------------------------------------------------------------------------------------

def test_vary_values_are_toml_and_commas_inside_lists_do_not_split():
    v = parse_vary(["particles.density=2400,2600.5", "dem.skin=[1, 2],[3, 4]", "coupling.drag.type=di-felice"])
    assert v == {"particles.density": [2400, 2600.5], "dem.skin": [[1, 2], [3, 4]],
                 "coupling.drag.type": ["di-felice"]}


def test_ranges_include_both_ends():
    assert expand_values("k", {"start": 0.1, "stop": 0.3, "num": 3}) == [0.1, 0.2, 0.3]
    assert expand_values("k", {"start": 1, "stop": 7, "step": 3}) == [1, 4, 7]
    assert expand_values("k", {"start": 0.0, "stop": 0.25, "step": 0.1}) == [0.0, 0.1, 0.2]


def test_product_and_zip_members_and_their_folder_names():
    p = make_plan("settle-slab", QUICK, {"particles.density": [2400, 2600], "particles.diameter": [0.004, 0.005]},
                  seeds=2)
    assert len(p.members) == 8
    assert p.members[0].name == "density-2400__diameter-0.004__seed-1"
    assert p.members[0].overrides() == ["particles.density=2400", "particles.diameter=0.004",
                                        "particles.insertion.seed=1"]
    z = make_plan("settle-slab", QUICK, {"particles.density": [2400, 2600], "particles.diameter": [0.004, 0.005]},
                  seeds=None, combine="zip")
    assert [m.name for m in z.members] == ["density-2400__diameter-0.004", "density-2600__diameter-0.005"]
    # two keys that end alike are named in full
    g = make_plan("hopper", [], {"gauges.0.x": [0.0], "gauges.1.x": [-0.1]}, None)
    assert g.members[0].name == "gauges.0.x-0__gauges.1.x--0.1"


def test_every_member_is_checked_before_any_runs(tmp_path):
    for vary, seeds, words in (
            ({"particles.densty": [2400]}, None, "particles.densty: unknown key"),
            ({"particles.density": [2400, "heavy"]}, None, "member density-heavy"),
            ({"particles.density": []}, None, "empty"),
            ({}, 0, "at least 1"),
            ({"particles.density": [1, 2], "particles.diameter": [0.004]}, None, None)):
        if words is None:            # zip of unequal lengths
            with pytest.raises(DumpflowError, match="as many values"):
                make_plan("settle-slab", [], vary, seeds, combine="zip")
            continue
        with pytest.raises(DumpflowError, match=words):
            make_plan("settle-slab", [], vary, seeds)
    with pytest.raises(DumpflowError, match="has no particles"):
        make_plan("sloshing", [], {}, 2)


def test_sweep_file_with_a_relative_case_and_a_range(tmp_path):
    (tmp_path / "my.toml").write_text((Path(__file__).parents[1] / "src/dumpflow/cases/settle_slab.toml").read_text())
    f = tmp_path / "s.toml"
    f.write_text('case = "my.toml"\nseeds = 2\nset = ["time.end=0.01"]\n'
                 '[vary]\n"particles.density" = { start = 2400, stop = 2600, num = 3 }\n')
    spec = read_sweep_file(f)
    assert spec["case"] == str(tmp_path / "my.toml") and spec["vary"]["particles.density"] == [2400, 2500, 2600]
    f.write_text('case = "hopper"\nsead = 2\n')
    with pytest.raises(DumpflowError, match="unknown key"):
        read_sweep_file(f)


def test_mistakes_on_the_command_line_are_one_message_and_nothing_is_run(tmp_path):
    out = tmp_path / "s"
    for args, words in (
            (["settle-slab", "--vary", "particles.density="], "no values"),
            (["settle-slab", "--vary", "particles.nope=1,2"], "unknown key"),
            (["settle-slab", "--vary", "particles.density=2400,abc"], "member density-abc"),
            (["settle-slab"], "something to vary"),
            (["settle-slab", "--seeds", "2", "--scheduler", "tcp://127.0.0.1:9", "--scheduler-timeout", "1"],
             "cannot reach it in 1 s")):
        code, _, err = run_cli(["sweep", *args, "--out", str(out), "--no-progress"])
        assert code == 2 and words in err and "Traceback" not in err, (args, err)
        assert not out.exists(), args


# -- running -------------------------------------------------------------------------------------

def test_a_sweep_on_the_local_cluster_writes_one_table_that_agrees_with_its_members(tmp_path):
    out = tmp_path / "s"
    args = ["sweep", "settle-slab", "--vary", "particles.density=2400,2600", "--seeds", "2", "--workers", "2",
            "--out", str(out), "--no-progress", "--plot", "kinetic_energy_J"] + sum([["--set", q] for q in QUICK], [])
    code, so, err = run_cli(args)
    assert code == 0, err
    members = rows(out / "members.csv")
    assert [m["member"] for m in members] == ["density-2400__seed-1", "density-2400__seed-2",
                                              "density-2600__seed-1", "density-2600__seed-2"]
    assert {m["status"] for m in members} == {"completed"}
    import xarray as xr
    ds = xr.open_dataset(out / "results.nc", engine="h5netcdf")
    st = xr.open_dataset(out / "statistics.nc", engine="h5netcdf")
    assert ds["kinetic_energy_J"].dims == ("density", "seed") and list(ds["density"].values) == [2400, 2600]
    for d in (2400, 2600):
        ke = [json.loads((out / f"density-{d}__seed-{s}" / "summary.json").read_text())["kinetic_energy_J"]
              for s in (1, 2)]
        got = ds["kinetic_energy_J"].sel(density=d).values
        assert np.allclose(got, ke, rtol=1e-12)
        assert st["kinetic_energy_J"].sel(density=d, statistic="mean") == pytest.approx(np.mean(ke))
        assert st["kinetic_energy_J"].sel(density=d, statistic="std") == pytest.approx(np.std(ke, ddof=1))
        assert st["kinetic_energy_J"].sel(density=d, statistic="count") == 2
    # the beads fall freely for 0.01 s (same insertion per seed): the speed does not depend on the
    # density, the kinetic energy scales with the mass, so the ratio of the means is the density ratio
    ratio = float(st["kinetic_energy_J"].sel(density=2600, statistic="mean")
                  / st["kinetic_energy_J"].sel(density=2400, statistic="mean"))
    assert ratio == pytest.approx(2600 / 2400, rel=0.02)
    assert ds["kinetic_energy_J"].attrs["units"] == "J"
    table = rows(out / "results.csv")
    assert len(table) == 4 and float(table[0]["kinetic_energy_J"]) == pytest.approx(float(ds["kinetic_energy_J"][0, 0]))
    assert (out / "figures" / "kinetic_energy_J-vs-density.png").stat().st_size > 5000
    assert (out / "sweep.toml").exists() and "4 of 4 members completed" in so

    # the same command again: nothing run again; another sweep in the folder is refused
    stamp = (out / "density-2400__seed-1" / "summary.json").stat().st_mtime_ns
    code, so, err = run_cli(args)
    assert code == 0 and "(4 from before)" in so, err
    assert (out / "density-2400__seed-1" / "summary.json").stat().st_mtime_ns == stamp
    code, _, err = run_cli([a if a != "particles.density=2400,2600" else "particles.density=2400,2700" for a in args])
    assert code == 2 and "holds another sweep" in err


def test_a_failed_member_is_reported_and_the_others_finish(tmp_path):
    import dumpflow
    out = tmp_path / "s"
    out.mkdir()
    (out / "density-2600").write_text("a file where the member's folder should be")
    ds = dumpflow.sweep("settle-slab", vary={"particles.density": [2400, 2600]}, out=out, overrides=QUICK,
                        workers=1)
    assert list(ds["status"].values) == ["completed", "failed"]
    assert np.isfinite(ds["kinetic_energy_J"].values[0]) and np.isnan(ds["kinetic_energy_J"].values[1])
    failed = [m for m in rows(out / "members.csv") if m["status"] == "failed"]
    assert failed[0]["member"] == "density-2600" and "cannot write its folder" in failed[0]["message"]


def test_zip_gives_one_member_dimension_with_the_values_as_coordinates(tmp_path):
    import dumpflow
    ds = dumpflow.sweep("settle-slab", vary={"particles.density": [2400, 2600], "particles.diameter": [0.004, 0.005]},
                        combine="zip", out=tmp_path / "z", overrides=QUICK, workers=1)
    assert ds["n_particles"].dims == ("member",) and list(ds["diameter"].values) == [0.004, 0.005]


@pytest.fixture
def dask_cluster(tmp_path):
    """A scheduler and one worker as processes on 127.0.0.1, as a user starts them on a cluster."""
    sched_file = tmp_path / "scheduler.json"
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, start_new_session=True)]
    try:
        for _ in range(300):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads",
                                       "1", "--nworkers", "1", "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                                      start_new_session=True))
        from distributed import Client
        with Client(address, timeout=30) as c:
            c.wait_for_workers(1, timeout=60)
        yield address
    finally:
        # each process with its children (the worker's nanny starts the worker): killed, not asked
        # to close, which took ~8 s of the suite (the nanny's and the scheduler's graceful close)
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for p in procs:
            p.wait(timeout=20)


def test_a_sweep_through_an_external_scheduler(tmp_path, dask_cluster):
    out = tmp_path / "s"
    code, so, err = run_cli(["sweep", "settle-slab", "--vary", "particles.density=2400,2600", "--out", str(out),
                             "--scheduler", dask_cluster, "--no-progress"] + sum([["--set", q] for q in QUICK], []))
    assert code == 0, err
    assert f"scheduler {dask_cluster} (1 workers, 1 threads)" in so
    assert {m["status"] for m in rows(out / "members.csv")} == {"completed"}
    assert json.loads((out / "density-2600" / "summary.json").read_text())["n_particles"] == 660


def test_ctrl_c_keeps_the_finished_members_and_the_same_command_continues(tmp_path):
    out = tmp_path / "s"
    cmd = [sys.executable, "-m", "dumpflow", "sweep", "settle-slab", "--seeds", "3", "--workers", "1",
           "--out", str(out), "--set", "time.end=0.1", "--set", "settle.enabled=false"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        for _ in range(1200):
            done = [m for m in rows(out / "members.csv") if m["status"] == "completed"] \
                if (out / "members.csv").exists() else []
            if done or p.poll() is not None:
                break
            time.sleep(0.1)
        assert done and p.poll() is None, p.communicate()
        os.killpg(p.pid, signal.SIGINT)                  # Ctrl-C reaches the whole process group
        _, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 130 and "interrupted" in err and "Traceback" not in err, err
    kept = [m["member"] for m in rows(out / "members.csv") if m["status"] == "completed"]
    assert kept and len(kept) < 3
    for name in kept:
        assert json.loads((out / name / "summary.json").read_text())["status"] == "completed"
    code, so, err = run_cli(["sweep", "settle-slab", "--seeds", "3", "--workers", "2", "--out", str(out), "--no-progress",
                             "--set", "time.end=0.1", "--set", "settle.enabled=false"])
    # a member that was running may still have finished while the cluster closed: at least the kept
    import re
    assert code == 0, err
    assert int(re.search(r"\((\d+) from before\)", so).group(1)) >= len(kept)
    assert {m["status"] for m in rows(out / "members.csv")} == {"completed"}
