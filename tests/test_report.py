"""report.html: one self-contained page per run, opened in a headless browser."""
import re
import shutil
import subprocess

import pytest

from .test_cli import run_cli


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "hopper"
    code, _, err = run_cli(["run", "hopper", "--out", str(out), "--no-progress", "--set", "settle.max_time=0.2",
                            "--set", "time.end=0.04", "--set", "output.markers=2000", "--set", "output.paraview_interval=0",
                            "--set", "output.snapshot_times=[0.04]", "--set", "output.contact_force_times=[0.04]",
                            "--set", "output.animation_interval=0.02"])
    assert code == 0, err
    return out


def test_the_report_holds_everything_in_one_file_and_report_writes_it_again(run):
    page = (run / "report.html").read_text()
    n_png = len(list((run / "figures").glob("*.png")))
    assert page.count('<img src="data:image/png;base64,') == n_png >= 5
    assert '<video controls loop muted src="data:video/mp4;base64,' in page          # the animation, embedded
    assert not re.search(r'(src|href)="(?!data:)', page)                            # nothing from elsewhere
    assert "deposit n particles" in page and "sim time" in page and "0.04 s" in page
    assert "<details><summary>case.toml" in page and 'name = &quot;hopper&quot;' in page
    (run / "report.html").unlink()
    code, out, err = run_cli(["report", str(run)])
    assert code == 0 and (run / "report.html").read_text() == page, err


def test_report_of_a_folder_that_is_not_a_run_is_one_message(tmp_path):
    code, _, err = run_cli(["report", str(tmp_path)])
    assert code == 2 and "not a finished dumpflow run" in err and "Traceback" not in err


@pytest.mark.skipif(shutil.which("chromium") is None,
                    reason="Debian's chromium is not installed (.ci/run installs it where it can: apt-get, root)")
def test_the_report_opens_in_a_browser_with_every_image_and_no_console_error(run):
    r = subprocess.run(["chromium", "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr",
                        "--v=0", "--virtual-time-budget=10000", "--dump-dom", (run / "report.html").as_uri()],
                       capture_output=True, text=True, timeout=120)
    got = re.search(r'data-images-ok="(\d+)/(\d+)"', r.stdout)
    assert got, r.stderr[-2000:]
    ok, total = map(int, got.groups())
    assert ok == total >= 5
    console = [ln for ln in r.stderr.splitlines() if ":CONSOLE" in ln]
    assert not console, console
