"""Insertion: fill a region with N non-overlapping spheres.

Random sequential addition (deterministic for a given seed): candidate
centres are drawn uniformly in the region shrunk by the radius and kept when
they overlap neither an earlier sphere, a fixed particle nor a wall.  It
jams near a solid fraction of 0.38 in 3D (0.55 areal in 2D); denser packs are
made by letting the inserted spheres settle (``Simulation.settle``).
"""
from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from .._numba import njit
from ..errors import DumpflowError
from .walls import check_box_order, wall_arrays, wall_direction

Vec3 = tuple[float, float, float]


class RandomFill(BaseModel):
    """Random non-overlapping spheres in the box ``lower``..``upper`` [m]
    (a flat axis, lower == upper, puts every centre on that plane)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)
    type: Literal["random"] = "random"
    lower: Vec3 = Field(..., description="lower corner of the box the centres are drawn in [m]")
    upper: Vec3 = Field(..., description="upper corner of that box [m]")
    seed: int = Field(12345, ge=0, lt=2 ** 63, description="random seed; the same seed gives the same pack")
    max_attempts: int = Field(2000, gt=0, description="candidate draws per sphere before giving up")

    @model_validator(mode="after")
    def _order(self):
        check_box_order(self.lower, self.upper, "insertion region")
        return self


def random_fill(spec: RandomFill, count: int, radius, walls=(), fixed_pos=None,
                fixed_radius=None, label: str = "particles.insertion") -> np.ndarray:
    """Centres [m] of ``count`` spheres of ``radius`` [m] (one, or one per sphere) placed per ``spec``."""
    radii = np.broadcast_to(np.asarray(radius, float), (count,))
    radius = float(radii.max()) if count else float(np.max(radius))
    lo = np.asarray(spec.lower, float)
    hi = np.asarray(spec.upper, float)
    flat = hi == lo
    lo_c = np.where(flat, lo, lo + radius)
    hi_c = np.where(flat, hi, hi - radius)
    if np.any(hi_c < lo_c):
        raise DumpflowError(f"{label}: the region {spec.lower}..{spec.upper} is narrower than one "
                            f"particle diameter ({2 * radius} m) in some direction; enlarge it")
    wa, names = wall_arrays(walls)
    # the region itself must lie on the particle side of every wall
    corners = np.array(np.meshgrid(*[[lo_c[a], hi_c[a]] for a in range(3)])).reshape(3, -1).T
    for c in corners:
        for w in range(len(wa.kind)):
            *_, dist = _wall_dir(wa, w, c)
            if wa.kind[w] == 0 and dist < radius * (1 - 1e-9):
                raise DumpflowError(
                    f"{label}: the region {spec.lower}..{spec.upper} reaches through wall "
                    f"{names[w] or w} (plane through {tuple(wa.point[w])}, normal {tuple(wa.normal[w])}); "
                    "particles inserted there would overlap it. Move the region inside the walls")
    rng = np.random.default_rng(spec.seed)
    grid: dict[tuple, list[int]] = {}
    others = []  # (centre, radius) of fixed particles, binned in the same grid
    if fixed_pos is not None and len(fixed_pos):
        for x, r in zip(fixed_pos, fixed_radius):
            others.append((np.asarray(x), float(r)))
    reach = max([radius] + [r for _, r in others])
    cell = radius + reach
    fixed_grid: dict[tuple, list[int]] = {}
    for k, (x, _) in enumerate(others):
        fixed_grid.setdefault(tuple(np.floor(x / cell).astype(int)), []).append(k)
    pts = np.empty((count, 3))
    span = hi_c - lo_c
    same = bool(np.all(radii == radius))
    d2min = (2.0 * radius) ** 2
    for n in range(count):
        rn = radii[n]
        for _ in range(spec.max_attempts):
            x = lo_c + rng.random(3) * span
            key = tuple(np.floor(x / cell).astype(int))
            ok = True
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    for dz in (-1, 0, 1):
                        k2 = (key[0] + dx, key[1] + dy, key[2] + dz)
                        for m in grid.get(k2, ()):
                            if np.dot(pts[m] - x, pts[m] - x) < (d2min if same else (rn + radii[m]) ** 2):
                                ok = False
                                break
                        for m in fixed_grid.get(k2, ()):
                            xo, ro = others[m]
                            if np.dot(xo - x, xo - x) < (rn + ro) ** 2:
                                ok = False
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok and _walls_clear(wa, x, rn):
                pts[n] = x
                grid.setdefault(key, []).append(n)
                break
        else:
            vol = np.prod(np.where(flat, 1.0, hi - lo))
            unit = "m^2" if flat.sum() == 1 else "m^3"
            raise DumpflowError(
                f"{label}: only {n} of {count} particles of diameter {2 * rn:.4g} m fit in the region "
                f"{spec.lower}..{spec.upper} ({vol:.4g} {unit}) by random insertion; enlarge the region "
                f"or lower particles.count")
    return pts


def _wall_dir(wa, w, x):
    return wall_direction(w, wa, float(x[0]), float(x[1]), float(x[2]))


def _walls_clear(wa, x, r):
    for w in range(len(wa.kind)):
        *_, dist = _wall_dir(wa, w, x)
        if dist < r:
            return False
    return True


class LatticeFill(BaseModel):
    """Spheres on a cubic lattice in the box ``lower``..``upper`` [m], filled from the bottom (low
    y) up, each centre moved by a random ``jitter`` within the gap so that no two touch: the
    insertion for large counts (a million spheres in seconds; random insertion draws one sphere
    at a time).  Lattice points that would overlap a wall or a fixed particle are skipped."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)
    type: Literal["lattice"] = "lattice"
    lower: Vec3 = Field(..., description="lower corner of the box the centres are placed in [m]")
    upper: Vec3 = Field(..., description="upper corner of that box [m]")
    spacing: float | None = Field(None, gt=0, description="lattice spacing [m]; default 1.05 x the largest diameter")
    jitter: float = Field(0.5, ge=0, le=1, description="random shift of each centre, as a fraction of the gap [-]")
    seed: int = Field(12345, ge=0, lt=2 ** 63, description="random seed of the jitter")

    @model_validator(mode="after")
    def _order(self):
        check_box_order(self.lower, self.upper, "insertion region")
        return self


def lattice_fill(spec: LatticeFill, count: int, radius, walls=(), fixed_pos=None, fixed_radius=None,
                 label: str = "particles.insertion") -> np.ndarray:
    """Centres [m] of ``count`` spheres on the lattice of ``spec`` (see ``LatticeFill``)."""
    radii = np.broadcast_to(np.asarray(radius, float), (count,))
    rmax = float(radii.max())
    a = spec.spacing if spec.spacing is not None else 2.1 * rmax
    if a < 2.0 * rmax:
        raise DumpflowError(f"{label}.spacing = {a:g} m is less than the largest diameter {2 * rmax:g} m: "
                            f"spheres would overlap")
    lo, hi = np.asarray(spec.lower, float), np.asarray(spec.upper, float)
    # a sphere per lattice cell of side a, at its centre: jittered by at most (a - 2 r) / 2 it
    # stays inside its cell, so inside the box and clear of its neighbours
    axes = []
    for d in range(3):
        if hi[d] == lo[d]:
            axes.append(np.array([lo[d]]))
        else:
            n = int(np.floor((hi[d] - lo[d]) / a + 1e-9))
            axes.append(lo[d] + a * (0.5 + np.arange(max(n, 0))))
    # bottom up: y slowest... so that a partial fill is a bed, not a wall of spheres
    Y, X, Z = np.meshgrid(axes[1], axes[0], axes[2], indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)
    wa, _ = wall_arrays(walls)
    fp = np.zeros((0, 3)) if fixed_pos is None else np.asarray(fixed_pos, float).reshape(-1, 3)
    fr = np.zeros(0) if fixed_radius is None else np.asarray(fixed_radius, float)
    free = _lattice_clear(pts, 0.5 * a, wa, fp, fr)          # clear with the jitter's room
    pts = pts[free]
    if len(pts) < count:
        raise DumpflowError(f"{label}: the lattice of spacing {a:.4g} m in {spec.lower}..{spec.upper} holds "
                            f"{len(pts):,} spheres clear of the walls, not {count:,}; enlarge the region")
    pts = pts[:count].copy()
    gap = 0.5 * (a - 2.0 * radii) * spec.jitter
    rng = np.random.default_rng(spec.seed)
    flat = hi == lo
    shift = (rng.random((count, 3)) * 2.0 - 1.0) * gap[:, None]
    shift[:, flat] = 0.0
    return pts + shift


@njit
def _lattice_clear(pts, r, walls, fp, fr):
    """Which lattice points are clear of every wall and fixed particle by the radius r."""
    n = pts.shape[0]
    ok = np.ones(n, np.bool_)
    for i in range(n):
        for w in range(walls.kind.shape[0]):
            _, _, _, dist = wall_direction(w, walls, pts[i, 0], pts[i, 1], pts[i, 2])
            if dist < r:
                ok[i] = False
                break
        if not ok[i]:
            continue
        for j in range(fp.shape[0]):
            dx, dy, dz = pts[i, 0] - fp[j, 0], pts[i, 1] - fp[j, 1], pts[i, 2] - fp[j, 2]
            if dx * dx + dy * dy + dz * dz < (r + fr[j]) ** 2:
                ok[i] = False
                break
    return ok


def _spread_bits(v: np.ndarray) -> np.ndarray:
    """The low 21 bits of each v moved to every third bit (bit k -> bit 3 k): one axis of a 3D
    Morton code."""
    v = v.astype(np.uint64) & np.uint64(0x1FFFFF)
    for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                        (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def spatial_order(pos: np.ndarray, cell: float) -> np.ndarray:
    """The order of the centres ``pos`` [m] along a Morton (Z-order) curve through cubes of side
    ``cell`` [m] (the index of the first centre, then the next, ...; stable: centres in one cube
    keep their order).

    The particles are numbered in this order, so that the neighbours of a particle are near it
    in memory too: random insertion numbers them in the order of its draws, and the force
    kernel then reads and writes its partners' entries all over the arrays.  Measured
    (settle-box, 6,100 beads at t = 0.3 s, one thread, interleaved): the force kernel 1,458 ->
    1,197 us a step numbered at insertion this way, 1,179 us renumbered along the curve at that
    instant; so a numbering at insertion keeps most of the gain while the bed settles, and a
    particle keeps its number for the whole run (its rows of every output and checkpoint)."""
    pos = np.asarray(pos, float).reshape(-1, 3)
    if len(pos) == 0:
        return np.zeros(0, np.int64)
    c = np.floor((pos - pos.min(axis=0)) / cell).astype(np.int64)
    key = _spread_bits(c[:, 0]) | (_spread_bits(c[:, 1]) << np.uint64(1)) | (_spread_bits(c[:, 2]) << np.uint64(2))
    return np.argsort(key, kind="stable")


Insertion = Annotated[RandomFill | LatticeFill, Field(discriminator="type")]


def insert(spec, count: int, radius, walls=(), fixed_pos=None, fixed_radius=None) -> np.ndarray:
    """The centres of ``count`` spheres by the insertion ``spec`` (random or lattice)."""
    fill = lattice_fill if isinstance(spec, LatticeFill) else random_fill
    return fill(spec, count, radius, walls, fixed_pos, fixed_radius)
