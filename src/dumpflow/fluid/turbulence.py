"""Turbulence closures: laminar, and standard k-epsilon with wall functions.

k-epsilon (Launder & Spalding 1974; SPEC §3 constants), in kinematic form
with the mixture viscosity nu = mu / rho:

    Dk/Dt = div[(nu + nu_t/sigma_k) grad k] + P_k - eps
    Deps/Dt = div[(nu + nu_t/sigma_eps) grad eps] + C_1 eps/k P_k - C_2 eps^2/k
    nu_t = C_mu k^2 / eps,      P_k = nu_t S^2,  S^2 = 2 S_ij S_ij

advected with the momentum's scheme and advanced with the sinks implicit
(Patankar), so k and eps stay positive for any step.

Turbulence of the water only: the eddy viscosity is the water's,
mu_t = F rho_water C_mu k^2 / eps (F the water fraction), production is
F P_k, and the initial k and eps fill the water alone.  Run over the whole
mixture, the still air kept the initial nu_t ~ 1e-3 m^2/s (1000 nu) for the
whole run and set the viscous time-step limit there.  Turbulence modulation
by the particles is not included (SPEC §3: the paper names it future work).

Wall functions (smooth-wall log law, u+ = ln(E y+)/kappa, kappa = 0.41,
E = 9.8) in the cells next to a no-slip side: with u_tau = C_mu^1/4 k^1/2
and y+ = u_tau y_P / nu,

    eps_P = u_tau^3 / (kappa y_P),     P_k = tau_w u_tau / (kappa y_P)   (y+ > 11.06),
    nu_wall = nu y+ kappa / ln(E y+)   (the wall shear tau_w = nu_wall U_P / y_P),

the last entering the momentum equation through the ghost viscosity.
Obstacle faces are first-order walls without wall functions.
Initial state (SPEC §3): k0 = k_fraction x 1/2 U_ref^2, eps0 = C_mu^3/4 k0^3/2 / l,
l = length_fraction x the domain's x extent.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .._numba import njit, njit_inline, njit_parallel, prange
from ..grid import NO_SLIP

KAPPA, E_LOG, YPLUS_LAM = 0.41, 9.8, 11.06
K_MIN, EPS_MIN = 1e-12, 1e-14


class Laminar(BaseModel):
    """No turbulence model: mu_t = 0."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["laminar"] = "laminar"

    def initialise(self, state, grid):
        pass

    def eddy_viscosity(self, state, grid, out):
        out[...] = 0.0

    def wall_viscosity(self, state, grid, void_fraction_mu):
        pass

    def transport(self, state, grid, dt, scheme):
        pass


class KEpsilon(BaseModel):
    """Standard k-epsilon with log-law wall functions (SPEC §3)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["k-epsilon"] = "k-epsilon"
    C_mu: float = Field(0.09, gt=0, description="C_mu of nu_t = C_mu k^2 / epsilon (standard k-epsilon) [-]")
    C_1: float = Field(1.44, gt=0, description="C_1 of the epsilon production term [-]")
    C_2: float = Field(1.92, gt=0, description="C_2 of the epsilon destruction term [-]")
    sigma_k: float = Field(1.0, gt=0, description="turbulent Prandtl number of k [-]")
    sigma_eps: float = Field(1.3, gt=0, description="turbulent Prandtl number of epsilon [-]")
    k_fraction: float = Field(0.03, ge=0, description="initial k as a fraction of 1/2 U_ref^2 [-]")
    length_fraction: float = Field(0.01, gt=0, description="initial length scale / domain x extent [-]")
    reference_speed: float | None = Field(None, gt=0, description=(
        "U_ref of the initial k [m/s]; default: sqrt(2 g H), H the domain height"))

    def initialise(self, state, grid):
        u_ref = self.reference_speed
        if u_ref is None:
            u_ref = math.sqrt(2.0 * abs(state.gravity_magnitude) * (grid.upper[1] - grid.lower[1]))
        k0 = max(self.k_fraction * 0.5 * u_ref ** 2, K_MIN)
        ell = self.length_fraction * (grid.upper[0] - grid.lower[0])
        e0 = max(self.C_mu ** 0.75 * k0 ** 1.5 / ell, EPS_MIN)
        water = state.F >= 0.5
        state.k[...] = np.where(water, k0, K_MIN)
        state.eps[...] = np.where(water, e0, max(self.C_mu ** 0.75 * K_MIN ** 1.5 / ell, EPS_MIN))
        state.initial_k, state.initial_eps = k0, e0

    def eddy_viscosity(self, state, grid, out):
        _mu_t(state.k, state.eps, state.F, state.water_density, self.C_mu, out)

    def wall_viscosity(self, state, grid, void_fraction_mu):
        _wall_ghosts(void_fraction_mu, state.k, state.mu, state.rho, state.void_fraction, np.array(grid.g), np.array(grid.n),
                     grid.side_kind, grid.width[0], grid.width[1], grid.width[2], self.C_mu)

    def transport(self, state, grid, dt, scheme):
        from ..grid import fill_scalar_ghosts
        from .advection import scalar_advection
        g, n = np.array(grid.g), np.array(grid.n)
        fill_scalar_ghosts(state.k, g, n)
        fill_scalar_ghosts(state.eps, g, n)
        w = state.work
        ga = grid.arrays()
        scalar_advection(scheme, state.k, state.vel, ga, w["adv_k"])
        scalar_advection(scheme, state.eps, state.vel, ga, w["adv_e"])
        _strain_sq(state.vel, ga, w["s2"])
        _transport(state.k, state.eps, w["adv_k"], w["adv_e"], w["s2"], state.F, state.mu, state.rho, state.vel, ga,
                   dt, self.C_mu, self.C_1, self.C_2, self.sigma_k, self.sigma_eps, w["k_new"], w["e_new"],
                   w["nu"], w["nu_t"])
        state.k[...] = w["k_new"]
        state.eps[...] = w["e_new"]


@njit
def _mu_t(k, eps, F, rho_w, C_mu, out):
    """mu_t = F rho_w C_mu k^2 / eps [Pa s]: the water's eddy viscosity (none in air)."""
    for idx in range(k.size):
        f = min(max(F.flat[idx], 0.0), 1.0)
        out.flat[idx] = f * rho_w * C_mu * k.flat[idx] ** 2 / max(eps.flat[idx], EPS_MIN)


@njit
def log_law_wall(k, nu, y_p, C_mu):
    """(u_tau, y+, nu_wall) of the smooth-wall log law for a wall cell."""
    u_tau = C_mu ** 0.25 * math.sqrt(max(k, 0.0))
    yp = u_tau * y_p / nu
    if yp > YPLUS_LAM:
        return u_tau, yp, nu * yp * KAPPA / math.log(E_LOG * yp)
    return u_tau, yp, nu


@njit
def _wall_ghosts(void_fraction_mu, k, mu, rho, void_fraction, g, n, side_kind, w0, w1, w2, C_mu):
    """Ghost viscosities across no-slip sides so that the wall-edge average is rho nu_wall a [Pa s]."""
    widths = (w0, w1, w2)
    for d in range(3):
        if g[d] == 0:
            continue
        for side in range(2):
            if side_kind[2 * d + side] != NO_SLIP:
                continue
            c = g[d] if side == 0 else g[d] + n[d] - 1
            gh = c - 1 if side == 0 else c + 1
            s = void_fraction_mu.shape
            r1 = s[1] if d == 0 else s[0]
            r2 = s[2] if d != 2 else s[1]
            for a in range(r1):
                for b in range(r2):
                    if d == 0:
                        P, Gh = (c, a, b), (gh, a, b)
                    elif d == 1:
                        P, Gh = (a, c, b), (a, gh, b)
                    else:
                        P, Gh = (a, b, c), (a, b, gh)
                    nu = mu[P] / rho[P]
                    _, _, nu_w = log_law_wall(k[P], nu, 0.5 * widths[d][c], C_mu)
                    mw = rho[P] * nu_w * void_fraction[P]
                    void_fraction_mu[Gh] = max(2.0 * mw - void_fraction_mu[P], 0.0)


@njit
def _strain_sq(vel, ga, out):
    """S^2 = 2 S_ij S_ij at cell centres [1/s^2]."""
    u0, u1, u2 = vel
    w0, w1, w2 = ga.width
    d0, d1, d2 = ga.dist
    nx, ny, nz = ga.n
    gx, gy, gz = ga.g
    for i in range(nx):
        for j in range(ny):
            for k in range(nz):
                I, J, K = i + gx, j + gy, k + gz
                dudx = (u0[I + 1, J, K] - u0[I, J, K]) / w0[I]
                dvdy = (u1[I, J + 1, K] - u1[I, J, K]) / w1[J]
                dwdz = (u2[I, J, K + 1] - u2[I, J, K]) / w2[K]
                uc_yp = 0.5 * (u0[I, J + 1, K] + u0[I + 1, J + 1, K])
                uc_ym = 0.5 * (u0[I, J - 1, K] + u0[I + 1, J - 1, K])
                vc_xp = 0.5 * (u1[I + 1, J, K] + u1[I + 1, J + 1, K])
                vc_xm = 0.5 * (u1[I - 1, J, K] + u1[I - 1, J + 1, K])
                dudy = (uc_yp - uc_ym) / (d1[J] + d1[J + 1])
                dvdx = (vc_xp - vc_xm) / (d0[I] + d0[I + 1])
                s = 2.0 * (dudx ** 2 + dvdy ** 2 + dwdz ** 2) + (dudy + dvdx) ** 2
                if gz > 0:
                    uc_zp = 0.5 * (u0[I, J, K + 1] + u0[I + 1, J, K + 1])
                    uc_zm = 0.5 * (u0[I, J, K - 1] + u0[I + 1, J, K - 1])
                    wc_xp = 0.5 * (u2[I + 1, J, K] + u2[I + 1, J, K + 1])
                    wc_xm = 0.5 * (u2[I - 1, J, K] + u2[I - 1, J, K + 1])
                    vc_zp = 0.5 * (u1[I, J, K + 1] + u1[I, J + 1, K + 1])
                    vc_zm = 0.5 * (u1[I, J, K - 1] + u1[I, J + 1, K - 1])
                    wc_yp = 0.5 * (u2[I, J + 1, K] + u2[I, J + 1, K + 1])
                    wc_ym = 0.5 * (u2[I, J - 1, K] + u2[I, J - 1, K + 1])
                    dudz = (uc_zp - uc_zm) / (d2[K] + d2[K + 1])
                    dwdx = (wc_xp - wc_xm) / (d0[I] + d0[I + 1])
                    dvdz = (vc_zp - vc_zm) / (d2[K] + d2[K + 1])
                    dwdy = (wc_yp - wc_ym) / (d1[J] + d1[J + 1])
                    s += (dudz + dwdx) ** 2 + (dvdz + dwdy) ** 2
                out[I, J, K] = s


@njit
def _diffusivities(k, eps, mu, rho, C_mu, nu_c, nut_c):
    """nu = mu / rho and nu_t = C_mu k^2 / eps [m^2/s] of every cell, ghosts included, as a face
    reads them from its neighbour cell (``_transport``): once a cell, not once for each of its
    six faces (the same operations, so the same bits)."""
    for q in range(k.size):
        r = rho.flat[q]
        nu_c.flat[q] = mu.flat[q] / r if r != 0.0 else 0.0
        nut_c.flat[q] = C_mu * max(k.flat[q], K_MIN) ** 2 / max(eps.flat[q], EPS_MIN)


@njit_inline
def _face(A, F, N, dist, k, eps, kP, eP, nu, nut, nu_c, nut_c, sk, se):
    """The diffusive fluxes of k and eps through the open face F into the cell from its
    neighbour N [m^2/s^3, m^2/s^4 times the volume]: the face's diffusivity the mean of the two
    cells' nu + nu_t / sigma."""
    nuf = 0.5 * (nu + nu_c[N])
    ntf = 0.5 * (nut + nut_c[N])
    return A[F] * (nuf + ntf / sk) * (k[N] - kP) / dist, A[F] * (nuf + ntf / se) * (eps[N] - eP) / dist


@njit_parallel
def _transport(k, eps, adv_k, adv_e, s2, water, mu, rho, vel, ga, dt, C_mu, C_1, C_2, sk, se, k_new, e_new, nu_c, nut_c):
    """k_new, e_new from k, eps one step on (the sinks implicit); ``nu_c``, ``nut_c``: work.
    The six faces of a cell are written out, not looped over with the face's arrays chosen in
    the loop, and the neighbours' diffusivities read from ``_diffusivities``: the kernel on a
    3D dam break of 35,937 cells 0.80-0.88 of the time (one process, alternated), the same
    result to the bit.  Its loop over the first axis is parallel (each cell writes only itself:
    the same bits at any thread count), and compiled so it is faster on one thread too:
    hopper-3d's state 5.1-6.7 -> 2.5-3.1 ms a call (1.4-1.5 ms on two threads), the 2D hopper's
    380-406 -> 272-285 us (three rounds each, one process)."""
    u0, u1, u2 = vel
    a0, a1, a2 = ga.area
    d0, d1, d2 = ga.dist
    o0, o1, o2 = ga.open_face
    w0, w1, w2 = ga.width
    volume, fluid, side_kind, g, n = ga.volume, ga.fluid, ga.side_kind, ga.g, ga.n
    nx, ny, nz = n
    gx, gy, gz = g
    _diffusivities(k, eps, mu, rho, C_mu, nu_c, nut_c)
    k_new[...] = k
    e_new[...] = eps
    for i in prange(nx):
        for j in range(ny):
            for kk in range(nz):
                I, J, K = i + gx, j + gy, kk + gz
                if not fluid[I, J, K]:
                    continue
                kP, eP = max(k[I, J, K], K_MIN), max(eps[I, J, K], EPS_MIN)
                nu = nu_c[I, J, K]
                nut = C_mu * kP * kP / eP
                dk, de = 0.0, 0.0
                # diffusion through open faces (zero flux through walls), the faces in the order
                # x-, y-, z-, x+, y+, z+
                if o0[I, J, K] > 0.0:
                    x, y = _face(a0, (I, J, K), (I - 1, J, K), d0[I], k, eps, kP, eP, nu, nut, nu_c, nut_c, sk, se)
                    dk += x
                    de += y
                if o1[I, J, K] > 0.0:
                    x, y = _face(a1, (I, J, K), (I, J - 1, K), d1[J], k, eps, kP, eP, nu, nut, nu_c, nut_c, sk, se)
                    dk += x
                    de += y
                if gz != 0 and o2[I, J, K] > 0.0:
                    x, y = _face(a2, (I, J, K), (I, J, K - 1), d2[K], k, eps, kP, eP, nu, nut, nu_c, nut_c, sk, se)
                    dk += x
                    de += y
                if o0[I + 1, J, K] > 0.0:
                    x, y = _face(a0, (I + 1, J, K), (I + 1, J, K), d0[I + 1], k, eps, kP, eP, nu, nut, nu_c, nut_c, sk, se)
                    dk += x
                    de += y
                if o1[I, J + 1, K] > 0.0:
                    x, y = _face(a1, (I, J + 1, K), (I, J + 1, K), d1[J + 1], k, eps, kP, eP, nu, nut, nu_c, nut_c, sk, se)
                    dk += x
                    de += y
                if gz != 0 and o2[I, J, K + 1] > 0.0:
                    x, y = _face(a2, (I, J, K + 1), (I, J, K + 1), d2[K + 1], k, eps, kP, eP, nu, nut, nu_c, nut_c, sk, se)
                    dk += x
                    de += y
                V = volume[I, J, K]
                dk /= V
                de /= V
                fw = min(max(water[I, J, K], 0.0), 1.0)      # production in the water only
                Pk = fw * nut * s2[I, J, K]
                # wall cell: log-law production and dissipation next to the nearest no-slip side
                wall_y = 0.0
                wall_speed = 0.0
                for ax in range(2 + int(gz > 0)):
                    c = I if ax == 0 else (J if ax == 1 else K)
                    for side in range(2):
                        edge = g[ax] if side == 0 else g[ax] + n[ax] - 1
                        if c == edge and side_kind[2 * ax + side] == NO_SLIP:
                            y = 0.5 * (w0[c] if ax == 0 else (w1[c] if ax == 1 else w2[c]))
                            if wall_y == 0.0 or y < wall_y:
                                wall_y = y
                                # tangential speed at the centre: the other components
                                sp = 0.0
                                if ax != 0:
                                    sp += (0.5 * (u0[I, J, K] + u0[I + 1, J, K])) ** 2
                                if ax != 1:
                                    sp += (0.5 * (u1[I, J, K] + u1[I, J + 1, K])) ** 2
                                if ax != 2 and gz > 0:
                                    sp += (0.5 * (u2[I, J, K] + u2[I, J, K + 1])) ** 2
                                wall_speed = math.sqrt(sp)
                kn = (kP + dt * (-adv_k[I, J, K] + dk + Pk)) / (1.0 + dt * eP / kP)
                if wall_y > 0.0:
                    u_tau, yp, nu_w = log_law_wall(kP, nu, wall_y, C_mu)
                    if yp > YPLUS_LAM:
                        tau_w = nu_w * wall_speed / wall_y
                        Pk = fw * tau_w * u_tau / (KAPPA * wall_y)
                        kn = (kP + dt * (-adv_k[I, J, K] + dk + Pk)) / (1.0 + dt * eP / kP)
                    k_new[I, J, K] = max(kn, K_MIN)
                    e_new[I, J, K] = max(C_mu ** 0.75 * max(kn, K_MIN) ** 1.5 / (KAPPA * wall_y), EPS_MIN)
                    continue
                en = (eP + dt * (-adv_e[I, J, K] + de + C_1 * eP / kP * Pk)) / (1.0 + dt * C_2 * eP / kP)
                k_new[I, J, K] = max(kn, K_MIN)
                e_new[I, J, K] = max(en, EPS_MIN)
