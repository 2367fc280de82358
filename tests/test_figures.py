"""The figures a user reads: what each one must show (axes, scales, legends, artists), drawn from
the snapshot of a short hopper run."""
import io

import numpy as np
import pytest

from dumpflow.case import load_case
from dumpflow.plotting import figures as fg
from dumpflow.plotting.redraw import load_snapshots

from .test_cli import run_cli


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("fig") / "hopper"
    code, _, err = run_cli(["run", "hopper", "--out", str(out), "--no-progress", "--set", "settle.max_time=0.2",
                            "--set", "time.end=0.04", "--set", "output.markers=2000", "--set", "output.paraview_interval=0",
                            "--set", "output.snapshot_times=[0.04]", "--set", "output.contact_force_times=[0.04]"])
    assert code == 0, err
    return out, load_case(str(out / "case.toml")), load_snapshots(out / "snapshots.npz")[0]


def test_snapshot_has_the_water_scale_a_legend_the_walls_and_no_empty_sky(run):
    _, case, snap = run
    fig = fg.snapshot_figure(case, snap)
    ax, cbar = fig.axes
    assert cbar.get_ylabel() == "water fraction F [-]" and cbar.get_ylim() == (0.0, 1.0)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"markers", "beads", "fixed particles (door leaves, hull)", "walls"} <= set(labels)
    top = max(float(snap["y_faces"][-1]), float((snap["particles"][:, 1] + snap["radius"]).max()))
    step, y = 0.02 * 0.52, ax.get_ylim()[1]               # up to the highest bead, not 0.52 m, rounded up
    assert top + step - 1e-9 <= y < top + 2 * step and y / step == pytest.approx(round(y / step))
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"
    walls = [ln for ln in ax.get_lines() if ln.get_label() == "walls"]
    assert walls and len(ax.get_lines()) == 5                 # the tank's floor and sides, the hopper's two
    assert not any(np.allclose(ln.get_ydata(), [0.3, 0.3]) for ln in ax.get_lines())   # not the removed gate


def test_vectors_have_a_reference_arrow_and_say_what_they_show(run):
    from matplotlib.quiver import QuiverKey
    _, case, snap = run
    fig = fg.vectors_figure(case, snap)
    ax = fig.axes[0]
    keys = [a for a in ax.get_children() if isinstance(a, QuiverKey)]
    assert len(keys) == 1 and keys[0].text.get_text() == "0.5 m/s"
    # arrows in metres on the axes, sqrt(g h) of the water three arrow spacings long
    (q,) = [a for a in ax.get_children() if type(a).__name__ == "Quiver"]
    depth = float((snap["water_fraction"] * np.diff(snap["y_faces"])[None, :]).sum(axis=1).max())
    spacing = max(1, (len(snap["x_faces"]) - 1) // 45) * float(np.diff(snap["x_faces"]).mean())
    assert q.scale_units == "xy" and q.scale == pytest.approx(np.sqrt(9.81 * depth) / (3 * spacing))
    assert "with the beads" in ax.get_title(loc="left")
    water = {k: v for k, v in snap.items() if k not in ("particles", "radius", "mobile", "contact_force",
                                                          "contact_pairs", "contact_normal_force")}
    assert "with the beads" not in fg.vectors_figure(case, water).axes[0].get_title(loc="left")


def test_contact_forces_are_a_network_on_a_fixed_scale(run):
    from matplotlib.collections import LineCollection
    _, case, snap = run
    fig = fg.contact_figure(case, snap)
    ax, cbar = fig.axes
    (net,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    pairs = snap["contact_pairs"]
    assert len(net.get_segments()) == len(pairs) > 100                  # the settled beads touch
    assert net.norm.vmin == 0.0 and net.norm.vmax == fg.FORCE_MAX_WEIGHTS   # the same scale at every time
    assert "bead weight" in cbar.get_ylabel()
    i, j = pairs[:, 0], pairs[:, 1]
    gap = np.linalg.norm(snap["particles"][i] - snap["particles"][j], axis=1) - snap["radius"][i] - snap["radius"][j]
    assert gap.max() < 1e-3 and (snap["contact_normal_force"] >= 0).all()    # pairs in contact, no tension


def test_gauges_say_where_they_are_and_the_deposit_marks_width_and_height(run):
    out, case, _ = run
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    rows = np.genfromtxt(out / "timeseries.csv", delimiter=",", skip_header=1)
    fig = fg.gauges_figure(case, header, rows)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "A (x = +0.30 m)" in labels and "L30 (x = -0.30 m)" in labels
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    assert lines["A (x = +0.30 m)"].get_linewidth() > lines["L30 (x = -0.30 m)"].get_linewidth()
    p = np.genfromtxt(out / "particles_final.csv", delimiter=",", names=True)
    particles = {"pos": np.stack([p["x_m"], p["y_m"], p["z_m"]], axis=1), "radius": 0.5 * p["diameter_m"],
                 "mobile": p["fixed"] == 0, "lost": p["lost"] == 1}
    fig = fg.deposit_figure(case, particles)
    words = " ".join(t.get_text() for t in fig.axes[0].texts)
    assert "width" in words and "height" in words
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("threshold" in t for t in legend) and any("measured width 0.32 m" in t for t in legend)
    # drawn as the summary counts: at 0.04 s no bead is below the still water, so no deposit yet
    # (the summary names its bound, the still water; one written before it did says "no deposit"
    # without a bound)
    import json
    from dumpflow.plotting.redraw import _deposit_top
    assert _deposit_top(out) == pytest.approx(0.17, abs=1e-12)
    assert "no bead below y = 0.17 m" in fg.deposit_figure(case, particles, _deposit_top(out)).axes[0].get_title()
    old = out.parent / "older"
    old.mkdir()
    summary = json.loads((out / "summary.json").read_text())
    (old / "summary.json").write_text(json.dumps(dict(summary, deposit={"n_particles": 0})))
    assert _deposit_top(old) == float("-inf")
    title = fg.deposit_figure(case, particles, _deposit_top(old)).axes[0].get_title()
    assert "no deposit yet" in title and "inf" not in title


def test_sloshing_reports_its_period_against_linear_theory_and_draws_it(tmp_path):
    import json
    from matplotlib import pyplot as plt
    code, _, err = run_cli(["run", "sloshing", "--out", str(tmp_path), "--no-progress", "--set",
                            "fluid.grid.cell_size=0.01", "--set", "time.end=3.2", "--set", "output.paraview_interval=0"])
    assert code == 0, err
    s = json.loads((tmp_path / "summary.json").read_text())["sloshing"]
    # omega^2 = g k tanh(k h), k = pi / 0.9 m, h = 0.17 m: 1.4716 s (analytic_sloshing_modes.csv)
    assert s["linear_theory_period_s"] == pytest.approx(1.4716, abs=1e-4)
    assert s["periods_measured"] >= 1 and abs(s["period_error_rel"]) < 0.01
    assert (tmp_path / "figures" / "sloshing.png").stat().st_size > 1000
    rows = np.genfromtxt(tmp_path / "timeseries.csv", delimiter=",", names=True)
    fig = fg.sloshing_figure(load_case(str(tmp_path / "case.toml")), {n: rows[n] for n in rows.dtype.names})
    assert "linear theory 1.4716 s" in fig.axes[0].get_title()
    plt.close(fig)


def test_the_dam_break_front_is_drawn_beside_martin_and_moyce(tmp_path):
    from matplotlib import pyplot as plt
    code, _, err = run_cli(["run", "dam-break", "--out", str(tmp_path), "--no-progress", "--set", "time.end=0.2",
                            "--set", "fluid.grid.cell_size=0.005", "--set", "output.paraview_interval=0"])
    assert code == 0, err
    assert (tmp_path / "figures" / "front.png").exists()
    rows = np.genfromtxt(tmp_path / "timeseries.csv", delimiter=",", names=True)
    fig = fg.front_figure(load_case(str(tmp_path / "case.toml")), {n: rows[n] for n in rows.dtype.names})
    ours, mm = fig.axes[0].get_lines()
    assert mm.get_label() == "Martin & Moyce (1952), Table 2" and len(mm.get_xdata()) == len(fg.martin_moyce_table2())
    assert ours.get_ydata()[0] == pytest.approx(1.0, abs=0.1)          # Z starts at the column's width
    plt.close(fig)
    # a snapshot of water alone: no beads or markers to name, so no legend (and no matplotlib warning)
    import warnings
    from dumpflow.plotting.redraw import load_snapshots
    snap = load_snapshots(tmp_path / "snapshots.npz")[-1]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = fg.snapshot_figure(load_case(str(tmp_path / "case.toml")), snap)
    assert fig.axes[0].get_legend() is None
    plt.close(fig)


def test_a_snapshot_drawn_again_takes_the_margins_of_its_tight_layout(run, tmp_path):
    """The later snapshots of a run take the margins the first one's tight layout gave (the
    layout is ~40 % of a snapshot figure) and the pixels of its frame, ticks and colour bars:
    the same picture to the pixel, the same file as drawn whole; other axes limits (a bead
    still high in the hopper) are laid out afresh."""
    from matplotlib import pyplot as plt
    from PIL import Image
    _, case, snap = run
    fg._LAYOUTS.clear()
    fg._BACKGROUNDS.clear()
    fg.snapshot_figures(tmp_path / "a", case, snap)
    assert len(fg._LAYOUTS) == 3                          # snapshot, vectors, contact forces
    fg.snapshot_figures(tmp_path / "b", case, snap)
    assert len(fg._LAYOUTS) == 3
    for name in ("snapshot", "vectors", "contact_forces"):
        a = np.asarray(Image.open(tmp_path / "a" / f"{name}_0.04.png"))
        b = np.asarray(Image.open(tmp_path / "b" / f"{name}_0.04.png"))
        assert a.shape == b.shape and (a == b).all(), name
    # a later snapshot's data (beads moved, the water lower, its arrows): drawn over the frame the
    # first figure of its kind left (``_blitted_png``), each file is the one savefig writes whole,
    # as the first figure of each kind is with its tight layout
    assert len(fg._BACKGROUNDS) == 3
    later = dict(snap, particles=snap["particles"] + [0.003, -0.002],
                 water_fraction=snap["water_fraction"] * 0.9, velocity=snap["velocity"][..., ::-1].copy())
    fg.snapshot_figures(tmp_path / "c", case, later)
    assert len(fg._LAYOUTS) == len(fg._BACKGROUNDS) == 3        # the same frames: each drawn over its kind's
    for name, make in (("snapshot", fg.snapshot_figure), ("vectors", fg.vectors_figure),
                       ("contact_forces", fg.contact_figure)):
        for folder, shown, engine in (("a", snap, "tight"), ("c", later, "none")):
            fig = make(case, shown)
            fig.set_layout_engine(engine)
            if engine == "none":
                fig.subplots_adjust(**fg._LAYOUTS[fg._layout_key(fig, (name, case.name))])
            whole = io.BytesIO()
            fig.savefig(whole, format="png", dpi=fg.DPI, pil_kwargs={"compress_level": fg.PNG_COMPRESSION})
            plt.close(fig)
            assert (tmp_path / folder / f"{name}_0.04.png").read_bytes() == whole.getvalue(), (name, folder)
        assert (tmp_path / "c" / f"{name}_0.04.png").read_bytes() != (tmp_path / "a" / f"{name}_0.04.png").read_bytes()
    high = dict(snap, particles=snap["particles"].copy())
    high["particles"][0, 1] = 0.45
    fg.snapshot_figures(tmp_path / "e", case, high)
    assert len(fg._LAYOUTS) > 3


def test_the_frames_kept_are_bounded_and_one_dropped_is_drawn_again(run, tmp_path, monkeypatch):
    """A run whose frame moves keeps at most ``KEPT_BACKGROUNDS`` frames (~1.7 MB each); a kind
    whose frame was dropped draws it again, the same file."""
    _, case, snap = run
    fg._LAYOUTS.clear()
    fg._BACKGROUNDS.clear()
    monkeypatch.setattr(fg, "KEPT_BACKGROUNDS", 2)
    fg.snapshot_figures(tmp_path / "a", case, snap)
    assert len(fg._BACKGROUNDS) == 2 and len(fg._LAYOUTS) == 3      # snapshot's frame dropped
    fg.snapshot_figures(tmp_path / "b", case, snap)
    assert len(fg._BACKGROUNDS) == 2
    for name in ("snapshot", "vectors", "contact_forces"):
        f = f"{name}_0.04.png"
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), name


def test_the_figures_read_the_cases_plain_view_as_the_case_and_the_worker_loads_no_model(run, tmp_path):
    """``case_view.figure_case``: the snapshot's three figures and the run's (gauges, deposit)
    drawn from the plain view are the Case's to the pixel; the view, pickled into the figure
    process, draws them there without importing Numba (nor the schema, nor the model)."""
    import pickle
    import subprocess
    import sys
    from PIL import Image
    from dumpflow.plotting.case_view import figure_case
    out, case, snap = run
    view = figure_case(case)
    from dumpflow.plotting.redraw import _read_rows, load_final_particles
    header, rows = _read_rows(out / "timeseries.csv")
    particles = load_final_particles(out / "particles_final.csv")
    for name, c in (("case", case), ("view", view)):
        fg._LAYOUTS.clear()
        fg.snapshot_figures(tmp_path / name, c, snap)
        fg.run_figures(tmp_path / name, c, header, rows, particles)
    files = sorted(p.name for p in (tmp_path / "case").iterdir())
    assert {"snapshot_0.04.png", "vectors_0.04.png", "contact_forces_0.04.png", "gauges.png", "deposit.png"} <= set(files)
    assert files == sorted(p.name for p in (tmp_path / "view").iterdir())
    for f in files:
        a, b = (np.asarray(Image.open(tmp_path / k / f)) for k in ("case", "view"))
        assert a.shape == b.shape and (a == b).all(), f
    # the figure process: the view and the snapshot unpickled and drawn in a fresh interpreter
    job = tmp_path / "job.pkl"
    job.write_bytes(pickle.dumps((view, snap, header, rows, particles, str(tmp_path / "worker"))))
    code = ("import pickle, sys\nfrom pathlib import Path\n"
            "from dumpflow.plotting import figures\n"
            f"view, snap, header, rows, particles, folder = pickle.loads(Path({str(job)!r}).read_bytes())\n"
            "figures.snapshot_figures(folder, view, snap)\nfigures.run_figures(folder, view, header, rows, particles)\n"
            "print(sorted(m for m in ('numba', 'pydantic', 'dumpflow.case', 'dumpflow.models') if m in sys.modules))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split() == ["[]"]
    assert sorted(p.name for p in (tmp_path / "worker").iterdir()) == files

