"""Drag laws: the force a fluid exerts on one particle, F = K (u_f - u_p).

Each law gives K [kg/s] from the local void fraction a, the particle
diameter d and volume V_p, the relative speed |u_f - u_p| and the fluid's
density rho and viscosity mu.  The law is chosen by the type of its
parameter namedtuple (``_numba.law_dispatcher``), so the coupling kernel is
compiled once per law and never branches on it.

* ``ergun-wen-yu`` (SPEC §2; Kawaguchi, Tanaka & Tsuji 1995), the paper's:
      beta = mu (1-a) / (d^2 a^2) [150 (1-a) + 1.75 Re_p]          a <= 0.8  (Ergun)
      beta = 3/4 C_D mu (1-a) / d^2 a^-2.7 Re_p                    a >  0.8  (Wen-Yu)
      Re_p = |u_f - u_p| a d / nu,  C_D = 24/Re_p (1 + 0.15 Re_p^0.687) (Re_p <= 1000), 0.43 above
  per particle K = beta V_p / (1 - a).  The paper prints 0.678; the standard
  Schiller-Naumann exponent 0.687 is used (SPEC §2 says so).
* ``di-felice`` (Di Felice 1994, Int. J. Multiphase Flow 20):
      K = 1/2 C_D rho (pi d^2 / 4) |u_r| a^(2 - chi),  C_D = (0.63 + 4.8 / sqrt(Re))^2,
      chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),  Re = rho a |u_r| d / mu
* ``schiller-naumann``: the isolated sphere, K = 1/2 C_D rho (pi d^2/4) |u_r|,
  Re = rho |u_r| d / mu, void fraction ignored (for single particles).
"""
from __future__ import annotations

import math
from collections import namedtuple
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from .._numba import law_dispatcher, njit

ErgunWenYuParams = namedtuple("ErgunWenYuParams", ["switch"])
DiFeliceParams = namedtuple("DiFeliceParams", ["unused"])
SchillerNaumannParams = namedtuple("SchillerNaumannParams", ["unused"])

RE_MIN = 1e-12


@njit
def schiller_naumann_cd(re):
    """C_D = 24/Re (1 + 0.15 Re^0.687) for Re <= 1000, 0.43 above."""
    if re > 1000.0:
        return 0.43
    return 24.0 / re * (1.0 + 0.15 * re ** 0.687)


@njit
def ergun_wen_yu(params, a, d, vp, rel, mu, rho):
    """K [kg/s] of the Ergun / Wen-Yu switch (SPEC §2)."""
    nu = mu / rho
    re = max(rel * a * d / nu, RE_MIN)
    if a <= params.switch:
        beta = mu * (1.0 - a) / (d * d * a * a) * (150.0 * (1.0 - a) + 1.75 * re)
        return beta * vp / (1.0 - a)
    # Wen-Yu, with beta / (1 - a) written out so that a -> 1 is regular
    return 0.75 * schiller_naumann_cd(re) * mu / (d * d) * a ** -2.7 * re * vp


@njit
def di_felice(params, a, d, vp, rel, mu, rho):
    """K [kg/s] of Di Felice (1994)."""
    re = max(rho * a * rel * d / mu, RE_MIN)
    cd = (0.63 + 4.8 / math.sqrt(re)) ** 2
    chi = 3.7 - 0.65 * math.exp(-0.5 * (1.5 - math.log10(re)) ** 2)
    return 0.5 * cd * rho * 0.25 * math.pi * d * d * rel * a ** (2.0 - chi)


@njit
def schiller_naumann(params, a, d, vp, rel, mu, rho):
    """K [kg/s] of an isolated sphere (void fraction ignored)."""
    re = max(rho * rel * d / mu, RE_MIN)
    return 0.5 * schiller_naumann_cd(re) * rho * 0.25 * math.pi * d * d * rel


drag_coefficient = law_dispatcher("drag_coefficient", 6, {
    ErgunWenYuParams: ergun_wen_yu, DiFeliceParams: di_felice, SchillerNaumannParams: schiller_naumann,
})


class ErgunWenYu(BaseModel):
    """Ergun below ``switch`` void fraction, Wen-Yu above (the paper's law)."""

    model_config = ConfigDict(extra="forbid")
    law: Literal["ergun-wen-yu"] = "ergun-wen-yu"
    switch: float = Field(0.8, gt=0, lt=1, description="void fraction of the Ergun / Wen-Yu switch [-]")

    def params(self):
        return ErgunWenYuParams(self.switch)


class DiFelice(BaseModel):
    """Di Felice (1994)."""

    model_config = ConfigDict(extra="forbid")
    law: Literal["di-felice"] = "di-felice"

    def params(self):
        return DiFeliceParams(0.0)


class SchillerNaumann(BaseModel):
    """An isolated sphere, Schiller & Naumann (1933)."""

    model_config = ConfigDict(extra="forbid")
    law: Literal["schiller-naumann"] = "schiller-naumann"

    def params(self):
        return SchillerNaumannParams(0.0)
