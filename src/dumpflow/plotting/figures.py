"""Figures in the manner of the paper (SPEC §6), written as PNG files:

* ``snapshot_T.png``      water (F), beads and markers at each snapshot time (Fig. 3)
* ``gauges.png``          water level at every gauge against time, A emphasised (Fig. 4)
* ``vectors_T.png``       water velocity vectors with the beads (Fig. 5)
* ``contact_forces_T.png`` beads coloured by the magnitude of their contact force (Fig. 6)
* ``deposit.png``         the deposit's thickness profile at the end, with its width and height
* ``grading.png``         a graded material's sieve curve, asked and drawn (mass passing)
* ``animation.mp4``       water and beads over time, with ``output.animation_interval``
                          (``animation.gif`` with ``output.animation_format = "gif"``; ``animation``)
All lengths in m, times in s.  Drawing uses the non-interactive Agg backend
and each file is written atomically.
"""
from __future__ import annotations

import io
import math
from collections import OrderedDict
from pathlib import Path

import numpy as np

from ..output.files import write_atomic
from .artists import beads, water


PNG_COMPRESSION = 1
"""zlib's level for the PNG files: 1 rather than Pillow's 6 draws the hopper's six snapshots
(14 figures) in 0.9 of the time (2.10 -> 1.83-1.89 s, two alternated pairs) for files 18 %
larger (1.1 -> 1.3 MB): the figures are drawn beside the run and at its end, while they wait."""

_LAYOUTS: dict = {}
"""The margins a tight layout gave each kind of figure (``_save``'s ``layout``), in this process."""

_BACKGROUNDS: OrderedDict = OrderedDict()
"""The pixels of each kind of figure without its data (``_data_artists``: the axes' frame, ticks,
labels and colour bars), drawn with the first figure of the kind in this process; the
``KEPT_BACKGROUNDS`` used last (~1.7 MB each: a run whose frame moves at every snapshot would
otherwise keep one per snapshot and kind)."""

KEPT_BACKGROUNDS = 12

DPI = 110


def _data_artists(fig) -> list:
    """What a figure of a kind draws anew: every child of its first axes but the axes' ticks and
    labels and its background patch (the water, beads, markers, arrows and walls, the title, the
    legend, and the spines, which the water's mesh would half cover)."""
    ax = fig.axes[0]
    return [a for a in ax.get_children() if a not in (ax.xaxis, ax.yaxis, ax.patch)]


def _blitted_png(fig, background=None):
    """(the PNG of ``fig``, its background): the figure's data drawn over the pixels of the rest
    of it, drawn here when ``background`` is None.  Matplotlib's blitting: an animated artist is
    left out of the canvas's own drawing (hidden, a quiver key would still draw) and drawn
    alone, in the order of the axes' drawing (by zorder), once the equal aspect has placed the
    axes.  The same file as ``savefig`` draws (tests/test_figures.py)."""
    from matplotlib.image import imsave
    data = _data_artists(fig)
    for a in data:
        a.set_animated(True)
    fig.set_dpi(DPI)
    if background is None:
        fig.canvas.draw()                   # the layout engine, if any, runs here
        background = fig.canvas.copy_from_bbox(fig.bbox)
    else:
        fig.canvas.restore_region(background)
    renderer = fig.canvas.get_renderer()
    fig.axes[0].apply_aspect()
    for a in sorted(data, key=lambda a: a.get_zorder()):
        a.draw(renderer)
    buf = io.BytesIO()
    imsave(buf, fig.canvas.buffer_rgba(), format="png", origin="upper", dpi=DPI,
           pil_kwargs={"compress_level": PNG_COMPRESSION})
    return buf.getvalue(), background


def _layout_key(fig, layout) -> tuple:
    """``layout`` with what the ticks, the labels and the frame are drawn from: every axes'
    limits and labels (a colour bar's are its range and name) and the figure's size."""
    return (layout, tuple(tuple(ax.get_xlim()) + tuple(ax.get_ylim()) + (ax.get_xlabel(), ax.get_ylabel())
                          for ax in fig.axes), tuple(fig.get_size_inches()))


def _save(fig, path: Path, layout=None) -> None:
    """``fig`` as a PNG, atomically.  A tight layout fits the labels in one drawing
    (bbox_inches="tight" drew every figure twice: hopper snapshot 140 -> 110 ms).  Figures of
    one ``layout`` (the snapshots of one run: the same axes, ticks and labels, only the data and
    the time in the title differ) are laid out once in this process, and the later ones take
    the margins the layout gave the first (the layout is text measured tick by tick, ~40 % of a
    snapshot figure); they also take the pixels of the frame, ticks, labels and colour bars
    drawn with the first and draw their data alone over them (``_blitted_png``: the hopper's
    later snapshot figures ~95-110 -> ~55-70 ms each)."""
    if layout is None:
        if fig.get_layout_engine() is None:
            fig.set_layout_engine("tight")
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=DPI, pil_kwargs={"compress_level": PNG_COMPRESSION})
        write_atomic(path, buf.getvalue())
        return
    layout = _layout_key(fig, layout)
    margins = _LAYOUTS.get(layout)
    if margins is None:
        fig.set_layout_engine("tight")
        _BACKGROUNDS.pop(layout, None)
    else:
        fig.set_layout_engine("none")
        fig.subplots_adjust(**margins)
    png, _BACKGROUNDS[layout] = _blitted_png(fig, _BACKGROUNDS.get(layout))
    _BACKGROUNDS.move_to_end(layout)
    while len(_BACKGROUNDS) > KEPT_BACKGROUNDS:
        _BACKGROUNDS.popitem(last=False)
    if margins is None:
        sp = fig.subplotpars
        _LAYOUTS[layout] = {k: getattr(sp, k) for k in ("left", "right", "bottom", "top", "wspace", "hspace")}
    write_atomic(path, png)


FORCE_MAX_WEIGHTS = 20.0                             # the contact-force scale: 0 .. 20 bead weights


def _walls(ax, case, t=None):
    """The walls the beads meet after the release (segments, the box's closed sides), dark grey,
    a moving one where it is at time ``t`` [s]; the walls removed at the release (the gate) are
    not drawn."""
    gone = set(case.settle.release_walls) if case.settle.enabled else set()
    first = True
    for w in case.walls:
        if w.name in gone:
            continue
        lines = []
        if w.type == "segment":
            if w.motion is None or t is None:
                a, b = w.a, w.b
            else:       # here, not at the module's top: the model's modules (Numba) only for a moving wall
                from ..particles.walls import points_at
                a, b = points_at(w.motion, [w.a, w.b], t)
            lines = [((a[0], b[0]), (a[1], b[1]))]
        elif w.type == "box":
            (x0, y0, _), (x1, y1, _) = w.lower, w.upper
            sides = {"-x": ((x0, x0), (y0, y1)), "+x": ((x1, x1), (y0, y1)),
                     "-y": ((x0, x1), (y0, y0)), "+y": ((x0, x1), (y1, y1))}
            lines = [v for k, v in sides.items() if k not in w.open]
        for xs, ys in lines:
            ax.plot(xs, ys, color="0.3", lw=1.6, solid_capstyle="butt", label="walls" if first else None)
            first = False


def _frame(ax, case, snap):
    """Axes in metres, equal aspect, up to the water grid's top or the highest bead, rounded up
    to 2 % of the domain's height: the snapshots of a run share a frame while the beads' top
    moves a few millimetres (and with it the layout ``_save`` keeps: the 2D hopper's six
    snapshots had each its own frame, and 12 of its 14 figures laid themselves out again,
    ~65 ms each)."""
    lo, hi = np.asarray(case.domain.lower), np.asarray(case.domain.upper)
    top = float(snap["y_faces"][-1]) if "y_faces" in snap else hi[1]
    if "particles" in snap and len(snap["particles"]):
        top = max(top, float((snap["particles"][:, 1] + snap["radius"]).max()))
    step = 0.02 * (hi[1] - lo[1])
    top = min(hi[1], lo[1] + step * math.ceil((top - lo[1]) / step + 1.0 - 1e-9))
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], top), xlabel="x [m]", ylabel="y [m]")
    ax.set_aspect("equal")


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def write_figures(folder, case, header, rows, snapshots, particles, frames=(), deposit_top=None) -> list[Path]:
    """Every figure of a run: those of each snapshot, then those of the whole run."""
    written = []
    for snap in snapshots:
        written += snapshot_figures(folder, case, snap)
    return written + run_figures(folder, case, header, rows, particles, frames, deposit_top)


def snapshot_figures(folder, case, snap) -> list[Path]:
    """The figures of one snapshot: water, beads and markers; velocity vectors; the contact
    force network."""
    plt = _pyplot()
    folder = Path(folder)
    written = []
    tag = f"{snap['t']:.2f}"
    figures = []
    if snap["t"] in case.output.snapshot_times or not case.output.snapshot_times:
        figures.append((f"snapshot_{tag}.png", snapshot_figure(case, snap)))
        if "velocity" in snap:
            figures.append((f"vectors_{tag}.png", vectors_figure(case, snap)))
    if snap["t"] in case.output.contact_force_times and "contact_force" in snap:
        figures.append((f"contact_forces_{tag}.png", contact_figure(case, snap)))
    for name, fig in figures:
        # one layout per kind of figure (the name without its time) and case
        _save(fig, folder / name, layout=(name.rsplit("_", 1)[0], case.name))
        plt.close(fig)
        written.append(folder / name)
    return written


def snapshot_figure(case, snap):
    """Water (F, with its colour bar), the markers as the flow's texture, beads, walls (Fig. 3)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.8))
    water(ax, snap, colorbar=True)
    if "markers" in snap:
        m = snap["markers"]
        # small, dark and half transparent: 38,000 of them draw the flow's texture, not grain
        ax.scatter(m[:, 0], m[:, 1], s=0.15, c="k", lw=0, alpha=0.35, rasterized=True, label="markers")
    beads(ax, snap)
    _walls(ax, case, snap.get("t"))
    _frame(ax, case, snap)
    ax.set_title(f"{case.name}: water, beads and markers, t = {snap['t']:.2f} s")
    if ax.get_legend_handles_labels()[0]:         # water alone (dam-break): nothing to name, no warning
        ax.legend(loc="upper right", fontsize=7, markerscale=3, framealpha=0.9)
    return fig


def vectors_figure(case, snap, reference=0.5):
    """Water velocity [m/s] in the wet cells with a ``reference`` arrow, beads and walls (Fig. 5)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.8))
    water(ax, snap)
    xc = 0.5 * (snap["x_faces"][1:] + snap["x_faces"][:-1])
    yc = 0.5 * (snap["y_faces"][1:] + snap["y_faces"][:-1])
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    v = snap["velocity"]
    wet = snap["water_fraction"] > 0.5
    step = max(1, len(xc) // 45)
    sl = (slice(None, None, step), slice(None, None, step))
    # one fixed length scale per case: the shallow-water wave speed sqrt(g h) of the deepest
    # column is three arrow spacings long, so that the surge along the bed (~0.9 m/s in the
    # hopper) does not draw arrows across each other, and figures at different times compare
    dy = np.diff(snap["y_faces"])
    depth = float((snap["water_fraction"] * dy[None, :]).sum(axis=1).max())
    spacing = step * float(np.diff(snap["x_faces"]).mean())
    u_ref = max(np.sqrt(abs(case.gravity[1]) * depth), 1e-6)
    q = ax.quiver(X[sl][wet[sl]], Y[sl][wet[sl]], v[..., 0][sl][wet[sl]], v[..., 1][sl][wet[sl]],
                  angles="xy", scale_units="xy", scale=u_ref / (3.0 * spacing), width=0.0015, color="k")
    ax.quiverkey(q, 0.88, 1.04, reference, f"{reference:g} m/s", labelpos="E", coordinates="axes",
                 fontproperties={"size": 8})
    with_beads = "particles" in snap
    if with_beads:
        beads(ax, snap, size=3, label=False)
    _walls(ax, case, snap.get("t"))
    _frame(ax, case, snap)
    ax.set_title(f"{case.name}: water velocity{' with the beads' if with_beads else ''}, t = {snap['t']:.2f} s",
                 loc="left")
    return fig


def contact_figure(case, snap):
    """The contact force network (Fig. 6): a line between the centres of each pair in contact,
    its width and colour the normal force in bead weights on a fixed scale (0 to
    ``FORCE_MAX_WEIGHTS``), so that figures at different times compare."""
    from matplotlib.collections import LineCollection
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.8))
    water(ax, snap)
    p, mob = snap["particles"], snap["mobile"]
    ax.scatter(p[mob, 0], p[mob, 1], s=4, c="0.8", lw=0)
    if (~mob).any():
        ax.scatter(p[~mob, 0], p[~mob, 1], s=4, c="k", lw=0)
    r = float(snap["radius"][mob].max())
    weight = case.particles.lightest_density * 4.0 / 3.0 * np.pi * r ** 3 * abs(case.gravity[1])   # the largest bead
    pairs = np.asarray(snap.get("contact_pairs", np.zeros((0, 2), int)), int).reshape(-1, 2)
    fn = np.asarray(snap.get("contact_normal_force", np.zeros(0)), float) / weight
    segments = np.stack([p[pairs[:, 0]], p[pairs[:, 1]]], axis=1) if len(pairs) else np.zeros((0, 2, 2))
    net = LineCollection(segments, array=fn, cmap="inferno_r", norm=plt.Normalize(0.0, FORCE_MAX_WEIGHTS),
                         linewidths=0.4 + 2.6 * np.clip(fn / FORCE_MAX_WEIGHTS, 0, 1))
    ax.add_collection(net)
    cb = fig.colorbar(net, ax=ax, fraction=0.03, pad=0.01)
    cb.set_label(f"normal force / bead weight ({1e3 * weight:.2g} mN)")
    _walls(ax, case, snap.get("t"))
    _frame(ax, case, snap)
    ax.set_title(f"{case.name}: contact force network, t = {snap['t']:.2f} s ({len(pairs)} contacts)")
    return fig


def run_figures(folder, case, header, rows, particles, frames=(), deposit_top=None) -> list[Path]:
    """The figures of the whole run: gauges, the deposit profile (of the particles below
    ``deposit_top`` [m], the deposit probe's bound), the animation."""
    plt = _pyplot()
    folder = Path(folder)
    written = []
    rows = np.asarray(rows, float) if rows else np.zeros((0, len(header)))
    gauges = [i for i, h in enumerate(header) if h.startswith("gauge_")]
    if gauges and len(rows):
        fig = gauges_figure(case, header, rows)
        _save(fig, folder / "gauges.png")
        plt.close(fig)
        written.append(folder / "gauges.png")
    if particles is not None and "deposit" in case.metrics and case.deposit is not None:
        fig = deposit_figure(case, particles, deposit_top)
        if fig is not None:
            _save(fig, folder / "deposit.png")
            plt.close(fig)
            written.append(folder / "deposit.png")
    if particles is not None and case.particles is not None and case.particles.grading is not None:
        fig = grading_figure(case, particles)
        _save(fig, folder / "grading.png")
        plt.close(fig)
        written.append(folder / "grading.png")
    table = {h: rows[:, i] for i, h in enumerate(header)} if len(rows) else {}
    if case.dam_break is not None and "front_x_m" in table:
        fig = front_figure(case, table)
        _save(fig, folder / "front.png")
        plt.close(fig)
        written.append(folder / "front.png")
    if case.sloshing_mode() is not None and case.all_gauges() and len(rows) > 2:
        fig = sloshing_figure(case, table)
        _save(fig, folder / "sloshing.png")
        plt.close(fig)
        written.append(folder / "sloshing.png")
    if len(frames) > 1:
        from .animation import write_animation
        written.append(write_animation(folder / "animation", case, frames))
    return written


def gauges_figure(case, header, rows):
    """The water level at every gauge against time, each with its position; A emphasised (Fig. 4)."""
    plt = _pyplot()
    where = {g.name: g.x for g in case.all_gauges()}
    fig, ax = plt.subplots(figsize=(7, 3.5))
    styles = ["-", "--", "-.", ":"]
    for k, i in enumerate(i for i, h in enumerate(header) if h.startswith("gauge_")):
        name = header[i][6:-2]
        x = where.get(name)
        label = f"{name} (x = {x:+.2f} m)" if x is not None else name
        ax.plot(rows[:, 0], rows[:, i], lw=2.4 if name == "A" else 1.1, ls="-" if name == "A" else styles[k % 4],
                label=label, zorder=3 if name == "A" else 2)
    ax.set(xlabel="t [s]", ylabel="water level [m]", title=f"{case.name}: water level at the gauges")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def grading_figure(case, particles):
    """The graded material's sieve curve as asked and as the particles make it (mass passing,
    ``particles.grading``), on a logarithmic size axis."""
    from ..particles.grading import LogNormal, mass_passing
    plt = _pyplot()
    pa = case.particles
    sieve = pa.grading.as_sieve() if isinstance(pa.grading, LogNormal) else pa.grading
    mob = particles["mobile"]
    d = 2.0 * particles["radius"][mob] / pa.coarse_graining
    sizes = np.geomspace(d.min() * 0.99, d.max() * 1.01, 60)
    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.semilogx(np.asarray(sieve.sizes) * 1e3, np.asarray(sieve.passing) * 100, "ko-", ms=4, label="the case's grading")
    ax.semilogx(sizes * 1e3, mass_passing(d, particles["density"][mob], sizes) * 100, "C1-",
                label=f"the {mob.sum():,} particles drawn")
    ax.set(xlabel="grain diameter [mm]", ylabel="mass passing [%]", ylim=(0, 100),
           title=f"{case.name}: grading by mass")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return fig


def deposit_figure(case, particles, top=None):
    """The deposit's thickness profile at the end with its threshold, width and height marked,
    of the particles at or below ``top`` [m] (the deposit probe's bound: the still water), as the
    summary counts them; a figure that says so when none has reached the bed."""
    from ..diagnostics.deposit import deposit_metrics, deposit_profile
    plt = _pyplot()
    lo, hi = np.asarray(case.domain.lower), np.asarray(case.domain.upper)
    live = particles["mobile"] & ~particles["lost"]
    if not live.any():
        return None
    if top is not None:
        live &= particles["pos"][:, 1] <= top
        if not live.any():
            fig, ax = plt.subplots(figsize=(7, 3.2))
            below = f"below y = {top:.3g} m " if math.isfinite(top) else ""     # a summary that did not name it
            ax.set(xlabel="x [m]", ylabel="bed thickness [m]", xlim=(lo[0], hi[0]),
                   title=f"{case.name}: no deposit yet (no bead {below}at the end)")
            return fig
    d = 2.0 * float(particles["radius"][live].max())
    bin_w, thick = case.deposit.bin_width or d, case.deposit.min_thickness or d
    pos, r = particles["pos"][live], particles["radius"][live]
    x, h = deposit_profile(pos[:, 0], pos[:, 1], r, case.deposit.floor_y, bin_w, (lo[0], hi[0]))
    m = deposit_metrics(pos[:, 0], pos[:, 1], r, case.deposit.floor_y, bin_w, thick, (lo[0], hi[0]))
    fig, ax = plt.subplots(figsize=(9, 3.2))
    ax.step(x, h, where="mid", color="sienna", label="bed thickness")
    ax.axhline(thick, color="grey", lw=0.8, ls="--", label=f"threshold of the width ({1e3 * thick:.3g} mm)")
    over = np.flatnonzero(h >= thick)
    if len(over):
        x0, x1 = x[over[0]] - 0.5 * bin_w, x[over[-1]] + 0.5 * bin_w
        ax.annotate("", (x0, -0.08 * h.max()), (x1, -0.08 * h.max()), annotation_clip=False,
                    arrowprops=dict(arrowstyle="<->", color="k", lw=0.8))
        ax.text(0.5 * (x0 + x1), -0.16 * h.max(), f"width {m['width_m']:.3f} m", ha="center", va="top", fontsize=8)
        k = int(np.argmax(h))
        ax.annotate(f"height {m['height_m']:.3f} m", (x[k], h[k]), (x[k] + 0.05 * (hi[0] - lo[0]), h[k]),
                    fontsize=8, arrowprops=dict(arrowstyle="->", lw=0.6))
    ref = case.deposit.reference_width
    if ref:
        c = m["centroid_x_m"]
        ax.plot([c - 0.5 * ref, c + 0.5 * ref], [-0.3 * h.max()] * 2, color="C3", lw=2.0,
                label=f"measured width {ref:g} m (deposit.reference_width)")
    ax.set(xlabel="x [m]", ylabel="bed thickness [m]", ylim=(-0.38 * max(h.max(), thick), 1.15 * max(h.max(), thick)),
           title=f"{case.name}: deposit at the end (central 90 % within {m['span90_m']:.3f} m)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))      # beside: the profile fills the axes
    return fig


def martin_moyce_table2():
    """Martin & Moyce (1952), Table 2 (n^2 = 2): (T, Z) of the surge front, shipped beside the
    cases (``cases/data/mm1952_front_table2.csv``, its sources in its header)."""
    from importlib.resources import files
    path = files("dumpflow") / "cases" / "data" / "mm1952_front_table2.csv"
    rows = [ln.split(",") for ln in path.read_text().splitlines() if ln and not ln.startswith(("#", "T_"))]
    return np.array([[float(r[0]), float(r[1])] for r in rows])


def front_figure(case, table):
    """The surge front Z = x/a against T = t sqrt(2 g / a) beside Martin & Moyce's Table 2."""
    plt = _pyplot()
    a = case.dam_break.column_width
    T = table["t_s"] * np.sqrt(2.0 * abs(case.gravity[1]) / a)
    mm = martin_moyce_table2()
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(T, table["front_x_m"] / a, color="C0", label=f"{case.name} (a = {a:g} m)")
    ax.plot(mm[:, 0], mm[:, 1], "ks", ms=4, mfc="none", label="Martin & Moyce (1952), Table 2")
    ax.set(xlabel="T = t (2 g / a)$^{1/2}$ [-]", ylabel="Z = x$_{front}$ / a [-]",
           title=f"{case.name}: surge front against the experiment", xlim=(0, max(T[-1], mm[-1, 0]) * 1.02))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def sloshing_figure(case, table):
    """The free surface at the first gauge about the still level, its zero-crossing period and
    linear theory's (``diagnostics.free_surface``)."""
    from ..diagnostics.free_surface import linear_sloshing_period, zero_crossing_period
    plt = _pyplot()
    level, mode = case.sloshing_mode()
    g = case.all_gauges()[0]
    (flo, fhi) = case.fluid_box()
    eta = table[f"gauge_{g.name}_m"] - level
    period, n = zero_crossing_period(table["t_s"], eta)
    theory = linear_sloshing_period(fhi[0] - flo[0], level - flo[1], mode, abs(case.gravity[1]))
    fig, ax = plt.subplots(figsize=(7, 3.3))
    ax.plot(table["t_s"], 1e3 * eta, color="C0", label=f"gauge {g.name} (x = {g.x:+.3f} m)")
    ax.axhline(0.0, color="grey", lw=0.6)
    found = f"period {period:.4f} s over {n} periods" if n else "fewer than two zero crossings"
    ax.set(xlabel="t [s]", ylabel="surface above the still level [mm]",
           title=f"{case.name}: mode {mode}, {found}; linear theory {theory:.4f} s")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig
