"""Ensembles over seeds and the robust deposit metrics."""
import json

import numpy as np
import pytest

from dumpflow.diagnostics.deposit import central_span, deposit_metrics
from dumpflow.ensemble import flatten, statistics

from .test_cli import run_cli


def test_statistics_of_nested_summaries():
    a = {"deposit": {"width_m": 0.4, "span90_m": 0.30}, "n": 3, "case": "x", "ok": True, "wall_time_s": 9.0}
    b = {"deposit": {"width_m": 0.5, "span90_m": 0.34}, "n": 5, "case": "x", "ok": False, "wall_time_s": 1.0}
    assert set(flatten(a)) == {"deposit.width_m", "deposit.span90_m", "n"}      # no strings, flags or timings
    s = statistics([a, b])
    assert s["deposit.width_m"]["mean"] == pytest.approx(0.45)
    assert s["deposit.width_m"]["std"] == pytest.approx(np.std([0.4, 0.5], ddof=1))
    assert (s["n"]["min"], s["n"]["max"], s["n"]["count"]) == (3, 5, 2)


def test_span90_ignores_a_lone_bead_far_out_that_the_width_counts():
    """A mound of 400 beads uniform over |x| < 0.1 m, plus one bead alone at x = 0.3 m: the
    width (>= 1 d of bed) reaches it, the central 90 % does not."""
    rng = np.random.default_rng(1)
    d = 0.005
    x = np.r_[rng.uniform(-0.1, 0.1, 400), 0.3]
    y = np.r_[rng.uniform(0.0025, 0.03, 400), 0.0025]
    r = np.full_like(x, d / 2)
    m = deposit_metrics(x, y, r, 0.0, d, d, (-0.45, 0.45))
    assert m["width_m"] > 0.39
    assert m["span90_m"] == pytest.approx(0.18, abs=0.015)
    assert central_span(np.linspace(0, 1, 1001), 0.9) == pytest.approx(0.9)


def test_seeds_run_an_ensemble_with_one_folder_per_member(tmp_path):
    code, out, err = run_cli(["run", "settle-slab", "--seeds", "2", "--out", str(tmp_path), "--no-progress",
                              "--set", "time.end=0.02"])
    assert code == 0, err
    ens = json.loads((tmp_path / "ensemble.json").read_text())
    assert [m["seed"] for m in ens["members"]] == [1, 2]
    for m in ens["members"]:
        assert json.loads((tmp_path / m["folder"] / "summary.json").read_text())["n_particles"] == 660
    st = ens["statistics"]["kinetic_energy_J"]
    assert st["count"] == 2 and st["min"] <= st["mean"] <= st["max"]
    assert "ensemble of 2" in out


def test_ensemble_and_coupling_mistakes_are_one_clear_message(tmp_path):
    for args, words in (
            (["run", "sloshing", "--seeds", "2", "--out", str(tmp_path / "a")], "has no particles"),
            (["run", "settle-slab", "--seeds", "0", "--out", str(tmp_path / "b")], "at least 1"),
            (["check", "--set", "coupling.drag_form='spec'"], "coupling.drag.form"),
            (["check", "--set", "coupling.slab_depth=0.01"], "slab_depth or represents, not both"),
            (["check", "hopper-3d", "--set", "coupling.slab_depth=0.01"], "for 2D cases only")):
        code, _, err = run_cli(args + (["--no-progress"] if args[0] == "run" else []))
        assert code == 2 and words in err and "Traceback" not in err, (args, err)
