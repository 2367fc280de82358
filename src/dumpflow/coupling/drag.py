"""Drag laws: the force a fluid exerts on one particle, F = K (u_f - u_p).

Each law gives K [kg/s] from the local void fraction a, the particle
diameter d and volume V_p, the relative speed |u_f - u_p| and the fluid's
density rho and viscosity mu.  The law is chosen by the type of its
parameter namedtuple (``_numba.law_dispatcher``), so the coupling kernel is
compiled once per law and never branches on it.  Every K here is the drag
of "model A" (Zhou et al. 2010, JFM 661; Gidaspow 1994): it goes with the
separate pressure-gradient force -V_p grad P on the particle and a grad P in
the fluid (SPEC eq. 1 and 7), as the coupling uses them.

* ``ergun-wen-yu`` (SPEC §2; Kawaguchi, Tanaka & Tsuji 1995), the paper's:
      beta = mu (1-a) / (d^2 a^2) [150 (1-a) + 1.75 Re_p]          a <= 0.8  (Ergun)
      beta = 3/4 C_D mu (1-a) / d^2 a^-2.7 Re_p                    a >  0.8  (Wen-Yu)
      Re_p = |u_f - u_p| a d / nu,  C_D = 24/Re_p (1 + 0.15 Re_p^0.687) (Re_p <= 1000), 0.43 above
  per particle K = beta V_p / (1 - a).  The paper prints 0.678; the standard
  Schiller-Naumann exponent 0.687 is used (SPEC §2 says so).
  The Ergun branch as printed is the model-B coefficient: beta u_r is Ergun's
  whole pressure gradient, so with -V_p grad P beside it a packed bed gives
  Ergun / a (measured: validation/packed-bed).  ``form = "model-a"`` (the
  default) multiplies the Ergun branch by a (Gidaspow 1994, eq. 5.46 with
  5.49); the Wen-Yu branch as printed is already model A (its hindered
  settling follows Richardson-Zaki with n = 2.35 at high Re) and is kept.
  ``form = "as-printed"`` is SPEC §2 to the letter, to reproduce the paper.
  ``blend = "arctan"`` replaces the jump at the switch by Huilin & Gidaspow's
  (2003, Ind. Eng. Chem. Res. 42) continuous weight
      phi = 1/2 + atan(262.5 (a - switch)) / pi,  K = (1 - phi) K_Ergun + phi K_WenYu
  (262.5 = 150 x 1.75; at a = 0.8 the step jumps K by a factor of ~2).
The default is ``di-felice``: of the laws here it is the one that passes both
checks of a consistent closure (measured, validation/packed-bed and
validation/hindered-settling): a fixed bed at a = 0.4 within 4.3 % of Ergun,
and suspension speeds within 2.7 % of Richardson-Zaki over a = 0.5-0.99
(relative to its own single-bead speed, 0.427 m/s for a 5 mm glass bead,
10 % below Schiller-Naumann's 0.478: Dallavalle's C_D).  ``ergun-wen-yu`` in
model-A form passes the packed bed but, on its Ergun branch, settles 25-47 %
slower than Richardson-Zaki at a = 0.5-0.78: Ergun's fixed-bed law
over-predicts the drag of an expanded suspension (up to 2x).

* ``di-felice`` (Di Felice 1994, Int. J. Multiphase Flow 20):
      K = 1/2 C_D rho (pi d^2 / 4) |u_r| a^(2 - chi),  C_D = (0.63 + 4.8 / sqrt(Re))^2,
      chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2),  Re = rho a |u_r| d / mu
  (model A as published: never rescaled).
* ``schiller-naumann``: the isolated sphere, K = 1/2 C_D rho (pi d^2/4) |u_r|,
  Re = rho |u_r| d / mu, void fraction ignored (for single particles).
"""
from __future__ import annotations

import math
from collections import namedtuple
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from .._numba import law_dispatcher, njit

ErgunWenYuParams = namedtuple("ErgunWenYuParams", ["switch", "ergun_power"])
ErgunWenYuBlendParams = namedtuple("ErgunWenYuBlendParams", ["switch", "ergun_power"])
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
def ergun(a, d, vp, re, mu, ergun_power):
    """K [kg/s] of the Ergun branch, times a^ergun_power (1: model A, 0: as printed)."""
    beta = mu * (1.0 - a) / (d * d * a * a) * (150.0 * (1.0 - a) + 1.75 * re)
    return beta * vp / (1.0 - a) * a ** ergun_power


@njit
def wen_yu(a, d, vp, re, mu):
    """K [kg/s] of Wen-Yu, with beta / (1 - a) written out so that a -> 1 is regular."""
    return 0.75 * schiller_naumann_cd(re) * mu / (d * d) * a ** -2.7 * re * vp


@njit
def ergun_wen_yu(params, a, d, vp, rel, mu, rho):
    """K [kg/s] of the Ergun / Wen-Yu switch (SPEC §2), a step at ``switch``."""
    re = max(rel * a * d * rho / mu, RE_MIN)
    if a <= params.switch:
        return ergun(a, d, vp, re, mu, params.ergun_power)
    return wen_yu(a, d, vp, re, mu)


@njit
def ergun_wen_yu_blend(params, a, d, vp, rel, mu, rho):
    """K [kg/s] of Ergun and Wen-Yu joined by Huilin & Gidaspow's (2003) arctan weight."""
    re = max(rel * a * d * rho / mu, RE_MIN)
    phi = 0.5 + math.atan(262.5 * (a - params.switch)) / math.pi
    k_e = ergun(a, d, vp, re, mu, params.ergun_power) if a < 1.0 else 0.0
    return (1.0 - phi) * k_e + phi * wen_yu(a, d, vp, re, mu)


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


LAWS = {ErgunWenYuParams: ergun_wen_yu, ErgunWenYuBlendParams: ergun_wen_yu_blend,
        DiFeliceParams: di_felice, SchillerNaumannParams: schiller_naumann}

drag_coefficient = law_dispatcher("drag_coefficient", 6, LAWS)
"""K [kg/s] = drag_coefficient(params, a, d, V_p, |u_r|, mu, rho), inside compiled kernels."""


def coefficient(params, a, d, vp, rel, mu, rho) -> float:
    """The same K [kg/s] from Python (checks, closures' own terminal velocities)."""
    return LAWS[type(params)](params, a, d, vp, rel, mu, rho)


class ErgunWenYu(BaseModel):
    """Ergun below ``switch`` void fraction, Wen-Yu above (the paper's law), in
    the consistent model-A form by default."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["ergun-wen-yu"] = "ergun-wen-yu"
    switch: float = Field(0.8, gt=0, lt=1, description="void fraction of the Ergun / Wen-Yu switch [-]")
    form: Literal["model-a", "as-printed"] = Field("model-a", description=(
        "'model-a': the Ergun branch times the void fraction (Gidaspow), consistent with -V_p grad P "
        "and eq. 7 (a packed bed gives Ergun); 'as-printed': SPEC §2 to the letter (gives Ergun / a)"))
    blend: Literal["step", "arctan"] = Field("step", description=(
        "'step': the paper's jump at the switch; 'arctan': Huilin & Gidaspow's (2003) continuous weight"))

    def params(self):
        power = 1.0 if self.form == "model-a" else 0.0
        cls = ErgunWenYuParams if self.blend == "step" else ErgunWenYuBlendParams
        return cls(self.switch, power)


class DiFelice(BaseModel):
    """Di Felice (1994)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["di-felice"] = "di-felice"

    def params(self):
        return DiFeliceParams(0.0)


class SchillerNaumann(BaseModel):
    """An isolated sphere, Schiller & Naumann (1933)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
    type: Literal["schiller-naumann"] = "schiller-naumann"

    def params(self):
        return SchillerNaumannParams(0.0)
