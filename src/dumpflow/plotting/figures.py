"""Figures in the manner of the paper (SPEC §6), written as PNG files:

* ``snapshot_T.png``      water (F), beads and markers at each snapshot time (Fig. 3)
* ``gauges.png``          water level at every gauge against time, A emphasised (Fig. 4)
* ``vectors_T.png``       water velocity vectors with the beads (Fig. 5)
* ``contact_forces_T.png`` beads coloured by the magnitude of their contact force (Fig. 6)
* ``deposit.png``         the deposit's thickness profile at the end, with its width and height
* ``animation.mp4``       water and beads over time, with ``output.animation_interval``
                          (``animation.gif`` with ``output.animation_format = "gif"``)
All lengths in m, times in s.  Drawing uses the non-interactive Agg backend
and each file is written atomically.
"""
from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np

from ..output.files import write_atomic


def _save(fig, path: Path) -> None:
    # a tight layout fits the labels in one drawing; bbox_inches="tight" drew every
    # figure twice (hopper snapshot: 140 -> 110 ms)
    if fig.get_layout_engine() is None:
        fig.set_layout_engine("tight")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    write_atomic(path, buf.getvalue())


def _water(ax, snap):
    if "water_fraction" not in snap:
        return
    X, Y = np.meshgrid(snap["x_faces"], snap["y_faces"], indexing="ij")
    ax.pcolormesh(X, Y, snap["water_fraction"], cmap="Blues", vmin=0, vmax=1.4, shading="flat")


def _beads(ax, snap, color="sienna", size=4):
    if "particles" not in snap:
        return
    p, mob = snap["particles"], snap["mobile"]
    ax.scatter(p[mob, 0], p[mob, 1], s=size, c=color, lw=0)
    ax.scatter(p[~mob, 0], p[~mob, 1], s=size, c="k", lw=0)


def write_animation(path: Path, case, frames) -> Path:
    """figures/animation.mp4 (H.264 through imageio-ffmpeg, which ships its own ffmpeg) or,
    with ``output.animation_format = "gif"``, animation.gif (Pillow): water and beads over
    time, 10 frames per second; ``path`` names the folder and stem, the suffix follows the format.

    The axes, ticks and labels are drawn once; each frame only updates the water's
    mesh, the beads' positions and the title and redraws those artists over the saved
    background (blitting).  Redrawing the whole figure per frame, ticks and text
    included, took 8.8 s for the 51 frames of the 2D hopper, ~100 ms a frame.
    """
    import matplotlib.pyplot as plt
    lo, hi = np.asarray(case.domain.lower), np.asarray(case.domain.upper)
    fig, ax = plt.subplots(figsize=(8, 3.4))
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), xlabel="x [m]", ylabel="y [m]")
    ax.set_aspect("equal")
    first = frames[0]
    moving = []
    if "water_fraction" in first:
        X, Y = np.meshgrid(first["x_faces"], first["y_faces"], indexing="ij")
        water = ax.pcolormesh(X, Y, first["water_fraction"], cmap="Blues", vmin=0, vmax=1.4, shading="flat",
                              animated=True)
        moving.append(water)
    if "particles" in first:
        beads = ax.scatter([], [], s=3, c="sienna", lw=0, animated=True)
        fixed = ax.scatter([], [], s=3, c="k", lw=0, animated=True)
        moving += [beads, fixed]
    title = ax.set_title(" ", animated=True)
    moving.append(title)
    fig.tight_layout()
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    images = []
    for fr in frames:
        fig.canvas.restore_region(background)
        if "water_fraction" in fr:
            water.set_array(fr["water_fraction"])
        if "particles" in fr:
            p, mob = fr["particles"], fr["mobile"]
            beads.set_offsets(p[mob, :2])
            fixed.set_offsets(p[~mob, :2])
        title.set_text(f"{case.name}, t = {fr['t']:.2f} s")
        for art in moving:
            ax.draw_artist(art)
        fig.canvas.blit(fig.bbox)
        images.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
    plt.close(fig)
    fmt = case.output.animation_format
    path = Path(path).with_suffix("." + fmt)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.{fmt}")
    try:
        (_write_mp4 if fmt == "mp4" else _write_gif)(tmp, images)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def _write_mp4(path: Path, images: list) -> None:
    """H.264 in yuv420p (what every player reads), the frame padded to even sizes with white."""
    import imageio_ffmpeg
    h, w = images[0].shape[:2]
    H, W = h + h % 2, w + w % 2
    writer = imageio_ffmpeg.write_frames(str(path), (W, H), fps=10, codec="libx264", pix_fmt_out="yuv420p",
                                         quality=8, macro_block_size=1, ffmpeg_log_level="error")
    writer.send(None)
    try:
        for im in images:
            if (H, W) != (h, w):
                im = np.pad(im, ((0, H - h), (0, W - w), (0, 0)), constant_values=255)
            writer.send(np.ascontiguousarray(im))
    finally:
        writer.close()


def _write_gif(path: Path, images: list) -> None:
    from PIL import Image
    pics = [Image.fromarray(im) for im in images]
    # one palette for every frame (from the first, middle and last: the colours do not
    # change): mapping a frame onto it is ~10x faster than quantising each frame afresh
    # (1.0 s of 2.2 s for the hopper's 51 frames) and the colours do not flicker
    picks = [pics[0], pics[len(pics) // 2], pics[-1]]
    strip = Image.new("RGB", (picks[0].width, picks[0].height * len(picks)))
    for k, im in enumerate(picks):
        strip.paste(im, (0, k * im.height))
    palette = strip.quantize(colors=255)
    frames_p = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in pics]
    frames_p[0].save(path, format="GIF", save_all=True, append_images=frames_p[1:], duration=100, loop=0)


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def write_figures(folder, case, header, rows, snapshots, particles, frames=()) -> list[Path]:
    """Every figure of a run: those of each snapshot, then those of the whole run."""
    written = []
    for snap in snapshots:
        written += snapshot_figures(folder, case, snap)
    return written + run_figures(folder, case, header, rows, particles, frames)


def snapshot_figures(folder, case, snap) -> list[Path]:
    """The figures of one snapshot: water, beads and markers; velocity vectors; contact forces."""
    plt = _pyplot()
    folder = Path(folder)
    written = []
    lo, hi = np.asarray(case.domain.lower), np.asarray(case.domain.upper)
    aspect = dict(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), xlabel="x [m]", ylabel="y [m]")
    t = snap["t"]
    tag = f"{t:.2f}"
    if t in case.output.snapshot_times or not case.output.snapshot_times:
        fig, ax = plt.subplots(figsize=(9, 3.6))
        _water(ax, snap)
        if "markers" in snap:
            m = snap["markers"]
            ax.scatter(m[:, 0], m[:, 1], s=0.05, c="navy", lw=0, alpha=0.5)
        _beads(ax, snap)
        ax.set(title=f"{case.name}: water, beads and markers, t = {tag} s", **aspect)
        ax.set_aspect("equal")
        _save(fig, folder / f"snapshot_{tag}.png")
        plt.close(fig)
        written.append(folder / f"snapshot_{tag}.png")
        if "velocity" in snap:
            fig, ax = plt.subplots(figsize=(9, 3.6))
            _water(ax, snap)
            xc = 0.5 * (snap["x_faces"][1:] + snap["x_faces"][:-1])
            yc = 0.5 * (snap["y_faces"][1:] + snap["y_faces"][:-1])
            X, Y = np.meshgrid(xc, yc, indexing="ij")
            v = snap["velocity"]
            wet = snap["water_fraction"] > 0.5
            step = max(1, len(xc) // 45)
            sl = (slice(None, None, step), slice(None, None, step))
            ax.quiver(X[sl][wet[sl]], Y[sl][wet[sl]], v[..., 0][sl][wet[sl]], v[..., 1][sl][wet[sl]],
                      scale=8, width=0.0015, color="k")
            _beads(ax, snap, size=3)
            ax.set(title=f"{case.name}: water velocity [m/s] with the beads, t = {tag} s", **aspect)
            ax.set_aspect("equal")
            _save(fig, folder / f"vectors_{tag}.png")
            plt.close(fig)
            written.append(folder / f"vectors_{tag}.png")
    if t in case.output.contact_force_times and "contact_force" in snap:
        fig, ax = plt.subplots(figsize=(9, 3.6))
        _water(ax, snap)
        p, mob, f = snap["particles"], snap["mobile"], snap["contact_force"]
        sc = ax.scatter(p[mob, 0], p[mob, 1], s=6, c=f[mob], cmap="inferno_r", lw=0,
                        vmin=0, vmax=max(float(f[mob].max()), 1e-12))
        fig.colorbar(sc, ax=ax, label="contact force [N]")
        ax.set(title=f"{case.name}: bead contact forces, t = {tag} s", **aspect)
        ax.set_aspect("equal")
        _save(fig, folder / f"contact_forces_{tag}.png")
        plt.close(fig)
        written.append(folder / f"contact_forces_{tag}.png")
    return written


def run_figures(folder, case, header, rows, particles, frames=()) -> list[Path]:
    """The figures of the whole run: gauges, the deposit profile, the animation."""
    plt = _pyplot()
    folder = Path(folder)
    written = []
    rows = np.asarray(rows, float) if rows else np.zeros((0, len(header)))
    lo, hi = np.asarray(case.domain.lower), np.asarray(case.domain.upper)
    gauges = [i for i, h in enumerate(header) if h.startswith("gauge_")]
    if gauges and len(rows):
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for i in gauges:
            name = header[i][6:-2]
            ax.plot(rows[:, 0], rows[:, i], lw=2.5 if name == "A" else 1.0, label=name)
        ax.set(xlabel="t [s]", ylabel="water level [m]", title=f"{case.name}: water level at the gauges")
        ax.legend(fontsize=8)
        _save(fig, folder / "gauges.png")
        plt.close(fig)
        written.append(folder / "gauges.png")
    if particles is not None and "deposit" in case.metrics and case.deposit is not None:
        from ..diagnostics.deposit import deposit_profile as thickness_profile
        live = particles["mobile"] & ~particles["lost"]
        if live.any():
            d = 2.0 * float(particles["radius"][live].max())
            x, h = thickness_profile(particles["pos"][live, 0], particles["pos"][live, 1], particles["radius"][live],
                                     case.deposit.floor_y, case.deposit.bin_width or d, (lo[0], hi[0]))
            fig, ax = plt.subplots(figsize=(7, 3))
            ax.step(x, h, where="mid", color="sienna")
            ax.axhline(case.deposit.min_thickness or d, color="grey", lw=0.8, ls="--")
            ax.set(xlabel="x [m]", ylabel="bed thickness [m]", title=f"{case.name}: deposit profile at the end")
            _save(fig, folder / "deposit.png")
            plt.close(fig)
            written.append(folder / "deposit.png")
    if len(frames) > 1:
        written.append(write_animation(folder / "animation", case, list(frames)))
    return written
