"""Where the water starts: regions that set the initial water fraction.

* ``box``   water fills lower..upper [m]; the cell fraction is the exact
  overlap volume.
* ``level`` water up to y = level + amplitude cos(mode pi (x - x0) / L) [m]
  (L the domain's x extent, x0 its left end): still water for amplitude 0,
  the n-th standing sloshing mode otherwise.  The fraction of a cell is the
  area below the surface, by 16 sub-samples per cell width.
Regions add up (a cell covered twice is full, not over-full).
"""
from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field


class _Region(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class WaterBox(_Region):
    """Water filling a box [m]."""

    type: Literal["box"] = "box"
    lower: tuple[float, float, float] = Field(..., description="lower corner of the water [m]")
    upper: tuple[float, float, float] = Field(..., description="upper corner of the water [m]")

    def fraction(self, grid):
        frac = np.ones(grid.n)
        for d in range(3):
            f = grid.faces[d]
            if not grid.active[d]:
                continue
            lo = np.clip(f[:-1], self.lower[d], self.upper[d])
            hi = np.clip(f[1:], self.lower[d], self.upper[d])
            w = (hi - lo) / np.diff(f)
            shp = [1, 1, 1]
            shp[d] = -1
            frac = frac * w.reshape(shp)
        return frac

    def check(self, lower, upper):
        for d, a in enumerate("xyz"):
            if d == 2 and lower[2] == upper[2]:
                continue
            if self.lower[d] >= self.upper[d]:
                raise ValueError(f"water box: lower {a} = {self.lower[d]} must be below upper {a} = {self.upper[d]}")
            if self.lower[d] < lower[d] - 1e-12 or self.upper[d] > upper[d] + 1e-12:
                raise ValueError(f"water box {self.lower}..{self.upper} m reaches outside the fluid domain "
                                 f"{tuple(lower)}..{tuple(upper)} m along {a}")


class WaterLevel(_Region):
    """Water up to a level, optionally with a standing cosine wave [m]."""

    type: Literal["level"] = "level"
    level: float = Field(..., description="mean water level y [m]")
    amplitude: float = Field(0.0, description="surface amplitude of the cosine mode [m]")
    mode: int = Field(1, ge=1, description="sloshing mode number n (n/2 wavelengths across the domain) [-]")

    def surface(self, x, x0, length):
        return self.level + self.amplitude * np.cos(self.mode * math.pi * (x - x0) / length)

    def fraction(self, grid):
        fx, fy = grid.faces[0], grid.faces[1]
        x0, length = fx[0], fx[-1] - fx[0]
        sub = (np.arange(16) + 0.5) / 16
        xs = fx[:-1, None] + np.diff(fx)[:, None] * sub[None, :]           # (nx, 16)
        eta = self.surface(xs, x0, length)
        y_lo, y_hi = fy[:-1], fy[1:]
        f = np.clip((eta[:, :, None] - y_lo[None, None, :]) / (y_hi - y_lo)[None, None, :], 0.0, 1.0).mean(axis=1)
        return np.repeat(f[:, :, None], grid.n[2], axis=2)

    def check(self, lower, upper):
        lo, hi = self.level - abs(self.amplitude), self.level + abs(self.amplitude)
        if lo <= lower[1] or hi > upper[1]:
            raise ValueError(f"water level {self.level} m with amplitude {self.amplitude} m spans y = {lo:g}..{hi:g} m, "
                             f"outside the fluid domain y = {lower[1]:g}..{upper[1]:g} m")


WaterRegion = Annotated[WaterBox | WaterLevel, Field(discriminator="type")]


def initial_water_fraction(regions, grid) -> np.ndarray:
    """F (compact cells) from the water regions; 0 in solid cells."""
    F = np.zeros(grid.n)
    for r in regions:
        F = np.maximum(F, 0.0) + r.fraction(grid)
    F = np.minimum(F, 1.0)
    F[grid.solid] = 0.0
    return F
