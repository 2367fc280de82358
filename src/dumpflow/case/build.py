"""Building the model from a validated case: the same constructors the
Python API calls."""
from __future__ import annotations

import numpy as np

from .._numba import njit
from ..errors import DumpflowError
from ..models.dem import DEMModel
from ..particles.insertion import insert, spatial_order
from ..particles.particle_set import ParticleSet
from ..particles.walls import wall_arrays
from .geometry import grid_faces
from .schema import Case


def build_particles(case: Case) -> ParticleSet:
    """Mobile particles by insertion, numbered along a space-filling curve (``spatial_order``),
    then the fixed particles."""
    pa = case.particles
    r, rho, mat = _sizes_and_densities(pa)
    fixed_pos = [line.positions() for line in case.fixed_particles]
    fixed_r = [np.full(len(x), 0.5 * line.diameter) for line, x in zip(case.fixed_particles, fixed_pos)]
    fixed_rho = [np.full(len(x), line.density) for line, x in zip(case.fixed_particles, fixed_pos)]
    fp = np.vstack(fixed_pos) if fixed_pos else np.zeros((0, 3))
    fr = np.concatenate(fixed_r) if fixed_r else np.zeros(0)
    pos = insert(pa.insertion, pa.count, r, case.walls, fp, fr)
    order = spatial_order(pos, 2.0 * float(np.max(r)))
    pos = pos[order]
    r, rho, mat = (x[order] if np.ndim(x) else x for x in (r, rho, mat))
    mobile = ParticleSet(pos, r, rho, grains=pa.coarse_graining ** 3)
    mobile.material[...] = mat
    if len(fp):
        mobile = mobile.append(ParticleSet(fp, fr, np.concatenate(fixed_rho), mobile=np.zeros(len(fp), bool)))
    check_particles(mobile, case)
    return mobile


def _sizes_and_densities(pa):
    """The mobile spheres' radii [m], densities [kg/m^3] and materials (1.. for particles.materials,
    0 without): one of each, or drawn from the grading and the materials (``particles.grading``;
    their own stream of the insertion's seed), largest first (random insertion places the large
    ones while there is room)."""
    if pa.grading is None and pa.materials is None:
        return 0.5 * pa.sphere_diameter, pa.density, 0
    from ..particles.grading import draw_diameters, draw_materials
    rng = np.random.default_rng([pa.insertion.seed, 7])
    d = np.full(pa.count, pa.diameter) if pa.grading is None else draw_diameters(pa.grading, pa.count, rng)
    if pa.materials is None:
        rho, mat = np.full(pa.count, pa.density), np.zeros(pa.count, np.int64)
    else:
        k = draw_materials(pa.materials, d, rng)
        rho, mat = np.array([m.density for m in pa.materials])[k], k + 1
    order = np.argsort(-d, kind="stable")
    return 0.5 * d[order] * pa.coarse_graining, rho[order], mat[order]


@njit
def _closest_gap(xa, ra, xb, rb):
    """(smallest surface gap [m], i, j) over the pairs of spheres (xa[i], ra[i]) and (xb[j], rb[j])."""
    best, bi, bj = np.inf, 0, 0
    for i in range(xa.shape[0]):
        for j in range(xb.shape[0]):
            dx, dy, dz = xa[i, 0] - xb[j, 0], xa[i, 1] - xb[j, 1], xa[i, 2] - xb[j, 2]
            gap = np.sqrt(dx * dx + dy * dy + dz * dz) - ra[i] - rb[j]
            if gap < best:
                best, bi, bj = gap, i, j
    return best, bi, bj


def _fixed_line_name(case, j: int) -> str:
    for line in case.fixed_particles:
        n = len(line.positions())
        if j < n:
            return f"fixed_particles '{line.name}'" if getattr(line, "name", "") else "a fixed_particles line"
        j -= n
    return "a fixed_particles line"


def check_particles(p: ParticleSet, case: Case) -> None:
    """Refuse particles that overlap a wall or start outside the domain."""
    lo, hi = np.asarray(case.domain.lower), np.asarray(case.domain.upper)
    outside = np.any((p.pos < lo) | (p.pos > hi), axis=1)
    if outside.any():
        i = int(np.argmax(outside))
        raise DumpflowError(f"particle {i} at {tuple(round(float(v), 5) for v in p.pos[i])} m starts outside the domain "
                            f"{case.domain.lower}..{case.domain.upper}; enlarge domain or move it")
    mob = np.flatnonzero(p.mobile)
    fix = np.flatnonzero(~p.mobile)
    if len(mob) and len(fix):
        # the closest mobile-fixed pair, pair by pair (a dense distance matrix of the 3D barge's 11,158
        # parcels and 8,480 hull particles took 5.8 GB and 21 s)
        smallest, a, b = _closest_gap(p.pos[mob], p.radius[mob], p.pos[fix], p.radius[fix])
        if smallest < -1e-9 * p.radius.max():
            line = _fixed_line_name(case, int(b))
            raise DumpflowError(
                f"particle {int(mob[a])} at {tuple(round(float(v), 5) for v in p.pos[mob[a]])} m overlaps fixed particle {int(fix[b])} "
                f"of {line} by {-smallest:.3g} m; move the fixed particles (fixed_particles start/end) or the "
                f"insertion region")
    wa, names = wall_arrays(case.walls)
    from ..particles.walls import wall_direction
    for i in np.flatnonzero(p.mobile):
        for w in range(len(wa.kind)):
            *_, dist = wall_direction(w, wa, *map(float, p.pos[i]))
            if dist < p.radius[i] * (1.0 - 1e-9):
                raise DumpflowError(
                    f"particle {i} at {tuple(round(float(v), 6) for v in p.pos[i])} m overlaps wall {names[w] or w} "
                    f"(distance {dist:.4g} m < radius {p.radius[i]:.4g} m); particles must start clear of walls")




def build_grid(case):
    from ..grid import Grid
    faces = grid_faces(case)
    centres = [0.5 * (f[1:] + f[:-1]) for f in faces]
    n = tuple(len(c) for c in centres)
    solid = np.zeros(n, bool)
    for ob in case.fluid.obstacles:
        inside = [((c >= ob.lower[d]) & (c <= ob.upper[d])) if not (d == 2 and case.dimension == 2)
                  else np.ones(1, bool) for d, c in enumerate(centres)]
        solid |= inside[0][:, None, None] & inside[1][None, :, None] & inside[2][None, None, :]
    if case.solids:
        from .solids import solid_cells
        solid |= solid_cells(case.solids, centres, case.dimension == 2)
    return Grid(faces, sides=case.fluid.sides, solid=solid, flat_z=case.dimension == 2)


def build_fluid(case):
    """The FluidModel of a case (the same constructor the Python API calls)."""
    from ..fluid.initial import initial_water_fraction
    from ..models.fluid import FluidModel
    f = case.fluid
    grid = build_grid(case)
    F = initial_water_fraction(f.water, grid)
    return FluidModel(grid, F, fluids=f.properties, gravity=case.gravity, advection=f.advection,
                      pressure=f.pressure.build(), free_surface=f.free_surface.build(),
                      turbulence=f.turbulence.model_copy(), cfl=f.cfl, vof_courant=f.vof_courant,
                      max_dt=f.max_dt, v_max=f.v_max, inflow_velocity=f.inflow_velocity,
                      inflow_depth=f.inflow_depth, inflow_profile=f.inflow_profile)


def build_model(case: Case, particles: ParticleSet | None = None):
    """The model of a case: DEM, fluid, or both coupled."""
    m = _build_model(case, particles)
    if case.fluid is not None and case.output.markers > 0:
        from ..diagnostics.markers import Markers
        m.on_step_end.append(Markers(m.fluid, case.output.markers))      # carried after every step
    return m


def _build_model(case: Case, particles: ParticleSet | None = None):
    if case.particles is None:
        return build_fluid(case)
    dem = build_dem(case, particles)
    if case.fluid is None:
        return dem
    from ..models.coupled import CoupledModel
    c = case.coupling
    p = dem.particles
    try:
        rep = c.representation(case.dimension, p.n_mobile, 2.0 * float(p.radius[p.mobile].max()))
    except ValueError as e:
        raise DumpflowError(str(e)) from None
    return CoupledModel(dem, build_fluid(case), drag=c.drag, representation=rep, void_fraction_min=c.void_fraction_min,
                        min_cell_diameters=c.min_cell_diameters, reaction_relaxation=c.reaction_relaxation,
                        bead_courant=c.bead_courant, max_void_change=c.max_void_change)


def build_dem(case: Case, particles: ParticleSet | None = None) -> DEMModel:
    if case.settle.enabled:                # before anything runs or is written: a wall that is not there
        names = {getattr(w, "name", "") for w in case.walls}
        missing = [n for n in case.settle.release_walls if n not in names]
        if missing:
            raise DumpflowError(f"settle.release_walls names {missing}, but no wall has that name; the walls are "
                                f"named {sorted(n for n in names if n)}")
    p = particles if particles is not None else build_particles(case)
    d = case.dem
    moving, start = [], p.n_mobile             # fixed particles follow the mobile ones, line by line
    for line in case.fixed_particles:
        n = len(line.positions())
        if line.motion is not None:
            moving.append((line.motion, np.arange(start, start + n)))
        start += n
    k = case.particles.coarse_graining
    materials = [(m.contact or d.contact).coarse_grained(k) for m in case.particles.materials or []]
    return DEMModel(p, case.walls, contact=d.contact.coarse_grained(k), materials=materials,
                    rolling=d.rolling, gravity=case.gravity,
                    dimension=case.dimension, domain=(case.domain.lower, case.domain.upper),
                    dt=None if d.dt == "auto" else float(d.dt), skin=d.skin, safety=d.safety,
                    steps_per_contact=d.steps_per_contact, v_ref=d.v_ref, v_max=d.v_max, fixed_motions=moving,
                    dashpot=d.dashpot)


def _turning_bodies(case) -> dict:
    """{name: body index} of the bodies that turn about a hinge, in the DEM's body order (fixed
    rows with a motion, then walls with one); unnamed ones are called body<index>."""
    from ..particles.motion import TranslationMotion
    movers = [line for line in case.fixed_particles if line.motion is not None]
    movers += [w for w in case.walls if w.motion is not None]
    out = {}
    for b, body in enumerate(movers):
        if not isinstance(body.motion, TranslationMotion):
            out.setdefault(body.name or f"body{b}", b)
    return out


# -- the run: probes, writers, the stages (what a Simulation is made of) -----------------------
def build_probes(case: Case, model) -> list:
    """What the time series records and the summary sums up (``diagnostics.probes``)."""
    from ..diagnostics import probes as pr
    out: list = []
    lo, hi = np.asarray(case.domain.lower), np.asarray(case.domain.upper)
    if case.particles is not None:
        p = model.dem.particles
        diam = 2.0 * float(p.radius[p.mobile].max())                  # the largest mobile particle [m]
        out.append(pr.ParticleProbe())
        for name, b in _turning_bodies(case).items():
            out.append(pr.HingeProbe(name, b))
        if "contact_extent" in case.metrics:
            out.append(pr.ContactExtentProbe())
        if "cloud" in case.metrics and case.fluid is not None:
            out.append(pr.CloudProbe(case.fluid_box()[1][1]))
    if case.fluid is not None:
        out.append(pr.WaterProbe())
        if case.dam_break is not None:
            out.append(pr.DamBreakProbe(case.dam_break.column_width, case.dam_break.column_height))
        for g in case.all_gauges():
            out.append(pr.GaugeProbe(g.name, g.x, g.z))
        sloshing = case.sloshing_mode()
        if sloshing is not None and case.all_gauges():
            level, mode = sloshing
            (flo, fhi), g = case.fluid_box(), case.all_gauges()[0]
            out.append(pr.SloshingProbe(g.name, level, fhi[0] - flo[0], level - flo[1], mode, abs(case.gravity[1])))
        for q in case.points:                # z: the particles' plane in 2D, the middle of the domain in 3D
            z = q.z if (q.z is not None and case.dimension == 3) else (
                0.5 * (lo[2] + hi[2]) if case.dimension == 3 else float(model.fluid.grid.faces[2][0]))
            out.append(pr.PointProbe(q.name, q.x, q.y, z, case.dimension))
    surface = None                           # the still-water level above the release axis [m]
    if case.particles is not None and case.fluid is not None:      # what dredging engineers look at
        from ..diagnostics.free_surface import column_level
        ins = case.particles.insertion
        x0 = 0.5 * (ins.lower[0] + ins.upper[0])                       # the release axis
        z0 = 0.5 * (ins.lower[2] + ins.upper[2]) if case.dimension == 3 else None
        floor = case.deposit.floor_y if case.deposit is not None else case.fluid_box()[0][1]
        surface = case.fluid_box()[0][1] + column_level(model.fluid, x0, z0)   # the still-water level [m]
        held = case.deposit.max_y if case.deposit is not None else None     # a barge's keel
        out.append(pr.DumpProbe(surface, x0, floor, diam, diam, (lo[0], hi[0]),
                                case.dimension, model.slab_depth, held))
    if case.particles is not None:          # the end-of-run metrics: probes without columns
        if "bed" in case.metrics:
            ext = hi - lo
            out.append(pr.BedProbe(lo[1], ext[0] * ext[2], case.dimension))     # the x-z cross-section [m^2]
        if "terminal_velocity" in case.metrics:
            out.append(pr.TerminalVelocityProbe())
        if "deposit" in case.metrics and case.deposit is not None:
            d = case.deposit
            # a bead above the still water is in the air, not on the bed (a short run whose beads
            # are still falling reports no deposit)
            top = d.max_y if d.max_y is not None else (surface if surface is not None else hi[1])
            out.append(pr.DepositProbe(d.floor_y, top, d.bin_width or diam, d.min_thickness or diam, (lo[0], hi[0])))
    return out


def build_writers(case: Case, model, out) -> list:
    """Every output of the run, each with its schedule (``simulation.writers``)."""
    from ..simulation import schedule as sc
    from ..simulation import writers as wr
    end, o = case.time.end, case.output
    writers = [wr.TimeseriesWriter(build_probes(case, model), sc.every(case.time.output_interval, end,
                                                                       last_at_end=True))]
    shots = sc.listed(set(o.snapshot_times) | set(o.contact_force_times), end)
    if shots:
        writers.append(wr.SnapshotWriter(shots))
    if out is None:                          # records only: no files, no ParaView, no animation
        return writers
    pv = o.paraview_interval if o.paraview_interval is not None else 10 * case.time.output_interval
    if sc.every(pv, end):                    # none when the interval is past half the run
        writers.append(wr.ParaViewWriter(sc.every(pv, end)))
    if o.animation_interval > 0:
        writers.append(wr.FrameWriter(sc.every(o.animation_interval, end)))
        if o.figures:                        # drawn from the frames as they are taken
            writers.append(wr.AnimationWriter(case, writers[-1].times))
    if o.checkpoint_interval > 0:
        writers.append(wr.CheckpointWriter(o.checkpoint_interval))
    if o.figures:
        writers.append(wr.FiguresWriter(case, shots))
    from ..diagnostics.probes import DumpProbe
    dump = next((p for p in writers[0].probes if isinstance(p, DumpProbe)), None)
    if dump is not None:                     # the mound as files, the cloud and mound figures
        writers.append(wr.DumpWriter(dump, o.figures))
    if o.figures:
        writers.append(wr.ReportWriter())    # last: it shows what the others wrote
    return writers


def build_simulation(case: Case, out=None, progress=None, force: bool = False, model=None):
    """The Simulation of a case: its model (or ``model``), writers, stages and what its outputs
    say of it; ``out`` None writes nothing."""
    from ..simulation import RunInfo, Settle, Simulation
    m = model if model is not None else build_model(case)
    settle = None
    if case.particles is not None and case.settle.enabled:
        s = case.settle
        settle = Settle(s.max_time, s.kinetic_energy_ratio, tuple(s.release_walls), s.reuse)
    info = RunInfo(case.name, case.dimension, case.model_dump(mode="json"))
    return Simulation(m, case.time.end, build_writers(case, m, out), out=out, info=info, settle=settle,
                      progress=progress, force=force)


def resume_simulation(out, overrides=None, progress=None):
    """The Simulation that continues the run in ``out`` from its checkpoint (``overrides`` may
    change time.* and output.* only).  The model is built again from ``out``/case.toml and the
    checkpoint's state poured into it; everything is written into ``out``, wherever the run
    first was."""
    import copy
    from pathlib import Path
    from .._version import __version__
    from ..output import checkpoint
    from ..output.files import write_toml
    from .loading import apply_overrides, read_case_dict, validate_case
    out = Path(out)
    if not out.is_dir():
        raise DumpflowError(f"resume: '{out}' is not a folder")
    if not (out / "case.toml").exists():
        raise DumpflowError(f"resume: '{out}' has no case.toml: it is not a dumpflow run folder")
    data, _ = read_case_dict(str(out / "case.toml"))
    saved = validate_case(data, str(out / "case.toml"))
    manifest, arrays = checkpoint.load(out, saved.model_dump(mode="json"), __version__)
    for item in overrides or []:
        key = item.split("=", 1)[0].strip()
        if not (key.startswith("time.") or key.startswith("output.")):
            raise DumpflowError(f"resume --set {key}: only time.* and output.* may change when a run continues")
    case = validate_case(apply_overrides(copy.deepcopy(data), overrides or []), str(out / "case.toml"))
    if case.time.end < manifest["time_s"] - 1e-12:
        raise DumpflowError(f"resume: time.end = {case.time.end:g} s is before the checkpoint "
                            f"(t = {manifest['time_s']:.6g} s)")
    sim = build_simulation(case, out, progress, model=build_model(saved))
    # the checkpoint was written with the saved case's writers: its records pour into theirs
    fresh = build_simulation(saved, out, progress, model=sim.model)
    state = checkpoint.restore(fresh.checkpoint_state(), manifest["tree"], arrays)
    sim.load_state(state)
    if case.time.end != saved.time.end:
        write_toml(out / "case.toml", case.model_dump(mode="json"))
    return sim
