"""CoupledModel: the particles and the water, two ways (SPEC §2-3).

One coupled step, as named phases:

    1. void fraction   a from the particles (``exchange.void_fraction``), d(a)/dt
                       from the last two steps
    2. exchange        fluid velocity, pressure gradient and water fraction at each
                       particle; its force f_p; the drag reaction on the faces
    3. fluid step      free surface, properties, momentum (with the reaction as its
                       source), projection with div(a u) = -d(a)/dt, turbulence
                       (``fluid.model.FluidModel.step``)
    4. DEM sub-steps   n = ceil(dt_fluid / dt_DEM) steps of dt_fluid / n, the fluid
                       force held fixed over them (so the exchange balances exactly)

The fluid step sets the pace (its adaptive dt), the DEM fills it.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import DumpflowError
from .drag import ErgunWenYu
from .exchange import fluid_forces, pressure_gradient, void_fraction


class CoupledModel:
    """A DEMModel and a FluidModel joined by a drag law.

    ``drag``: ErgunWenYu | DiFelice | SchillerNaumann; ``slab_depth`` [m]: in
    2D the depth of the particle layer the fluid force is spread over
    (default: the largest particle diameter); ``alpha_min``: the smallest void
    fraction the fluid accepts (a denser cell is raised to it and counted);
    ``min_cell_diameters``: cells smaller than this many particle diameters
    are refused (CIC needs ~1.5); ``drag_form``: "spec" (SPEC §2 as printed) or
    "model-a" (K times a, consistent with eq. 7 and -V_p grad P: see exchange.py).
    """

    def __init__(self, dem, fluid, drag=None, slab_depth=None, alpha_min=0.25, min_cell_diameters=1.5,
                 drag_form="spec"):
        self.dem, self.fluid = dem, fluid
        if drag_form not in ("spec", "model-a"):
            raise DumpflowError(f"coupling.drag_form = {drag_form!r}: use 'spec' or 'model-a'")
        self.drag_form = drag_form
        self._alpha_power = 1.0 if drag_form == "model-a" else 0.0
        self.max_void_change = 0.05
        self.drag = drag or ErgunWenYu()
        self._law = self.drag.params()
        gr = fluid.grid
        p = dem.particles
        dmax = 2.0 * float(p.radius[p.mobile].max())
        self.flat = gr.flat_z
        self.slab_depth = float(slab_depth if slab_depth is not None else dmax)
        self.alpha_min = float(alpha_min)
        check_cell_size(gr, dmax, min_cell_diameters)
        self.cx, self.cy, self.cz = (np.ascontiguousarray(c) for c in gr.centres)
        self.fx, self.fy, self.fz = (np.ascontiguousarray(f) for f in gr.faces)
        self._g = np.array(gr.g)
        self._n = np.array(gr.n)
        sl = gr.interior()
        self.area_xy = np.ascontiguousarray(gr.volume[sl][:, :, 0] / gr.width[2][gr.g[2]])
        self.cell_volume = np.ascontiguousarray(gr.volume[sl])
        # coupling volume of each face's control volume [m^3] (2D: slab depth instead of 1 m)
        self.face_volume = []
        for d in range(3):
            v = gr.area[d] * gr.dist[d].reshape([-1 if e == d else 1 for e in range(3)])
            if self.flat:
                v = v / gr.width[2][0] * self.slab_depth
            self.face_volume.append(np.ascontiguousarray(v))
        self.grad_p = tuple(np.zeros(gr.face_shape(d)) for d in range(3))
        self._h_min = min(float(np.diff(fc).min()) for fc, a in zip(gr.faces, gr.active) if a)
        self.fluid_force = np.zeros((len(p), 3))
        self.alpha_raised = 0
        self.drag_total = np.zeros(3)
        self._alpha_prev = None
        self.time = 0.0
        self.steps = 0
        self.dem_substeps = 0
        self.phase_time = {"coupling": 0.0, "dem": 0.0}
        self.update_void_fraction(0.0)
        fluid.coupled = True
        self.initial_water_volume = self.water_volume()

    # -- what the simulation needs of a model ----------------------------------
    @property
    def particles(self):
        return self.dem.particles

    @property
    def neighbors(self):
        return self.dem.neighbors

    @property
    def wall_arrays(self):
        return self.dem.wall_arrays

    def __getattr__(self, name):
        # the fluid's diagnostics (water_volume, max_speed, grid, dt, ...) are the model's
        if name in ("dem", "fluid"):
            raise AttributeError(name)
        return getattr(self.fluid, name)

    # -- phases -----------------------------------------------------------------------
    def update_void_fraction(self, dt: float) -> None:
        s, gr = self.fluid.state, self.fluid.grid
        p = self.dem.particles
        a = np.empty(gr.n)
        self.alpha_raised = void_fraction(p.pos, p.radius, p.active, self.cx, self.cy, self.cz, self.fx, self.fy,
                                          self.fz, self.area_xy, self.cell_volume, self.flat, self.alpha_min, a)
        sl = gr.interior()
        # particles displace water, not air: a = 1 - F (1 - a_particles), so a bead
        # stream falling through air drives no air flow (air drag is neglected anyway;
        # with the full a the displaced air jetted out of the open top at 80 m/s)
        # the volume source of the pressure equation is the particles' motion only,
        # F d(a_particles)/dt: the water moving over still beads changes a but
        # creates no volume (taken as (a^n - a^(n-1))/dt it drove the surface cells
        # into a blow-up)
        F = np.clip(s.F[sl], 0.0, 1.0)
        if self._alpha_prev is not None and dt > 0:
            s.dvoid_dt[sl] = F * (a - self._alpha_prev) / dt
        self._alpha_prev = a
        s.alpha[sl] = 1.0 - F * (1.0 - a)
        from ..grid import fill_scalar_ghosts
        fill_scalar_ghosts(s.alpha, self._g, self._n)

    def exchange(self) -> None:
        f, s, gr = self.fluid, self.fluid.state, self.fluid.grid
        p = self.dem.particles
        for d in range(3):
            s.source[d][...] = 0.0
            if gr.active[d]:
                pressure_gradient(f.problem.p, d, gr.pdist[d], gr.open_face[d], self._g, self._n, self.grad_p[d])
        fl = f.fluids
        self.drag_total, rate_p, rate_f = fluid_forces(
            self._law, self._alpha_power, p.pos, p.vel, p.volume, p.mass, p.radius, p.mobile, p.active, *s.vel, *self.grad_p,
            *gr.open_face, s.F, s.alpha, self.cx, self.cy, self.cz, self.fx, self.fy, self.fz, self._g, self.flat,
            *self.face_volume, fl.water_density, fl.water_viscosity, self.dem.tmask, self.fluid_force, *s.source)
        p.external_force[...] = self.fluid_force
        # the coupled step's own limits: a bead crosses at most half a cell per
        # fluid step (the void fraction it leaves behind is what the pressure sees),
        # and the explicit drag relaxes neither the bead nor its fluid past half way
        lim = {}
        mob = p.mobile & p.active
        vmax = float(np.abs(p.vel[mob]).max()) if mob.any() else 0.0
        if vmax > 0:
            lim["particle CFL"] = 0.5 * self._h_min / vmax
        if rate_p > 0:
            lim["drag relaxation (particles)"] = 0.5 / rate_p
        if rate_f > 0:
            lim["drag relaxation (fluid)"] = 0.5 / rate_f
        # and the void fraction of no cell changes by more than 0.05 in a step (it is a
        # source of the pressure equation; larger jumps blew the flow up, measured)
        dadt = float(np.abs(s.dvoid_dt[gr.interior()]).max())
        if dadt > 0:
            lim["void fraction change"] = self.max_void_change / dadt
        f.external_limits = lim

    def step(self, t_limit: float = math.inf) -> float:
        import time as _t
        c0 = _t.perf_counter()
        self.update_void_fraction(self.fluid.dt)
        self.exchange()
        c1 = _t.perf_counter()
        dt = self.fluid.step(t_limit)
        c2 = _t.perf_counter()
        lim = self.dem.time_step_limit.dt_max
        n = max(1, math.ceil(dt / lim * (1 - 1e-12)))
        self.dem.dt = dt / n
        self.dem.step(n)
        c3 = _t.perf_counter()
        self.phase_time["coupling"] += c1 - c0
        self.phase_time["dem"] += c3 - c2
        self.dem_substeps += n
        self.time = self.fluid.time
        self.dem.time = self.time
        self.steps += 1
        return dt

    def advance_to(self, t: float) -> None:
        while self.time < t - 1e-12:
            self.step(t)

    def water_volume_error(self) -> float:
        """(V + outflow - V0) / V0 of the water itself [-]."""
        v0 = self.initial_water_volume
        return (self.water_volume() + self.fluid.water_outflow - v0) / v0 if v0 > 0 else 0.0

    def water_volume(self) -> float:
        """The water itself [m^3]: sum of a F V (the particles' volume excluded)."""
        gr = self.fluid.grid
        sl = gr.interior()
        s = self.fluid.state
        return float((s.F[sl] * s.alpha[sl] * gr.volume[sl] * (~gr.solid)).sum())


def check_cell_size(grid, diameter: float, min_diameters: float) -> None:
    h = min(float(np.diff(f).min()) for f, a in zip(grid.faces, grid.active) if a)
    if h < min_diameters * diameter:
        raise DumpflowError(
            f"fluid cells of {h:.4g} m are smaller than {min_diameters:g} particle diameters "
            f"({min_diameters * diameter:.4g} m): the cloud-in-cell void fraction needs cells of at least "
            f"~1.5 d to stay bounded; coarsen fluid.grid (e.g. cell_size = {2 * diameter:.3g}) or lower "
            f"coupling.min_cell_diameters knowingly")
