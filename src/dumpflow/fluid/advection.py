"""Advection schemes: the value a face carries, from the upwind side.

Every advected quantity phi (a velocity component on its staggered control
volume, k, epsilon) uses the same form,

    (u . grad) phi  =  1/V [ sum_f A_f U_f phi_f  -  phi_P sum_f A_f U_f ],

which is the non-conservative derivative written with face fluxes, so that it
is exact for a uniform phi.  The scheme chooses phi_f from the upwind value
phi_U, the one further upwind phi_UU and the downwind phi_D:

* ``upwind``   phi_f = phi_U: first order, as in the paper; bounded, diffusive.
* ``tvd``      phi_f = phi_U + psi(r)/2 (phi_D - phi_U),  r = (phi_U - phi_UU)/(phi_D - phi_U),
  a flux limiter psi (van Leer 1974; minmod; superbee, Roe 1985): second order
  where the field is smooth, bounded (TVD, Sweby 1984) at jumps.

A scheme object gives a parameter namedtuple whose *type* selects the
pointwise function in the compiled kernels (``_numba.law_dispatcher``).
"""
from __future__ import annotations

from collections import namedtuple
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from .._numba import law_dispatcher, njit

UpwindParams = namedtuple("UpwindParams", ["order"])
VanLeerParams = namedtuple("VanLeerParams", ["order"])
MinmodParams = namedtuple("MinmodParams", ["order"])
SuperbeeParams = namedtuple("SuperbeeParams", ["order"])


@njit
def upwind_value(params, uu, u, d):
    """First-order upwind: phi_f = phi_U."""
    return u


@njit
def _ratio(uu, u, d):
    den = d - u
    if den == 0.0:
        return 0.0, 0.0
    return (u - uu) / den, den


@njit
def van_leer_value(params, uu, u, d):
    """psi(r) = (r + |r|) / (1 + |r|)  (van Leer 1974)."""
    r, den = _ratio(uu, u, d)
    return u + 0.5 * (r + abs(r)) / (1.0 + abs(r)) * den


@njit
def minmod_value(params, uu, u, d):
    """psi(r) = max(0, min(1, r))."""
    r, den = _ratio(uu, u, d)
    return u + 0.5 * max(0.0, min(1.0, r)) * den


@njit
def superbee_value(params, uu, u, d):
    """psi(r) = max(0, min(2r, 1), min(r, 2))  (Roe 1985)."""
    r, den = _ratio(uu, u, d)
    return u + 0.5 * max(0.0, min(2.0 * r, 1.0), min(r, 2.0)) * den


face_value = law_dispatcher("face_value", 3, {
    UpwindParams: upwind_value, VanLeerParams: van_leer_value,
    MinmodParams: minmod_value, SuperbeeParams: superbee_value,
})


class Upwind(BaseModel):
    """First-order upwind advection (the paper's scheme)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["upwind"] = "upwind"

    def params(self):
        return UpwindParams(1)


class TVD(BaseModel):
    """Bounded second-order advection with a flux limiter."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["tvd"] = "tvd"
    limiter: Literal["van-leer", "minmod", "superbee"] = Field("van-leer", description="the TVD flux limiter")

    def params(self):
        return {"van-leer": VanLeerParams, "minmod": MinmodParams, "superbee": SuperbeeParams}[self.limiter](2)


@njit
def scalar_advection(params, phi, vel, ga, out):
    """out[P] = (u . grad) phi at every fluid cell (ghosts of phi filled; ``ga`` the grid's
    ``GridArrays``)."""
    u0, u1, u2 = vel
    area0, area1, area2 = ga.area
    volume, fluid = ga.volume, ga.fluid
    nx, ny, nz = ga.n
    gx, gy, gz = ga.g
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                I, J, K = i + gx, j + gy, k + gz
                if not fluid[I, J, K]:
                    out[I, J, K] = 0.0
                    continue
                P = phi[I, J, K]
                s = 0.0
                q = 0.0
                # x faces
                for side in range(2):
                    Fi = I + side
                    U = u0[Fi, J, K]
                    A = area0[Fi, J, K]
                    if U > 0.0:
                        v = face_value(params, phi[Fi - 2, J, K], phi[Fi - 1, J, K], phi[Fi, J, K])
                    else:
                        v = face_value(params, phi[min(Fi + 1, phi.shape[0] - 1), J, K], phi[Fi, J, K],
                                       phi[Fi - 1, J, K])
                    sgn = 1.0 if side == 1 else -1.0
                    s += sgn * A * U * v
                    q += sgn * A * U
                for side in range(2):
                    Fj = J + side
                    U = u1[I, Fj, K]
                    A = area1[I, Fj, K]
                    if U > 0.0:
                        v = face_value(params, phi[I, Fj - 2, K], phi[I, Fj - 1, K], phi[I, Fj, K])
                    else:
                        v = face_value(params, phi[I, min(Fj + 1, phi.shape[1] - 1), K], phi[I, Fj, K],
                                       phi[I, Fj - 1, K])
                    sgn = 1.0 if side == 1 else -1.0
                    s += sgn * A * U * v
                    q += sgn * A * U
                if gz > 0:
                    for side in range(2):
                        Fk = K + side
                        U = u2[I, J, Fk]
                        A = area2[I, J, Fk]
                        if U > 0.0:
                            v = face_value(params, phi[I, J, Fk - 2], phi[I, J, Fk - 1], phi[I, J, Fk])
                        else:
                            v = face_value(params, phi[I, J, min(Fk + 1, phi.shape[2] - 1)], phi[I, J, Fk],
                                           phi[I, J, Fk - 1])
                        sgn = 1.0 if side == 1 else -1.0
                        s += sgn * A * U * v
                        q += sgn * A * U
                out[I, J, K] = (s - P * q) / volume[I, J, K]
