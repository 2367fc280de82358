"""Mixture properties of water and air, at cells and at faces.

Air is a light second fluid rather than a free-surface boundary condition:
one incompressible flow over the whole grid, with

    rho = F rho_w + (1 - F) rho_a,     mu = F mu_w + (1 - F) mu_a     (cells)
    rho_f = theta rho_w + (1 - theta) rho_a                             (faces)

where theta is the water fraction of the segment that joins the two cell
centres across the face, with the water of the two cells stacked along that
segment on the side of the fuller cell (``segment_water_fraction``).  For
equal fractions theta = F; across a surface it puts the density jump where
the VOF says the surface is, so the pressure of a nearly empty cell just
above the water is the air's, not half a cell of water's.  With the plain
mean (rho_P + rho_N)/2 that error, a fraction of rho_w g h that changes from
column to column with the sub-cell surface height, accelerated the air next
to the surface by metres per second squared and made a small sloshing wave
grow (measured: amplitude x4 in 3 periods); with theta it stays bounded.

Why: the hopper case breaks the surface, throws jets, traps air and slams
two water masses together; a two-fluid formulation goes through all of that
with no special cases (no empty-cell velocity extrapolation, no surface
cells to classify) at the price of a pressure system whose coefficients jump
by the density ratio, which the multigrid solver handles.  The same face
density enters the momentum predictor and the projection, which keeps still
water still to the solver tolerance.
"""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from .._numba import njit


class Fluids(BaseModel):
    """Water and air properties [kg/m^3, Pa s] (SPEC §4 defaults)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    water_density: float = Field(1000.0, gt=0, description="water density [kg/m^3]")
    water_viscosity: float = Field(1.0e-3, gt=0, description="water dynamic viscosity [Pa s]")
    air_density: float = Field(1.2, gt=0, description="air density [kg/m^3]")
    air_viscosity: float = Field(1.8e-5, gt=0, description="air dynamic viscosity [Pa s]")


@njit
def mixture_cells(F, rho_w, rho_a, mu_w, mu_a, rho, mu):
    """Cell density and molecular viscosity from the water fraction (ghosts included)."""
    for idx in range(F.size):
        f = min(max(F.flat[idx], 0.0), 1.0)
        rho.flat[idx] = f * rho_w + (1.0 - f) * rho_a
        mu.flat[idx] = f * mu_w + (1.0 - f) * mu_a


@njit
def segment_water_fraction(f_lo, f_hi, w_lo, w_hi):
    """Water fraction of the centre-to-centre segment across a face [-].

    The water of each cell is stacked against the fuller neighbour: if the
    low cell is fuller, its water fills it from the far side and the high
    cell's water lies next to the face, and vice versa.  Equal fractions give
    theta = F.  ``w_lo``, ``w_hi`` are the cell widths along the segment [m].
    """
    f_lo = min(max(f_lo, 0.0), 1.0)
    f_hi = min(max(f_hi, 0.0), 1.0)
    if f_lo >= f_hi:
        wet = min(max(f_lo - 0.5, 0.0), 0.5) * w_lo + min(f_hi, 0.5) * w_hi
    else:
        wet = min(f_lo, 0.5) * w_lo + min(max(f_hi - 0.5, 0.0), 0.5) * w_hi
    return wet / (0.5 * (w_lo + w_hi))


@njit
def face_density(F, d, width, rho_w, rho_a, out):
    """rho_f = theta rho_w + (1 - theta) rho_a on every face of axis d; faces
    of the outermost layer take their one cell's density."""
    sx, sy, sz = F.shape
    di, dj, dk = int(d == 0), int(d == 1), int(d == 2)
    for i in range(sx + di):
        for j in range(sy + dj):
            for k in range(sz + dk):
                il, jl, kl = i - di, j - dj, k - dk
                hi_ok = i < sx and j < sy and k < sz
                lo_ok = il >= 0 and jl >= 0 and kl >= 0
                if hi_ok and lo_ok:
                    c = i if d == 0 else (j if d == 1 else k)
                    th = segment_water_fraction(F[il, jl, kl], F[i, j, k], width[c - 1], width[c])
                elif hi_ok:
                    th = min(max(F[i, j, k], 0.0), 1.0)
                else:
                    th = min(max(F[il, jl, kl], 0.0), 1.0)
                out[i, j, k] = th * rho_w + (1.0 - th) * rho_a


@njit
def face_average(a, d, out):
    """out[face] = mean of the two cells either side along d; faces of the
    outermost layer copy their one cell."""
    sx, sy, sz = a.shape
    di, dj, dk = int(d == 0), int(d == 1), int(d == 2)
    for i in range(sx + di):
        for j in range(sy + dj):
            for k in range(sz + dk):
                il, jl, kl = i - di, j - dj, k - dk
                hi_ok = i < sx and j < sy and k < sz
                lo_ok = il >= 0 and jl >= 0 and kl >= 0
                if hi_ok and lo_ok:
                    out[i, j, k] = 0.5 * (a[i, j, k] + a[il, jl, kl])
                elif hi_ok:
                    out[i, j, k] = a[i, j, k]
                else:
                    out[i, j, k] = a[il, jl, kl]
