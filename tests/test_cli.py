"""The command line: outputs of the user's contract, and one clear message
(no traceback, non-zero exit) for each bad input."""
import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from dumpflow.cli import main


def run_process(args, cwd=None):
    """``python -m dumpflow ARGS`` in a process of its own: (exit status, stdout, stderr).  For what
    only a process shows: its exit (``cli.console``), a fresh interpreter, its own signals."""
    r = subprocess.run([sys.executable, "-m", "dumpflow", *args], capture_output=True, text=True, cwd=cwd,
                       timeout=600)
    return r.returncode, r.stdout, r.stderr


def run_cli(args, cwd=None):
    """The command ``dumpflow ARGS`` run by ``cli.main`` in this process: (exit status, stdout,
    stderr), as ``run_process`` gives them.  A process of its own costs ~1-2 s of start-up (its
    imports and loading the kernels), ~100 times in the suite; here the kernels are loaded once per
    test worker.  An exception that would have been a traceback on stderr is raised in the test."""
    import contextlib
    import io
    import os
    from dumpflow._numba import request_threads
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(args))
            except SystemExit as e:                   # argparse's refusals (status 2, its message on stderr)
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    finally:
        os.chdir(here)
        request_threads(None)                     # --threads N holds for the process: not for the next test
    return code, out.getvalue(), err.getvalue()


def test_cases_and_check(capsys):
    assert main(["cases"]) == 0
    out = capsys.readouterr().out
    assert {"hopper-dem", "settle-box", "settle-slab"} <= {line.split()[0] for line in out.splitlines()}
    assert main(["check", "settle-box"]) == 0
    out = capsys.readouterr().out
    assert "DEM time step" in out and "tangential" in out and "count = 6100" in out


def test_run_writes_the_contract(tmp_path):
    """The command in a process of its own, as a user runs it (its exit skips the interpreter's
    teardown: ``cli.console``): every file of the contract complete."""
    out = tmp_path / "slab"
    code, _, err = run_process(["run", "settle-slab", "--out", str(out), "--set", "time.end=0.05",
                            "--set", "time.output_interval=0.01", "--no-progress"])
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    for k in ["case", "version", "dimension", "sim_time_s", "wall_time_s", "fluid_steps", "dem_steps",
              "n_particles", "n_particles_lost", "water_volume_rel_error", "bed_height_m", "solid_fraction",
              "particle_steps_per_s", "kinetic_energy_J"]:
        assert k in s
    assert s["case"] == "settle-slab" and s["n_particles"] == 660 and s["dem_steps"] == 5000
    assert s["sim_time_s"] == pytest.approx(0.05)
    rows = list(csv.reader((out / "timeseries.csv").open()))
    assert rows[0][0] == "t_s" and len(rows) == 7
    t = np.array([float(r[0]) for r in rows[1:]])
    assert np.allclose(np.diff(t), 0.01)
    assert "count = 660" in (out / "case.toml").read_text()
    # the resolved case runs again as a case file
    code, _, err = run_cli(["check", str(out / "case.toml")])
    assert code == 0, err


BAD = [
    (["--set", "particles.diameter=0"], "particles.diameter"),
    (["--set", "particles.diameter=-0.005"], "particles.diameter"),
    (["--set", "particles.density=-2500"], "particles.density"),
    (["--set", "particles.density=0"], "particles.density"),
    (["--set", "dem.contact.type='nonsense'"], "dem.contact"),
    (["--set", "dem.dt=1e-3"], "dem.dt"),
    (["--set", "particles.count=100000"], "particles.count"),
    (["--set", "particles.insertion.lower=[-0.01, 0.0, 0.0]"], "wall"),
    (["--set", "particles.insertion.upper=[0.003, 0.3, 0.0055]"], "narrower"),
    (["--set", "dem.contact.k_n=-1"], "dem.contact.k_n"),
    (["--set", "partikles.count=5"], "partikles"),
    (["--set", "time.end=zero"], "time.end"),
    (["--set", "nokey"], "key=value"),
]


@pytest.mark.parametrize("args,needle", BAD, ids=[b[1] + str(i) for i, b in enumerate(BAD)])
def test_bad_input_gives_one_clear_message(args, needle, tmp_path):
    code, out, err = run_cli(["run", "settle-slab", "--out", str(tmp_path / "o"), "--no-progress", *args])
    assert code == 2
    assert "Traceback" not in err and needle in err


def test_missing_and_malformed_case_files(tmp_path):
    code, _, err = run_process(["run", str(tmp_path / "nope.toml")])        # the exit status of the process
    assert code == 2 and "does not exist" in err and "Traceback" not in err
    bad = tmp_path / "bad.toml"
    bad.write_text("[domain\nlower = 1")
    code, _, err = run_cli(["check", str(bad)])
    assert code == 2 and "not valid TOML" in err and "Traceback" not in err
    code, _, err = run_cli(["run", "no-such-case"])
    assert code == 2 and "unknown case" in err


def test_particle_overlapping_a_wall_is_refused():
    from dumpflow.case import load_case
    from dumpflow.case.build import check_particles
    from dumpflow.errors import DumpflowError
    from dumpflow.particles import ParticleSet
    case = load_case("settle-slab")
    p = ParticleSet(np.array([[0.001, 0.1, 0.00275]]), 0.0025, 2500.0)
    with pytest.raises(DumpflowError, match="overlaps wall"):
        check_particles(p, case)


def test_threading_layer_is_not_tbb():
    import numba
    from dumpflow.case import build_model, load_case
    m = build_model(load_case("settle-slab", ["particles.count=20"]))
    m.step(1)
    assert numba.threading_layer() in ("omp", "workqueue")


def test_a_bad_run_into_a_run_folder_loses_nothing(tmp_path):
    """A rejected case (or override) leaves what an earlier run wrote untouched."""
    out = tmp_path / "run"
    code, _, err = run_cli(["run", "dam-break-obstacle", "--out", str(out), "--no-progress", "--set", "time.end=0.02"])
    assert code == 0, err
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    for bad in (["--set", "fluid.cfl=7"], ["--set", "time.end=-1"], ["--set", "fluid.grid.cell_size=1.0"]):
        code, _, err = run_cli(["run", "dam-break-obstacle", "--out", str(out), "--no-progress", *bad])
        assert code == 2 and "Traceback" not in err
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    assert after == before
