"""Checkpoints and resume: a resumed run is bitwise the run that was never
stopped; Ctrl-C (SIGINT) or SIGTERM stops at the next output time with a
checkpoint and a valid summary; what cannot be resumed says why."""
import json
import signal
import subprocess
import sys
import time

import pytest

from .test_cli import run_cli

FAST = ["--no-progress", "--set", "time.output_interval=0.01"]


def test_resumed_run_is_bitwise_the_uninterrupted_one(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert run_cli(["run", "dam-break-obstacle", "--out", str(a), *FAST, "--set", "time.end=0.08"])[0] == 0
    assert run_cli(["run", "dam-break-obstacle", "--out", str(b), *FAST, "--set", "time.end=0.04"])[0] == 0
    code, _, err = run_cli(["resume", str(b), "--set", "time.end=0.08", "--no-progress"])
    assert code == 0, err
    assert (a / "timeseries.csv").read_bytes() == (b / "timeseries.csv").read_bytes()
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert sa["fluid_steps"] == sb["fluid_steps"] and sa["water_volume_rel_error"] == sb["water_volume_rel_error"]
    assert "end = 0.08" in (b / "case.toml").read_text()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_leaves_a_checkpoint_that_resumes_bitwise(tmp_path, sig):
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    args = ["dam-break-obstacle", *FAST, "--set", "time.end=0.6"]
    assert run_cli(["run", *args, "--out", str(ref)])[0] == 0
    p = subprocess.Popen([sys.executable, "-m", "dumpflow", "run", *args, "--out", str(cut)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not (cut / "timeseries.csv").exists() and time.time() < deadline:   # running, past start-up
        time.sleep(0.05)
    p.send_signal(sig)
    _, err = p.communicate(timeout=120)
    s = json.loads((cut / "summary.json").read_text())
    if p.returncode == 0:                     # finished before the signal landed: nothing to test
        pytest.skip("the run ended before the signal")
    assert p.returncode == 130, err
    assert s["status"] == "interrupted" and s["sim_time_s"] < 0.6
    assert (cut / "checkpoint.npz").exists() and "Traceback" not in err
    code, _, err = run_cli(["resume", str(cut), "--no-progress"])
    assert code == 0, err
    assert (ref / "timeseries.csv").read_bytes() == (cut / "timeseries.csv").read_bytes()


def test_what_cannot_be_resumed_says_why(tmp_path):
    code, _, err = run_cli(["resume", str(tmp_path / "none")])
    assert code == 2 and "is not a folder" in err
    code, _, err = run_cli(["resume", str(tmp_path)])
    assert code == 2 and "no case.toml" in err
    run = tmp_path / "run"
    assert run_cli(["run", "dam-break-obstacle", "--out", str(run), *FAST, "--set", "time.end=0.02"])[0] == 0
    good = (run / "checkpoint.npz").read_bytes()
    (run / "checkpoint.npz").write_bytes(b"not a checkpoint")
    code, _, err = run_cli(["resume", str(run)])
    assert code == 2 and "cannot be read" in err and "Traceback" not in err
    (run / "checkpoint.npz").write_bytes(good)
    code, _, err = run_cli(["resume", str(run), "--set", "fluid.cfl=0.5"])
    assert code == 2 and "only time.* and output.*" in err
    code, _, err = run_cli(["resume", str(run), "--set", "time.end=0.01"])
    assert code == 2 and "before the checkpoint" in err


def test_a_checkpoint_loads_no_code_and_must_belong_to_its_folder(tmp_path):
    """Issue 13: resume ran the pickle it found; now the checkpoint is arrays and a manifest.
    A pickle (the old format, or a crafted one) is refused without being loaded; a checkpoint
    with flipped bytes, or one of another case copied in, is refused with the reason; a copied
    folder resumes into itself, not into the folder it was copied from."""
    import os
    import shutil
    import zipfile
    import numpy as np
    run, other = tmp_path / "run", tmp_path / "other"
    assert run_cli(["run", "dam-break-obstacle", "--out", str(run), *FAST, "--set", "time.end=0.02",
                    "--set", "output.paraview_interval=0.01"])[0] == 0
    assert run_cli(["run", "still-water", "--out", str(other), *FAST, "--set", "time.end=0.02"])[0] == 0
    with zipfile.ZipFile(run / "checkpoint.npz") as z:              # no pickled member anywhere
        for name in z.namelist():
            assert z.read(name)[:6] == b"\x93NUMPY"
            with z.open(name) as f:
                np.lib.format.read_magic(f)
                assert np.lib.format.read_array_header_1_0(f)[2] != np.dtype(object)
    good = (run / "checkpoint.npz").read_bytes()
    # a crafted pickle under the old name: refused, never unpickled (it would write 'pwned')
    (run / "checkpoint.npz").unlink()
    import pickle

    class Payload:
        def __reduce__(self):
            return (os.system, (f"touch {tmp_path / 'pwned'}",))
    (run / "checkpoint.pkl").write_bytes(pickle.dumps(Payload()))
    code, _, err = run_cli(["resume", str(run)])
    assert code == 2 and "old pickle checkpoint" in err and not (tmp_path / "pwned").exists()
    (run / "checkpoint.pkl").unlink()
    # flipped bytes inside an array
    bad = bytearray(good)
    bad[len(bad) // 2:len(bad) // 2 + 20] = bytes(b ^ 0xFF for b in bad[len(bad) // 2:len(bad) // 2 + 20])
    (run / "checkpoint.npz").write_bytes(bytes(bad))
    code, _, err = run_cli(["resume", str(run)])
    assert code == 2 and ("damaged" in err or "cannot be read" in err) and "Traceback" not in err
    # another case's checkpoint copied in
    shutil.copy(other / "checkpoint.npz", run / "checkpoint.npz")
    code, _, err = run_cli(["resume", str(run)])
    assert code == 2 and "another case" in err
    # a copied folder resumes into itself
    (run / "checkpoint.npz").write_bytes(good)
    copy = tmp_path / "copy"
    shutil.copytree(run, copy)
    before = sorted(p.name for p in (run / "paraview").iterdir())
    code, _, err = run_cli(["resume", str(copy), "--no-progress", "--set", "time.end=0.04"])
    assert code == 0, err
    assert sorted(p.name for p in (run / "paraview").iterdir()) == before
    assert len(list((copy / "paraview").glob("fields_*.vtr"))) > len([b for b in before if b.startswith("fields_")])


def test_the_exponential_dashpot_resumes_bitwise(tmp_path):
    """Its damping rates of the last step are state: a settling bed stopped and resumed continues
    exactly as the uninterrupted run (the stopped run's last row, at its last step 0.09997 s, is
    its own: the rows after it and the final particles are compared)."""
    a, b = tmp_path / "a", tmp_path / "b"
    args = ["settle-slab", *FAST, "--set", "dem.dashpot=exponential", "--set", "dem.dt=auto",
            "--set", "output.paraview_interval=0", "--set", "output.figures=false"]
    assert run_cli(["run", *args, "--out", str(a), "--set", "time.end=0.2"])[0] == 0
    assert run_cli(["run", *args, "--out", str(b), "--set", "time.end=0.1"])[0] == 0
    code, _, err = run_cli(["resume", str(b), "--set", "time.end=0.2", "--no-progress"])
    assert code == 0, err
    after = [[ln for ln in (d / "timeseries.csv").read_text().splitlines()[1:] if float(ln.split(",")[0]) > 0.1]
             for d in (a, b)]
    assert after[0] == after[1] and len(after[0]) >= 9
    assert (a / "particles_final.csv").read_bytes() == (b / "particles_final.csv").read_bytes()


@pytest.mark.parametrize("case, stop, figures", [("hopper", 0.12, True), ("hopper-opening", 0.06, False),
                                                ("barge", 0.12, False)])
def test_coupled_hopper_resumes_bitwise_from_the_array_checkpoint(tmp_path, case, stop, figures):
    """The coupled model rebuilt from case.toml with the checkpoint's state poured in (beads,
    neighbour lists and contact history, the drag's frozen fluid, the fluid's fields, the
    pressure's first guess, markers, the moving door leaves half open and the state their
    neighbour-list rebuilds refer to) continues exactly as the uninterrupted run.  The hopper
    draws its figures and animation as a user's run does (a resume continues them); the other
    two do not (~2.3 s of the figure process's CPU each, which their comparison does not read)."""
    a, b = tmp_path / "a", tmp_path / "b"
    args = [case, "--no-progress", "--set", "settle.max_time=0.2", "--set", "output.markers=200",
            "--set", "time.output_interval=0.01",      # the stop on the schedule (the barge writes every 0.1 s)
            "--set", f"output.figures={str(figures).lower()}"]
    assert run_cli(["run", *args, "--out", str(a), "--set", "time.end=0.24"])[0] == 0
    assert run_cli(["run", *args, "--out", str(b), "--set", f"time.end={stop}"])[0] == 0
    code, _, err = run_cli(["resume", str(b), "--set", "time.end=0.24", "--no-progress"])
    assert code == 0, err
    assert (a / "timeseries.csv").read_bytes() == (b / "timeseries.csv").read_bytes()
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    assert sa["deposit"] == sb["deposit"] and sa["dem_steps"] == sb["dem_steps"]


def test_output_files_respect_the_umask(tmp_path):
    import os
    import subprocess
    import sys
    r = subprocess.run(f"umask 027 && {sys.executable} -m dumpflow run settle-slab --out {tmp_path / 'r'} "
                       f"--no-progress --set time.end=0.01", shell=True, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for name in ("summary.json", "timeseries.csv", "case.toml", "checkpoint.npz", "history.h5"):
        assert os.stat(tmp_path / "r" / name).st_mode & 0o777 == 0o640, name


def test_restored_arrays_keep_the_types_the_kernels_were_compiled_for():
    """A read-only array as built (the particles' radii) comes back read-only: to Numba it is a
    type of its own, and a writable copy made every kernel compile again on a resume (~40 s)."""
    import numpy as np

    from dumpflow.case import load_case
    from dumpflow.case.build import build_simulation
    from dumpflow.output.checkpoint import restore, state_tree

    sim = build_simulation(load_case("hopper-dem", ["particles.count=50"]), None, progress=False)
    p = sim.dem.particles
    assert not p.radius.flags.writeable and p.pos.flags.writeable
    arrays = {}
    tree = state_tree(p, arrays, "p")
    radius = p.radius
    restore(p, tree, arrays)
    assert p.radius is not radius and np.array_equal(p.radius, radius)
    assert not p.radius.flags.writeable and p.pos.flags.writeable and p.pos.flags.c_contiguous


def test_rows_of_numbers_keep_their_tree_and_numpy_scalars_become_numbers():
    """A list of plain numbers is taken as it is (``checkpoint._tree``'s short path): the tree is
    the one item-by-item recursion gives, a NumPy scalar in a row still becomes a Python number
    (JSON), and a row that holds an array still names it."""
    import json

    import numpy as np

    from dumpflow.output import checkpoint

    rows = [[0.0, 1, True, "a", None], [0.5, np.float64(0.25)], [np.int64(3)], (1.5, 2), [np.zeros(2)]]

    def tree_of(state):
        arrays = {}
        return checkpoint.state_tree(state, arrays), arrays

    short, short_arrays = tree_of({"rows": rows})
    plain, checkpoint._PLAIN = checkpoint._PLAIN, ()
    try:
        long, long_arrays = tree_of({"rows": rows})
    finally:
        checkpoint._PLAIN = plain
    assert json.dumps(short) == json.dumps(long)
    assert list(short_arrays) == list(long_arrays) == ["s.rows[4][0]"]
    rows_tree = short["$d"]["rows"]["$l"]
    assert [type(v) for v in rows_tree[1]["$l"] + rows_tree[2]["$l"]] == [float, float, int]
    assert short["$d"]["rows"]["$l"][0] == {"$l": [0.0, 1, True, "a", None]}
