"""Numbers derived from a case before it runs (``dumpflow check``)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..particles.neighbors import CellGrid
from ..coupling.void_fraction import cell_size_ok
from ..fluid.timestep import gravity_wave_dt
from ..particles.contact_laws import law_table
from ..particles.dashpot import exact_modes, keeps_rates
from ..particles.timestep import case_time_step


def derived_numbers(case) -> dict:
    out = {}
    if case.particles is not None:
        out.update(dem_numbers(case))
    if case.fluid is not None:
        out.update(fluid_numbers(case))
    if case.particles is not None and case.fluid is not None:
        ratio = out["fluid_smallest_cell_m"] / case.particles.sphere_diameter
        out["cell_to_particle_diameter"] = ratio
        out["cell_size_ok_for_void_fraction"] = cell_size_ok(out["fluid_smallest_cell_m"], case.particles.sphere_diameter,
                                                             case.coupling.min_cell_diameters)
        if case.dimension == 2:
            rep = case.coupling.representation(2, case.particles.count, case.particles.sphere_diameter)
            out["slab_depth_m"] = rep.depth
            out["void_fraction_rule"] = rep.name
        if case.barge is not None:
            b = case.barge
            out["barge_load_m2_per_m"] = b.load_area()
            out["barge_load_t_per_m"] = b.load_area() * 0.6 * b.density / 1000.0
            out["barge_keel_m"], out["barge_deck_m"] = b.keel, b.deck
        out["memory_estimate_MB"] = out["fluid_memory_estimate_MB"] + out.get("dem_memory_estimate_MB", 0.0)
    if case.fluid is not None and case.output.markers:
        out["memory_estimate_MB"] += case.output.markers * 12 * 8 / 1e6
    out["run_time_estimate_s"] = rough_run_time(out, case)
    out["output_estimate_MB"] = output_size_MB(out, case)
    out["available_memory_MB"] = available_memory_MB()
    return out


# rough costs measured on this machine kind (2 cores): ~1 us per fluid cell-step (0.5-0.8
# measured with k-epsilon), ~0.25 us per particle-step of the DEM (4e6 particle-steps/s)
US_PER_CELL_STEP, US_PER_PARTICLE_STEP = 1.0, 0.25


def rough_run_time(d: dict, case) -> float:
    """A rough run time [s] from the first step's limits (an order of magnitude, for a warning)."""
    t = 0.0
    if "fluid_cells" in d:
        dt = min(d["fluid_dt_gravity_wave_s"], d["fluid_dt_at_free_fall_speed_s"], d["fluid_max_dt_s"])
        t += d["fluid_cells"] * case.time.end / max(dt, 1e-12) * US_PER_CELL_STEP * 1e-6
    if "particle_steps" in d:
        t += (d["particle_steps"] + d["dem_steps"] * d["fixed_particles"]) * US_PER_PARTICLE_STEP * 1e-6
    return float(t)


def output_size_MB(d: dict, case) -> float:
    """The disk the outputs asked for will take [MB], roughly: time series, ParaView frames,
    snapshots, animation frames and the checkpoint."""
    o, t = case.output, case.time
    cells = d.get("fluid_cells", 0)
    parts = d.get("mobile_particles", 0) + d.get("fixed_particles", 0)
    markers = o.markers if case.fluid is not None else 0
    pv = o.paraview_interval if o.paraview_interval is not None else 10 * t.output_interval
    n_pv = t.end / pv if pv else 0
    size = t.end / t.output_interval * 25 * 20                       # ~25 columns of ~20 characters
    size += n_pv * (cells * 10 * 8 + parts * 16 * 8 + markers * 3 * 8)
    size += len(o.snapshot_times) * (cells * 5 * 8 + parts * 11 * 8 + markers * 2 * 8)
    size += (t.end / o.animation_interval if o.animation_interval else 0) * (cells * 4 + parts * 2 * 8)
    size += d.get("memory_estimate_MB", 0.0) * 1e6                  # the checkpoint, about the state
    return float(size / 1e6)


def available_memory_MB() -> float | None:
    """The memory the machine has available now [MB] (Linux MemAvailable), or None."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024 / 1e6
    except (OSError, ValueError, IndexError):
        pass
    return None


def refuse_if_too_big(d: dict) -> None:
    """A DumpflowError, before anything is allocated, for a case that cannot fit the memory."""
    from ..errors import DumpflowError
    need, have = d["memory_estimate_MB"] + 250.0, d.get("available_memory_MB")
    if have is not None and need > have:
        raise DumpflowError(f"the case needs ~{need:,.0f} MB of memory (arrays {d['memory_estimate_MB']:,.0f} MB + "
                            f"~250 MB of runtime), the machine has {have:,.0f} MB available: coarsen fluid.grid, "
                            f"lower particles.count or output.markers")


def fluid_numbers(case) -> dict:
    """Grid, water and the first step's limits, without running."""
    from .build import build_grid
    from ..fluid.initial import initial_water_fraction
    grid = build_grid(case)
    F = initial_water_fraction(case.fluid.water, grid)
    vol = float((F * grid.volume[grid.interior()]).sum())
    h = [np.diff(f) for f, a in zip(grid.faces, grid.active) if a]
    g = float(np.linalg.norm(case.gravity))
    depth = float((F[:, :, :] * np.diff(grid.faces[1])[None, :, None]).sum(axis=1).max())
    c = case.fluid.cfl
    hx = min(float(np.diff(grid.faces[d]).min()) for d in range(3) if grid.active[d] and d != 1)
    dt_wave = gravity_wave_dt(c, hx, g, max(depth, 1e-9))
    u_fall = float(np.sqrt(2.0 * g * depth))
    dt_adv = c * min(float(x.min()) for x in h) / max(u_fall, 1e-12)
    # ~62 doubles per padded cell (velocities, predictor, fluxes, properties, k-eps work, the coupling's
    # fields) + the multigrid's levels, ~20 per cell: 718 B per cell at 100^3, where 760 B were measured
    # (benchmarks/bench_million.py: the peak of 20,000 particles on 1e6 cells less a 200 MB runtime)
    memory = int(np.prod(grid.shape)) * 62 * 8 + grid.n_cells * 20 * 8
    return {
        "fluid_grid": list(grid.n), "fluid_cells": grid.n_cells, "fluid_solid_cells": int(grid.solid.sum()),
        "fluid_smallest_cell_m": min(float(x.min()) for x in h),
        "water_volume_m3": vol, "water_depth_max_m": depth,
        "fluid_dt_gravity_wave_s": dt_wave, "fluid_dt_at_free_fall_speed_s": dt_adv,
        "fluid_max_dt_s": case.fluid.max_dt, "fluid_sides": case.fluid.sides,
        "fluid_memory_estimate_MB": memory / 1e6,
        "memory_estimate_MB": memory / 1e6,
    }


def dem_numbers(case) -> dict:
    p = case.particles
    r = 0.5 * p.smallest_sphere_diameter            # the lightest sphere sets the step
    mass = p.lightest_density * 4.0 / 3.0 * math.pi * r ** 3
    d = case.dem
    k = p.coarse_graining                           # the laws as build_dem gives them to the run
    laws = [d.contact.coarse_grained(k)] + [(m.contact or d.contact).coarse_grained(k) for m in p.materials or []]
    try:                                            # the same answer as the run gives
        dt, lim = case_time_step(law_table(laws), mass, r, d.v_ref, d.safety, d.steps_per_contact,
                                 None if d.dt == "auto" else float(d.dt),
                                 exact_modes=exact_modes(d.dashpot))
    except ValueError as e:
        from ..errors import DumpflowError
        raise DumpflowError(str(e)) from None
    n_fixed = sum(len(line.positions()) for line in case.fixed_particles)
    skin = d.skin if d.skin is not None else 0.1 * p.sphere_diameter
    n = p.count + n_fixed
    cells = CellGrid(case.domain.lower, case.domain.upper, r, skin, n).shape
    # particle arrays (~36 doubles), ~14 list entries of 11 doubles each (index, mirror, history,
    # the pair's force and torque; the exponential dashpots 2 more and 2 rates a particle), the
    # build's rows (~1.5 x 14 + 4 int32), the wall histories (3 doubles per wall row), cell heads:
    # ~1.7 kB per particle, where 1.4 kB were measured (300,000 beads, benchmarks/bench_million.py)
    from ..particles.walls import wall_arrays
    wall_rows = len(wall_arrays(case.walls)[0].kind)
    rates = keeps_rates(d.dashpot)
    memory = (n * (36 * 8 + 14 * (13 if rates else 11) * 8 + (16 if rates else 0) + 25 * 4 + wall_rows * 3 * 8)
              + int(np.prod(cells)) * 8)
    steps = int(round(case.time.end / dt))
    return {
        "mobile_particles": p.count, "fixed_particles": n_fixed,
        "coarse_graining": p.coarse_graining, "grains": p.count * p.coarse_graining ** 3,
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
        "memory_estimate_MB": memory / 1e6, "dem_memory_estimate_MB": memory / 1e6,
    }
