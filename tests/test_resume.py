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
    assert (cut / "checkpoint.pkl").exists() and "Traceback" not in err
    code, _, err = run_cli(["resume", str(cut), "--no-progress"])
    assert code == 0, err
    assert (ref / "timeseries.csv").read_bytes() == (cut / "timeseries.csv").read_bytes()


def test_what_cannot_be_resumed_says_why(tmp_path):
    code, _, err = run_cli(["resume", str(tmp_path / "none")])
    assert code == 2 and "is not a folder" in err
    code, _, err = run_cli(["resume", str(tmp_path)])
    assert code == 2 and "no checkpoint.pkl" in err
    (tmp_path / "checkpoint.pkl").write_bytes(b"not a pickle")
    code, _, err = run_cli(["resume", str(tmp_path)])
    assert code == 2 and "cannot be read" in err and "Traceback" not in err
    run = tmp_path / "run"
    assert run_cli(["run", "dam-break-obstacle", "--out", str(run), *FAST, "--set", "time.end=0.02"])[0] == 0
    code, _, err = run_cli(["resume", str(run), "--set", "fluid.cfl=0.5"])
    assert code == 2 and "only time.* and output.*" in err
    code, _, err = run_cli(["resume", str(run), "--set", "time.end=0.01"])
    assert code == 2 and "before the checkpoint" in err
