"""The artists the figures and the animation share: the water fraction on its grid and the
beads (``figures``, ``animation``)."""
from __future__ import annotations

import numpy as np


def water_colours():
    """Blues up to 1/1.4 of its range: F = 1 a clear mid blue (beads and arrows stay visible on it)."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap
    return ListedColormap(colormaps["Blues"](np.linspace(0.0, 1.0 / 1.4, 256)), name="water")


def water(ax, snap, colorbar=False, **kw):
    """The water fraction F on the grid; with ``colorbar``, its scale beside the axes."""
    if "water_fraction" not in snap:
        return None
    X, Y = np.meshgrid(snap["x_faces"], snap["y_faces"], indexing="ij")
    mesh = ax.pcolormesh(X, Y, snap["water_fraction"], shading="flat", cmap=water_colours(), vmin=0.0, vmax=1.0,
                         **kw)
    if colorbar:
        cb = ax.figure.colorbar(mesh, ax=ax, fraction=0.03, pad=0.01, ticks=[0, 0.5, 1])
        cb.set_label("water fraction F [-]")
    return mesh


def beads(ax, snap, color="sienna", size=4, label=True, **kw):
    """The mobile beads and the fixed ones (black): their two scatter artists (the second None
    without fixed beads), or None without particles."""
    if "particles" not in snap:
        return None
    p, mob = snap["particles"], snap["mobile"]
    r = np.asarray(snap.get("radius", np.zeros(len(p))))[mob]
    if label and len(r) and r.max() > 1.01 * r.min():
        # graded material: the beads coloured by their diameter, on a colour bar of their own
        shown = ax.scatter(p[mob, 0], p[mob, 1], s=size, c=2e3 * r, cmap="copper", lw=0, label="beads", **kw)
        ax.figure.colorbar(shown, ax=ax, fraction=0.03, pad=0.01).set_label("bead diameter [mm]")
    else:
        shown = ax.scatter(p[mob, 0], p[mob, 1], s=size, c=color, lw=0, label="beads" if label else None, **kw)
    fixed = None
    if (~mob).any():
        fixed = ax.scatter(p[~mob, 0], p[~mob, 1], s=size, c="k", lw=0,
                           label="fixed particles (door leaves, hull)" if label else None, **kw)
    return shown, fixed
