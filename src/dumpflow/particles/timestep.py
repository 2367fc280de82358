"""The DEM time step: stability of the explicit scheme and contact resolution.

For one contact mode (stiffness k, damping c, mass m), with
omega = sqrt(k/m) and damping ratio zeta = c / (2 sqrt(k m)), the
symplectic Euler step of ``integrator.py`` is stable for (Jury criterion on
its 2x2 amplification matrix: trace 2 - 2 zeta a - a^2, det 1 - 2 zeta a)::

    a = omega dt < min( 2 (sqrt(1 + zeta^2) - zeta),  1 / zeta )

The paper's constants are over-damped (zeta ~ 1.6 normal, ~ 2.9 tangential
for bead-bead contacts), so the damping, not the spring, sets the limit.
With the exponential dashpot (``dashpot``) the damping no longer bounds the
step, and the bound is the spring's, taken at zeta = 0: a < 2; with the tangential
one (``exponential-tangential``) the tangential modes' bound is their spring's and the
normal modes keep the explicit bound.
The modes checked are the normal and tangential modes of a bead-bead pair
(reduced mass m/2; tangential with rotation, 2/7 of it) and of a
bead-wall contact (mass m).  A particle in a pack has several contacts
acting on the same degrees of freedom, so the step used is a ``safety``
fraction of the single-contact bound.  The contact period 2 pi sqrt(m/k_n)
must also be resolved by ``steps_per_contact`` steps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


def stability_bound(k: float, c: float, m: float, dashpot_exact: bool = False) -> float:
    """Largest stable dt [s] of one damped contact mode (see module docstring); with
    ``dashpot_exact`` (the exponential dashpot) the spring's alone."""
    omega = math.sqrt(k / m)
    zeta = 0.0 if dashpot_exact else c / (2.0 * math.sqrt(k * m))
    a = 2.0 * (math.sqrt(1.0 + zeta * zeta) - zeta)
    if zeta > 0.0:
        a = min(a, 1.0 / zeta)
    return a / omega


@dataclass(frozen=True)
class TimeStepLimit:
    dt_max: float           # the largest step allowed [s]
    limited_by: str         # which criterion sets it
    dt_stability: float     # single-contact stability bound [s]
    dt_resolution: float    # contact period / steps_per_contact [s]
    contact_period: float   # 2 pi sqrt(m / k_n) of the lightest bead [s]
    damping_ratio_normal: float
    damping_ratio_tangential: float
    safety: float
    modes: dict

    def describe(self) -> str:
        return (f"DEM time step limit {self.dt_max:.3e} s, set by {self.limited_by} "
                f"(single-contact stability bound {self.dt_stability:.3e} s x safety {self.safety}; "
                f"contact period {self.contact_period:.3e} s / resolution -> {self.dt_resolution:.3e} s; "
                f"damping ratios bead-bead normal {self.damping_ratio_normal:.2f}, "
                f"tangential {self.damping_ratio_tangential:.2f})")


def dem_time_step_limit(law, mass: float, radius: float, v_ref: float,
                        safety: float, steps_per_contact: float, exact_modes: tuple = ()) -> TimeStepLimit:
    """Time step limit for beads of ``mass`` [kg] and ``radius`` [m] (the
    lightest in the case) under ``law``; ``v_ref`` [m/s] is the impact speed at
    which a nonlinear law is linearised; ``exact_modes``: the modes, "normal" and/or
    "tangential", whose dashpot the scheme decays exactly (``dashpot.EXACT_MODES``)."""
    modes = {}
    for label, m_eff in (("bead-bead", 0.5 * mass), ("bead-wall", mass)):
        (kn, cn, mn), (kt, ct, mt) = law.oscillators(m_eff, radius if label == "bead-wall" else 0.5 * radius,
                                                     m_eff * 2.0 / 7.0, v_ref)
        modes[f"{label} normal"] = (kn, cn, mn)
        modes[f"{label} tangential"] = (kt, ct, mt)
    bounds = {name: stability_bound(*kcm, dashpot_exact=name.split()[-1] in exact_modes)
              for name, kcm in modes.items()}
    worst = min(bounds, key=bounds.get)
    dt_stab = bounds[worst]
    kn, cn, mn = modes["bead-bead normal"]
    kt, ct, mt = modes["bead-bead tangential"]
    zeta_n = cn / (2.0 * math.sqrt(kn * mn))
    zeta_t = ct / (2.0 * math.sqrt(kt * mt))
    k_wall = modes["bead-wall normal"][0]
    period = 2.0 * math.pi * math.sqrt(mass / k_wall)
    dt_res = period / steps_per_contact
    if safety * dt_stab <= dt_res:
        dt_max, by = safety * dt_stab, f"stability of the {worst} mode"
    else:
        dt_max, by = dt_res, "resolution of the contact period"
    return TimeStepLimit(dt_max, by, dt_stab, dt_res, period, zeta_n, zeta_t, safety,
                         {k: {"stiffness_N_m": v[0], "damping_N_s_m": v[1], "mass_kg": v[2],
                              "dt_bound_s": bounds[k]} for k, v in modes.items()})


def case_time_step(laws, mass: float, radius: float, v_ref: float, safety: float, steps_per_contact: float,
                   dt: float | None = None, exact_modes: tuple = ()) -> tuple[float, TimeStepLimit]:
    """(the DEM step [s], its limit) of a case: the smallest limit over its contact laws (every
    pair of materials), and ``dt`` (None: the limit).  Raises ValueError, with what to write
    instead, for a ``dt`` above the limit.  The run (``DEMModel``) and ``dumpflow check`` both ask
    here, so that they give the same answer."""
    lim = min((dem_time_step_limit(law, mass, radius, v_ref, safety, steps_per_contact, exact_modes=exact_modes)
               for law in laws), key=lambda x: x.dt_max)
    if dt is None:
        return lim.dt_max, lim
    if dt > lim.dt_max * (1 + 1e-12):
        raise ValueError(f"dem.dt = {dt:g} s is above the stable limit {lim.dt_max:.4g} s ({lim.describe()}); "
                         f"use dem.dt <= {lim.dt_max:.4g} or 'auto'")
    return float(dt), lim
