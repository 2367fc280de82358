"""``figures/animation.mp4`` (H.264 through imageio-ffmpeg, which ships its own ffmpeg) or, with
``output.animation_format = "gif"``, ``animation.gif`` (Pillow): water and beads over time,
``FPS`` frames a second.

An ``Animation`` is drawn one frame at a time (``add``), each frame sent on to the encoder as it
is drawn, and saved at the end (``save``: the encoder's last frames, then the file put in place
atomically).  So a run's frames are drawn in the figure worker while the run goes on, each as it
is taken (``simulation.writers.AnimationWriter``, through ``draw_frame`` / ``finish``), instead of
all 51 of the 2D hopper's at its end, where they were ~0.8 s of the worker's ~1.9 s after the
run (2026-12-21) and the command waited for them.  ``write_animation`` draws a whole list of
frames at once (``dumpflow redraw``, and a run whose worker was not running).

The axes, ticks and labels are drawn once; each frame only updates the water's mesh, the beads'
positions and the title and redraws those artists over the saved background (blitting).
Redrawing the whole figure per frame, ticks and text included, took 8.8 s for the 51 frames of
the 2D hopper, ~100 ms a frame; blitted, ~16 ms.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

FPS = 10


class Animation:
    """The animation of one run into ``path`` (its folder and stem: the suffix follows
    ``fmt``), of the domain ``lower``..``upper`` [m] (x and y), titled by ``name``; its
    first frame sets the water's grid."""

    def __init__(self, path, name: str, lower, upper, fmt: str, first: dict):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from .artists import beads, water
        self.name, self.fmt = name, fmt
        self.path, self.tmp = _files(path, fmt)
        self.times: list[float] = []        # the frames drawn, in order
        # a figure of its own, not pyplot's: it outlives the worker's other jobs, which close theirs
        fig = Figure(figsize=(8, 3.4))
        FigureCanvasAgg(fig)
        ax = fig.subplots()
        ax.set(xlim=(lower[0], upper[0]), ylim=(lower[1], upper[1]), xlabel="x [m]", ylabel="y [m]")
        ax.set_aspect("equal")
        self.water = water(ax, first, animated=True)
        self.beads, self.fixed = beads(ax, first, size=3, label=False, animated=True) or (None, None)
        self.title = ax.set_title(" ", animated=True)
        self.moving = [a for a in (self.water, self.beads, self.fixed, self.title) if a is not None]
        fig.tight_layout()
        fig.canvas.draw()
        self.fig, self.ax = fig, ax
        self.background = fig.canvas.copy_from_bbox(fig.bbox)
        self._encoder = None                # mp4: ffmpeg, fed frame by frame
        self._images: list = []             # gif: every frame (one palette is chosen from them at the end)

    def add(self, frame: dict) -> None:
        """Draw ``frame`` (``simulation.writers.take_frame``) and hand it to the encoder."""
        canvas = self.fig.canvas
        canvas.restore_region(self.background)
        if self.water is not None:
            self.water.set_array(frame["water_fraction"])
        if self.beads is not None:
            p, mob = frame["particles"], frame["mobile"]
            self.beads.set_offsets(p[mob, :2])
            if self.fixed is not None:
                self.fixed.set_offsets(p[~mob, :2])
        self.title.set_text(f"{self.name}, t = {frame['t']:.2f} s")
        for art in self.moving:
            self.ax.draw_artist(art)
        canvas.blit(self.fig.bbox)
        image = np.asarray(canvas.buffer_rgba())[..., :3]
        if self.fmt == "mp4":
            self._send(image)
        else:
            self._images.append(image.copy())
        self.times.append(float(frame["t"]))

    def _send(self, image) -> None:
        """One frame to ffmpeg: H.264 in yuv420p (what every player reads), the frame padded to
        even sizes with white."""
        h, w = image.shape[:2]
        H, W = h + h % 2, w + w % 2
        if self._encoder is None:
            import imageio_ffmpeg
            self.tmp.parent.mkdir(parents=True, exist_ok=True)
            self._encoder = imageio_ffmpeg.write_frames(str(self.tmp), (W, H), fps=FPS, codec="libx264",
                                                        pix_fmt_out="yuv420p", quality=8, macro_block_size=1,
                                                        ffmpeg_log_level="error")
            self._encoder.send(None)
        if (H, W) != (h, w):
            image = np.pad(image, ((0, H - h), (0, W - w), (0, 0)), constant_values=255)
        self._encoder.send(np.ascontiguousarray(image))

    def save(self) -> Path:
        """The file, complete, in place (atomically); the animation is closed."""
        try:
            if self.fmt == "mp4":
                encoder, self._encoder = self._encoder, None
                encoder.close()
            else:
                self.tmp.parent.mkdir(parents=True, exist_ok=True)
                _write_gif(self.tmp, self._images)
            os.replace(self.tmp, self.path)
        except BaseException:
            self.drop()
            raise
        return self.path

    def drop(self) -> None:
        """Closed without a file (the run failed): the encoder ended, its partial file removed."""
        encoder, self._encoder = self._encoder, None
        if encoder is not None:
            try:
                encoder.close()
            except Exception:
                pass
        self._images = []
        self.tmp.unlink(missing_ok=True)


def _files(path, fmt: str) -> tuple[Path, Path]:
    """(the animation's file, the temporary file it is encoded into) for ``path``'s folder and stem."""
    final = Path(path).with_suffix("." + fmt)
    return final, final.with_name(f".{final.name}.tmp.{fmt}")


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
    frames_p[0].save(path, format="GIF", save_all=True, append_images=frames_p[1:], duration=1000 // FPS, loop=0)


def spec(case) -> tuple:
    """What an animation needs of the case (its name, the domain's x-y box, the format): a few
    numbers to send with each frame, not the whole case."""
    return (case.name, tuple(case.domain.lower[:2]), tuple(case.domain.upper[:2]), case.output.animation_format)


def write_animation(path, case, frames) -> Path:
    """The animation of ``frames`` (in time order) at once; ``path`` names the folder and stem."""
    frames = list(frames)
    anim = Animation(path, *spec(case), frames[0])
    try:
        for fr in frames:
            anim.add(fr)
    except BaseException:
        anim.drop()
        raise
    return anim.save()


# -- one run's animation drawn frame by frame, in the process that draws its figures -------------
_open: dict[str, Animation] = {}
"""The animations being drawn in this process, by the file they are drawn into."""


def draw_frame(path, spec_: tuple, index: int, frame: dict) -> None:
    """Draw frame number ``index`` of the run's animation into ``path``.  Frame 0 starts it
    afresh (a run before into the same folder that never finished is dropped); a frame that
    does not follow the ones drawn here (this process is not the one that drew them) is left
    for ``finish``, which draws every frame it then lacks."""
    key = str(Path(path).resolve())
    anim = _open.get(key)
    if index == 0:
        if anim is not None:
            _open.pop(key).drop()
        anim = _open[key] = Animation(path, *spec_, frame)
    if anim is None or len(anim.times) != index:
        return
    anim.add(frame)


def finish(path, spec_: tuple, frames: list, sent: int) -> Path:
    """Save the run's animation: ``frames`` are all of them, the first ``sent`` handed to
    ``draw_frame`` before; the ones not drawn here are drawn now (all of them where this process
    did not draw those ``sent``: a worker that broke, or was not running then)."""
    key = str(Path(path).resolve())
    anim = _open.pop(key, None)
    if anim is not None and len(anim.times) != sent:
        anim.drop()
        anim = None
    if anim is None:
        anim, sent = Animation(path, *spec_, frames[0]), 0
    try:
        for fr in frames[sent:]:
            anim.add(fr)
    except BaseException:
        anim.drop()
        raise
    return anim.save()


def drop(path, spec_: tuple) -> None:
    """The run's animation abandoned (the run failed): nothing of it is left, not even the
    partial file of a process that drew it and is gone."""
    anim = _open.pop(str(Path(path).resolve()), None)
    if anim is not None:
        anim.drop()
    _files(path, spec_[3])[1].unlink(missing_ok=True)
