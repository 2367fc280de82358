"""Numbers derived from a case before it runs (``dumpflow check``)."""
from __future__ import annotations

import math

import numpy as np

from ..particles.neighbors import CellGrid
from ..particles.timestep import dem_time_step_limit


def derived_numbers(case) -> dict:
    p = case.particles
    r = 0.5 * p.diameter
    mass = p.density * 4.0 / 3.0 * math.pi * r ** 3
    d = case.dem
    lim = dem_time_step_limit(d.contact, mass, r, d.v_ref, d.safety, d.steps_per_contact)
    dt = lim.dt_max if d.dt == "auto" else float(d.dt)
    n_fixed = sum(len(line.positions()) for line in case.fixed_particles)
    skin = d.skin if d.skin is not None else 0.1 * p.diameter
    n = p.count + n_fixed
    cells = CellGrid(case.domain.lower, case.domain.upper, r, skin, n).shape
    # particle arrays (~30 doubles), ~14 list entries of 4 doubles, cell heads
    memory = n * (30 * 8 + 14 * 4 * 8) + int(np.prod(cells)) * 8
    steps = int(round(case.time.end / dt))
    return {
        "mobile_particles": p.count, "fixed_particles": n_fixed,
        "particle_mass_kg": mass,
        "dem_dt_s": dt, "dem_dt_auto": d.dt == "auto",
        "dem_dt_limit_s": lim.dt_max, "dem_dt_limited_by": lim.limited_by,
        "dem_dt_stability_bound_s": lim.dt_stability, "dem_dt_safety": lim.safety,
        "contact_period_s": lim.contact_period, "dem_dt_resolution_s": lim.dt_resolution,
        "damping_ratio_normal": lim.damping_ratio_normal,
        "damping_ratio_tangential": lim.damping_ratio_tangential,
        "contact_modes": lim.modes,
        "dem_steps": steps, "particle_steps": steps * p.count,
        "neighbor_skin_m": skin, "neighbor_cells": cells.tolist(),
        "memory_estimate_MB": memory / 1e6,
    }
