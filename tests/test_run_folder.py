"""A run folder is a unit (issue 13): nothing is touched before the case is accepted, a folder
holding a run is refused unless --force, one writer at a time, a failed run says why and leaves
no temporary file, a second signal keeps the last checkpoint, and the case's name cannot
choose a path."""
import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .test_cli import run_cli, run_process

QUICK = ["--no-progress", "--set", "time.end=0.02"]


def _files(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "R"
    code, _, err = run_cli(["run", "settle-slab", "--out", str(out), *QUICK])
    assert code == 0, err
    return out


def test_rejected_runs_leave_the_run_folder_byte_identical(finished):
    before = _files(finished)
    for args in (["hopper-dem", "--set", 'settle.release_walls=["nope"]'], ["settle-slab", "--set", "gravity=[0,nan,0]"],
                 ["settle-slab", "--set", "domain.lower=[nan,0,0]"], ["settle-slab", "--set", "output.snapshot_times=[nan]"],
                 ["settle-slab", "--set", "output.snapshot_times=[-0.1]"],
                 ["dam-break", "--set", "time.output_interval=1e-9"],
                 ["settle-slab", "--set", "deposit={floor_y=0.0,bin_width=1e-300}"],
                 ["settle-slab", "--set", "time.end=inf"], ["settle-slab", "--set", "dem.dt=-1e-6"],
                 ["settle-slab", "--set", "particles.insertion.seed=-1"],
                 ["settle-slab"]):                                   # a good case, but the folder holds a run
        code, _, err = run_cli(["run", *args, "--out", str(finished), "--no-progress"])
        assert code == 2 and "Traceback" not in err, (args, err)
    assert _files(finished) == before


def test_force_replaces_a_run_and_leaves_none_of_the_old_files(tmp_path):
    out = tmp_path / "R"
    assert run_cli(["run", "dam-break-obstacle", "--out", str(out), *QUICK, "--set", "output.paraview_interval=0.01"])[0] == 0
    assert (out / "paraview").is_dir()
    code, _, err = run_cli(["run", "settle-slab", "--out", str(out), *QUICK, "--force"])
    assert code == 0, err
    assert not (out / "paraview").exists() and json.loads((out / "summary.json").read_text())["case"] == "settle-slab"
    assert not list(out.glob(".*"))                                  # no lock, no temporary file left


def test_a_second_writer_is_refused_and_a_dead_ones_lock_is_taken_over(tmp_path):
    out = tmp_path / "R"
    out.mkdir()
    (out / ".dumpflow.lock").write_text(f"{os.getpid()}\n")            # a live process holds it
    code, _, err = run_process(["run", "settle-slab", "--out", str(out), *QUICK])
    assert code == 2 and f"PID {os.getpid()}" in err and not (out / "summary.json").exists()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / ".dumpflow.lock").write_text(f"{dead.pid}\n")              # killed with -9 long ago
    code, _, err = run_cli(["run", "settle-slab", "--out", str(out), *QUICK])
    assert code == 0, err
    assert not (out / ".dumpflow.lock").exists()


@pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="the writer's identity is read from /proc")
def test_a_killed_writer_not_yet_reaped_and_a_reused_pid_do_not_hold_the_folder(tmp_path):
    """kill(pid, 0) finds a killed process whose parent has not reaped it (a zombie), and any
    process given a dead writer's PID later: neither may keep the folder refused."""
    out = tmp_path / "R"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time\n"
                               "from dumpflow.output.run_folder import RunFolder\n"
                               f"with RunFolder({str(out)!r}):\n"
                               "    print('locked', flush=True); time.sleep(600)"],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        identity = (out / ".dumpflow.lock").read_text().split()
        assert identity[0] == str(holder.pid) and len(identity) == 3     # PID, boot, start time
        code, _, err = run_cli(["run", "settle-slab", "--out", str(out), *QUICK])
        assert code == 2 and f"PID {holder.pid}" in err                    # alive: refused
        holder.kill()
        deadline = time.time() + 10                                         # killed, not reaped
        while Path(f"/proc/{holder.pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
            assert time.time() < deadline
            time.sleep(0.01)
        code, _, err = run_cli(["run", "settle-slab", "--out", str(out), *QUICK, "--force"])
        assert code == 0, err
    finally:
        holder.kill()
        holder.wait()
    # a lock naming a live process (this one's parent) that is not the writer: its start time differs
    boot = Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    (out / ".dumpflow.lock").write_text(f"{os.getppid()} {boot} 1\n")
    code, _, err = run_cli(["run", "settle-slab", "--out", str(out), *QUICK, "--force"])
    assert code == 0, err
    assert not (out / ".dumpflow.lock").exists()


def test_a_full_disk_fails_with_the_reason_in_the_summary_and_no_temporary_files(tmp_path):
    out = tmp_path / "R"

    def small_disk():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)                   # EFBIG instead of a kill
        resource.setrlimit(resource.RLIMIT_FSIZE, (60_000, 60_000))
    r = subprocess.run([sys.executable, "-m", "dumpflow", "run", "settle-slab", "--out", str(out), *QUICK],
                       capture_output=True, text=True, preexec_fn=small_disk, timeout=600)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "failed" and "File too large" in s["message"]
    assert not [p for p in out.rglob("*") if p.name.endswith(".tmp")] and not (out / ".dumpflow.lock").exists()


@pytest.mark.parametrize("gap", [0.01, 0.15])
def test_a_second_signal_stops_at_once_and_keeps_the_last_checkpoint(tmp_path, gap):
    out = tmp_path / "R"
    args = ["dam-break-obstacle", "--no-progress", "--set", "time.end=2.0", "--set", "time.output_interval=0.05",
            "--set", "output.checkpoint_interval=0.05"]
    p = subprocess.Popen([sys.executable, "-m", "dumpflow", "run", *args, "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not (out / "checkpoint.npz").exists() and time.time() < deadline:
        time.sleep(0.02)
    p.send_signal(signal.SIGTERM)
    time.sleep(gap)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    if p.returncode == 0:
        pytest.skip("the run ended before the signals landed")
    assert p.returncode == 130 and "Traceback" not in err
    s = json.loads((out / "summary.json").read_text())
    ck = json.loads(bytes(__import__("numpy").load(out / "checkpoint.npz")["manifest"]).decode())
    assert abs(ck["time_s"] / 0.05 - round(ck["time_s"] / 0.05)) < 1e-6    # an output time, not where it stopped
    assert "checkpoint at t =" in err or "no checkpoint" in err
    code, _, err = run_cli(["resume", str(out), "--no-progress", "--set", "time.end=" + str(round(ck["time_s"] + 0.1, 6))])
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert abs(s["water_volume_rel_error"]) < 1e-6


def test_the_name_cannot_choose_a_path_and_validate_ignores_the_current_folder(tmp_path):
    for name in ("../../x", "/abs/dir", ""):
        code, _, err = run_cli(["run", "settle-slab", "--no-progress", "--set", f"name='{name}'"], cwd=tmp_path)
        assert code == 2 and "name" in err, err
    assert not (tmp_path.parent.parent / "x").exists()
    # a check.py planted in ./validation of the current folder is not run
    planted = tmp_path / "validation" / "evil"
    planted.mkdir(parents=True)
    (tmp_path / "validation" / "common.py").write_text("")
    (planted / "check.py").write_text(f"open({str(tmp_path / 'pwned')!r}, 'w').write('x')\n")
    code, _, err = run_cli(["validate", "--cases", "evil"], cwd=tmp_path)
    assert code == 2 and "unknown case" in err and not (tmp_path / "pwned").exists()


def _intact(folder):
    """Every file dumpflow wrote in ``folder`` reads back whole (temporary files aside)."""
    import csv
    import numpy as np
    for p in folder.rglob("*"):
        if not p.is_file() or p.name.startswith("."):
            continue
        if p.suffix == ".json":
            json.loads(p.read_text())
        elif p.suffix == ".npz":
            with np.load(p, allow_pickle=False) as z:
                for k in z.files:
                    z[k]
        elif p.suffix == ".csv":
            rows = list(csv.reader(p.open()))
            assert all(len(r) == len(rows[0]) for r in rows), p
        elif p.suffix == ".h5":
            import h5py
            with h5py.File(p, "r") as h:
                list(h.keys())


def test_kill_9_at_random_moments_damages_no_file_and_resume_continues_or_says_why(tmp_path):
    import numpy as np
    rng = np.random.default_rng(13)
    args = ["dam-break-obstacle", "--no-progress", "--set", "time.end=0.5", "--set", "time.output_interval=0.01",
            "--set", "output.checkpoint_interval=0.02", "--set", "output.paraview_interval=0.02"]
    for k, delay in enumerate(rng.uniform(1.0, 4.0, 3)):
        out = tmp_path / f"R{k}"
        p = subprocess.Popen([sys.executable, "-m", "dumpflow", "run", *args, "--out", str(out)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        p.kill()
        p.wait()
        _intact(out)
        code, _, err = run_cli(["resume", str(out), "--no-progress"])
        assert "Traceback" not in err
        if (out / "checkpoint.npz").exists():
            assert code == 0, err
            assert json.loads((out / "summary.json").read_text())["status"] == "completed"
        else:
            assert code == 2 and ("no checkpoint.npz" in err or "no case.toml" in err), err
        _intact(out)
        if code == 0:                               # the resumed run cleared what the killed one left
            assert not list(out.glob(".*.tmp")) and not (out / ".dumpflow.lock").exists()


def test_unusable_output_folders_and_unused_keys_get_one_message(tmp_path):
    (tmp_path / "afile").write_text("x")
    for out, words in ((tmp_path / "afile" / "sub", "cannot make the folder"), (tmp_path / ("x" * 300), "not a usable"),
                       (tmp_path / "afile", "not a folder")):
        code, _, err = run_cli(["run", "settle-slab", "--out", str(out), *QUICK])
        assert code == 2 and words in err and "Traceback" not in err, err
    code, _, err = run_cli(["check", "sloshing", "--set", "dem.dt=1e-6"])
    assert code == 0 and "warning: dem.dt (the case has no particles) is not used" in err
    code, _, err = run_cli(["check", "hopper", "--set", 'gauges=[{name="A", x=0.3, z=0.05}]'])
    assert code == 0 and "gauges.0.z (a 2D case has no z)" in err


def test_cost_is_estimated_before_anything_is_allocated(tmp_path):
    code, out, err = run_cli(["check", "settle-box", "--set", "particles.count=100000000"])
    assert code == 2 and "MB of memory" in err and "particles.count" in err and "Traceback" not in err
    code, out, err = run_cli(["check", "sloshing", "--set", "output.paraview_interval=0.0001"])
    assert code == 0 and "GB on disk" in err and "output estimate" in out
    code, _, err = run_cli(["run", "settle-slab", "--out", str(tmp_path / "r"), *QUICK])
    assert code == 0 and "[dumpflow] estimate: ~" in err


def test_plot_of_a_damaged_run_is_one_message(finished, tmp_path):
    import shutil
    bad = tmp_path / "bad"
    shutil.copytree(finished, bad)
    with (bad / "timeseries.csv").open("a") as f:
        f.write("1,2,garbage\n")
    code, _, err = run_cli(["plot", str(bad)])
    assert code == 2 and "line" in err and "not a row of numbers" in err and "Traceback" not in err
    shutil.copy(finished / "timeseries.csv", bad / "timeseries.csv")
    (bad / "snapshots.npz").write_bytes(b"PK\x03\x04 damaged")
    code, _, err = run_cli(["plot", str(bad)])
    assert code == 2 and "snapshots.npz" in err and "Traceback" not in err


def test_a_full_disk_during_paraview_frames_leaves_no_half_frame(tmp_path):
    out = tmp_path / "R"

    def small_disk():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (30_000, 30_000))
    r = subprocess.run([sys.executable, "-m", "dumpflow", "run", "dam-break-obstacle", "--out", str(out), *QUICK,
                        "--set", "output.paraview_interval=0.01"],
                       capture_output=True, text=True, preexec_fn=small_disk, timeout=600)
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert json.loads((out / "summary.json").read_text())["status"] == "failed"
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]


def test_run_log_keeps_what_was_printed_with_times_and_a_resume_appends(tmp_path):
    import re
    out = tmp_path / "R"
    r = subprocess.run([sys.executable, "-m", "dumpflow", "run", "dam-break-obstacle", "--out", str(out),
                        "--set", "time.end=0.04", "--set", "time.output_interval=0.01"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    log = (out / "run.log").read_text().splitlines()
    stamp = re.compile(r"^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3}  ")
    assert log and all(stamp.match(line) for line in log)
    text = "\n".join(log)
    for line in r.stderr.splitlines() + r.stdout.splitlines():     # everything printed (a pipe: no bar)
        if line.strip():
            assert line in text, line
    assert "run.log" in r.stdout                                      # listed among the outputs
    before = (out / "run.log").read_text()
    r = subprocess.run([sys.executable, "-m", "dumpflow", "run", "dam-break-obstacle", "--out", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and (out / "run.log").read_text() == before      # a refused run leaves it alone
    r = subprocess.run([sys.executable, "-m", "dumpflow", "resume", str(out), "--no-progress", "--set", "time.end=0.06"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    after = (out / "run.log").read_text()
    assert after.startswith(before) and "resuming at t = 0.04" in after[len(before):]
