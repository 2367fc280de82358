"""FluidModel: the liquid phase assembled from its parts, and its step as named phases.

One fluid step, in order (``FluidModel.phases``, run and timed by ``contract.Phases``):

    time step      adaptive: advective CFL, viscous and gravity-wave limits, a maximum,
                   and the limits earlier phases set (a coupled model's)
    free surface   water fraction carried by u^n (``fluid.free_surface``)
    properties     mixture density and viscosity at cells and faces (``fluid.properties``)
    viscosity      a (mu + mu_t), wall functions in the ghosts (``fluid.turbulence``)
    momentum       predictor u* with gravity and the coupling source (``fluid.momentum``)
    projection     pressure so that div(a u) = -da/dt, velocity corrected (the solver's own
                   ``project``: multigrid-PCG or HSMAC)
    turbulence     k and epsilon transported with u^(n+1)
    end of step    the clock; NaN or a velocity past ``v_max`` stops the run with when and
                   where; the ``on_step_end`` callbacks

What the particles change in the water comes in through one input object, ``coupling``:
``NoCoupling`` (void fraction 1, no volume source; the fluid-only runs) or the
``VoidFractionInput`` a coupled model gives it.  The fluid does not know which it holds.
"""
from __future__ import annotations

import math

import numpy as np

from .._numba import use_threads_for
from ..errors import SimulationDiverged
from ..fluid.advection import Upwind
from ..fluid.free_surface import THINCVOF
from ..fluid.momentum import predictor, reciprocal
from ..fluid.pressure import MultigridPCG, PressureProblem
from ..fluid.properties import Fluids, face_average, face_density, mixture_cells
from ..fluid.state import FluidState
from ..fluid.timestep import first_bad_face, gravity_wave_dt, max_courant_rate, max_kinematic_viscosity, water_depth
from ..fluid.turbulence import Laminar
from ..fluid.inflow import inflow_profile as inflow_profile_at
from ..grid import INLET, OPEN, OUTLET, fill_scalar_ghosts, fill_velocity_ghosts, fill_water_ghosts
from .contract import PhasedModel, Phases, StepContext, end_of_step_callbacks


class NoCoupling:
    """The fluid's input when there are no particles: void fraction 1 everywhere, no source."""

    def free_surface_arguments(self, state, q: int, nsub: int, dt: float):
        """(face void fraction of the last projection, void fraction at the sub-step's start and
        end, volume source over it) for the free surface; None: the water alone."""
        return None, None, None, None

    def after_properties(self, state) -> None:
        pass


class VoidFractionInput:
    """The void fraction a coupled model sets for the coming step.

    ``start``: the void fraction of the water the cells hold now (set by ``set``); the
    free surface carries a F from it to ``state.void_fraction`` over the sub-steps, with the
    fluxes of the last projection (``face``, saved after the properties phase)."""

    def __init__(self):
        self.start = None
        self.face = None

    def set(self, state, grid, start, end, rate) -> None:
        """The void fraction over the coming step (compact cells): ``start`` the one of the water
        the cells hold now, ``end`` after the step, ``rate`` = the volume source d(a)/dt of the
        projection [1/s]."""
        sl = grid.interior()
        g, n = np.array(grid.g), np.array(grid.n)
        if self.start is None:
            self.start = state.void_fraction.copy()
        self.start[sl] = start
        state.void_fraction[sl] = end
        state.dvoid_dt[sl] = rate
        fill_scalar_ghosts(self.start, g, n)
        fill_scalar_ghosts(state.void_fraction, g, n)

    def free_surface_arguments(self, state, q: int, nsub: int, dt: float):
        if self.start is None:                      # before the first step that moved a particle
            return None, None, None, None
        a0 = self.start + (state.void_fraction - self.start) * (q / nsub)
        a1 = self.start + (state.void_fraction - self.start) * ((q + 1) / nsub)
        return self.face, a0, a1, state.dvoid_dt * (dt / nsub)

    def after_properties(self, state) -> None:
        self.face = tuple(a.copy() for a in state.void_fraction_face)


class FluidModel(PhasedModel):
    """Water and air on a staggered grid with a VOF surface.

    Parameters: ``grid`` (Grid), ``water_fraction`` (compact cells, from
    ``initial.initial_water_fraction``), ``fluids`` (Fluids), ``gravity``
    [m/s^2], ``advection`` (Upwind | TVD), ``pressure`` (MultigridPCG |
    HSMAC), ``free_surface`` (THINCVOF), ``turbulence`` (Laminar | KEpsilon),
    ``cfl`` the largest Courant number summed over axes, sum_d |u_d| dt / h_d [-] (<= 1),
    ``vof_courant`` the largest per-axis Courant number of a free-surface sub-step (<= 0.5), ``max_dt`` [s],
    ``v_max`` [m/s] a speed that stops the run as diverged, ``inflow_velocity``
    [m/s] the depth-mean normal velocity of water entering through inlet sides (and leaving
    through outlet sides), over ``inflow_depth`` [m] above the grid's bottom (None: the whole
    side) with the ``inflow_profile`` ``"uniform"`` or ``"power-law"`` (``fluid.inflow``).
    """

    def __init__(self, grid, water_fraction, fluids=None, gravity=(0.0, -9.81, 0.0), advection=None,
                 pressure=None, free_surface=None, turbulence=None, cfl=0.9, vof_courant=0.45, max_dt=0.01,
                 v_max=50.0, inflow_velocity=0.0, coupling=None, inflow_depth=None, inflow_profile="uniform"):
        self.grid = grid
        self.fluids = fluids or Fluids()
        self.advection = advection or Upwind()
        self.pressure = pressure or MultigridPCG()
        self.free_surface = free_surface or THINCVOF()
        self.turbulence = turbulence or Laminar()
        self.cfl, self.max_dt, self.v_max = float(cfl), float(max_dt), float(v_max)
        self.vof_courant = float(vof_courant)
        self.vof_substeps = 0
        self._axis_rate = 0.0
        self.state = s = FluidState(grid, gravity)
        s.F[grid.interior()] = water_fraction
        s.water_density = float(self.fluids.water_density)
        # inlet faces hold the current's velocity, normal and into the domain; outlet faces the
        # same profile out of it (``fluid.inflow``)
        self.inflow_velocity, self.inflow_depth, self.inflow_profile = float(inflow_velocity), inflow_depth, \
            inflow_profile
        for side in range(6):
            if grid.side_kind[side] in (INLET, OUTLET):
                d = side // 2
                sl = list(grid.interior_faces(d))
                sl[d] = grid.g[d] if side % 2 == 0 else grid.g[d] + grid.n[d]
                into = 1.0 if side % 2 == 0 else -1.0
                sign = into if grid.side_kind[side] == INLET else -into
                depth = float(grid.faces[1][-1] - grid.faces[1][0]) if inflow_depth is None else float(inflow_depth)
                u = self.inflow_velocity
                if d != 1:                                  # a side side: the profile over the height
                    h = inflow_profile_at(grid.centres[1] - grid.faces[1][0], u, depth, inflow_profile)
                    u = h[:, None] if d == 0 else h[None, :]
                s.vel[d][tuple(sl)] = sign * u * (grid.flow_face[d][tuple(sl)] > 0)
                if grid.side_kind[side] == INLET:
                    # the water starts with the current already flowing, not at rest beside a jet
                    inner = list(grid.interior_faces(d))
                    s.vel[d][tuple(inner)] = into * u * (grid.flow_face[d][tuple(inner)] > 0)
        self._g, self._n = np.array(grid.g), np.array(grid.n)
        fill_water_ghosts(s.F, self._g, self._n, grid.side_kind)
        self.problem = PressureProblem(grid)
        self.singular = not any(k == OPEN for k in grid.side_kind)   # no open side: p up to a constant
        self.turbulence.initialise(s, grid)
        self._scheme = self.advection.params()
        self.time = 0.0
        self.steps = 0
        self.dt = 0.0
        self._dt_free = 0.0          # the last step before clipping to an output time
        self.coupling = coupling if coupling is not None else NoCoupling()   # what the particles change
        self.on_step_end: list = []
        self._ones = tuple(np.ones(grid.face_shape(d)) for d in range(3)) + (grid.cells(1.0),)
        self.dt_limited_by = ""
        self.last_solve = (0, 0.0)
        self.solve_iterations = 0
        self.physics = Phases((("free surface", self._free_surface), ("properties", self._properties_phase),
                               ("viscosity", self._viscosity_phase), ("momentum", self._momentum_phase),
                               ("projection", self._projection_phase), ("turbulence", self._turbulence)))
        self.step_phases = Phases((("time step", self._time_step),) + self.physics.items
                                  + (("end of step", self._end_of_step),))
        self.phase_time = {name: 0.0 for name in self.step_phases.names}
        gr = grid
        h = [gr.width[d][gr.g[d]:gr.g[d] + gr.n[d]] for d in range(3) if gr.active[d]]
        self._inv_h2_sum = sum(float((1.0 / hh ** 2).max()) for hh in h)
        self._h_min = min(float(hh.min()) for hh in h)
        self._h_min_horizontal = min(float(hh.min()) for d, hh in enumerate(h) if d != 1)
        self._properties()
        self.initial_water_volume = self.water_volume()
        self.water_outflow = 0.0      # water that left through open sides [m^3]

    # -- the contract (models.contract) -------------------------------------------------
    @property
    def fluid(self):
        return self

    @property
    def dem(self):
        return None

    # -- diagnostics ------------------------------------------------------------------
    def water_volume(self) -> float:
        """Water volume [m^3] (2D: per metre of depth)."""
        gr = self.grid
        sl = gr.interior()
        return float((self.state.F[sl] * gr.volume[sl] * (~gr.solid)).sum())

    def water_volume_error(self) -> float:
        """(V + outflow - V0) / V0 [-]: what the free surface created or lost."""
        v0 = self.initial_water_volume
        return (self.water_volume() + self.water_outflow - v0) / v0 if v0 > 0 else 0.0

    def water_fraction(self) -> np.ndarray:
        return self.state.F[self.grid.interior()]

    def cell_velocity(self) -> np.ndarray:
        """Velocity at cell centres (nx, ny, nz, 3) [m/s]."""
        gr, s = self.grid, self.state
        out = np.zeros(gr.n + (3,))
        for d in range(3):
            sl_lo = list(gr.interior())
            sl_hi = list(gr.interior())
            g, n = gr.g[d], gr.n[d]
            sl_lo[d] = slice(g, g + n)
            sl_hi[d] = slice(g + 1, g + n + 1)
            out[..., d] = 0.5 * (s.vel[d][tuple(sl_lo)] + s.vel[d][tuple(sl_hi)])
        return out

    def max_speed(self) -> float:
        return float(np.sqrt((self.cell_velocity() ** 2).sum(axis=-1)).max())

    # -- phases -----------------------------------------------------------------------
    def _choose_dt(self, t_limit: float, external: dict) -> float:
        """The largest step the limits allow (each named, so the run can say what limits it)."""
        gr, s = self.grid, self.state
        limits = {"max_dt": self.max_dt}
        courant, self._axis_rate = max_courant_rate(s.vel[0], s.vel[1], s.vel[2], gr.width[0], gr.width[1],
                                                    gr.width[2], self._g, self._n)
        if courant > 0:
            limits["advective CFL"] = self.cfl / courant
        nu = max_kinematic_viscosity(s.mu, s.mu_t, s.rho, self._g, self._n)
        if nu > 0:
            limits["viscous"] = 0.5 / (nu * self._inv_h2_sum * 2.0)
        if s.gravity_magnitude > 0:
            depth = max(water_depth(s.F, gr.width[1], self._g, self._n), self._h_min)
            limits["gravity wave"] = gravity_wave_dt(self.cfl, self._h_min_horizontal, s.gravity_magnitude, depth)
        limits.update(external)
        if self._dt_free > 0:
            limits["growth"] = 1.2 * self._dt_free
        name = min(limits, key=limits.get)
        dt = self._dt_free = limits[name]
        if t_limit - self.time < dt * (1 + 1e-9):
            dt, name = t_limit - self.time, name + " (output time)"
        elif t_limit - self.time < 2.0 * dt:
            dt = 0.5 * (t_limit - self.time)       # two even steps rather than a sliver
        self.dt_limited_by = name
        return dt

    def _properties(self):
        s, gr, f = self.state, self.grid, self.fluids
        mixture_cells(s.F, f.water_density, f.air_density, f.water_viscosity, f.air_viscosity, s.rho, s.mu)
        for d in range(3):
            face_density(s.F, d, gr.width[d], f.water_density, f.air_density, s.rho_face[d])
            face_average(s.void_fraction, d, s.void_fraction_face[d])

    def _viscosity(self):
        s, gr = self.state, self.grid
        self.turbulence.eddy_viscosity(s, gr, s.mu_t)
        np.multiply(s.mu + s.mu_t, s.void_fraction, out=s.void_fraction_mu)      # a mu_eff [Pa s]
        fill_scalar_ghosts(s.void_fraction_mu, self._g, self._n)
        self.turbulence.wall_viscosity(s, gr, s.void_fraction_mu)
        reciprocal(s.void_fraction_mu, s.inv_void_fraction_mu)                  # the edges' harmonic means

    def _fill_velocity_ghosts(self, vel):
        for d in range(3):
            if self.grid.active[d]:
                fill_velocity_ghosts(vel[d], d, self._g, self._n, self.grid.side_kind)

    def _parallel_loops(self) -> None:
        """The threads the fluid's parallel loops (the predictor, k-epsilon's transport) take: what
        the grid's cells call for (``_numba.threads_for``), as the DEM's take its particles': the 2D
        hopper's 2,700 cells and hopper-3d's 35,100 one, unless --threads asks for more.  Set where
        they are called, not once a step: the DEM's sub-steps in between set their own."""
        use_threads_for(self.grid.n_cells)

    def _momentum(self, dt):
        s, gr = self.state, self.grid
        self._parallel_loops()
        self._fill_velocity_ghosts(s.vel)
        active = np.array(gr.active)
        for d in range(3):
            if gr.active[d]:
                predictor(self._scheme, d, s.vel, s.rho_face[d], s.void_fraction_face[d], s.void_fraction_mu,
                          s.inv_void_fraction_mu, s.rho, tuple(gr.width),
                          tuple(gr.dist), tuple(gr.area), gr.open_face[d], float(s.gravity[d]), s.source[d],
                          self._g, self._n, active, dt, s.ustar[d])

    def _projection(self, dt):
        s, pb = self.state, self.problem
        pb.assemble(s.rho_face, s.void_fraction_face, dt)
        it, err = self.pressure.project(pb, s, dt, self.singular)
        self.last_solve = (it, err)
        self.solve_iterations += it
        if not err <= self.pressure.tolerance:
            raise SimulationDiverged(
                f"the pressure solve ({self.pressure.name}) did not converge at t = {self.time:.6g} s "
                f"(step {self.steps + 1}, dt {dt:.3g} s): residual {err:.3g} after {it} iterations "
                f"(tolerance {self.pressure.tolerance:g}); raise fluid.pressure.max_iterations or lower fluid.cfl")

    def _check(self):
        s, gr = self.state, self.grid
        for d in range(3):
            if not gr.active[d]:
                continue
            idx = first_bad_face(s.vel[d], d, self._g, self._n, self.v_max)
            if idx[0] < 0:
                continue
            v = s.vel[d][tuple(i + g for i, g in zip(idx, gr.g))]
            where = tuple(float(gr.faces[e][idx[e]] if e == d else gr.centres[e][idx[e]]) for e in range(3))
            raise SimulationDiverged(
                f"the flow diverged at t = {self.time:.6g} s (step {self.steps}): velocity component "
                f"{'xyz'[d]} = {v:.4g} m/s at {tuple(round(w, 5) for w in where)} m "
                f"(limit fluid.v_max = {self.v_max:g} m/s); lower fluid.cfl or fluid.max_dt")

    # -- the phases (each ``phase(ctx)``) --------------------------------------------------
    def _time_step(self, ctx: StepContext) -> None:
        ctx.dt = self._choose_dt(ctx.t_limit, ctx.limits)

    def _free_surface(self, ctx: StepContext) -> None:
        s, gr, dt = self.state, self.grid, ctx.dt
        nsub = max(1, math.ceil(self._axis_rate * dt / self.vof_courant - 1e-9))     # per-axis Courant <= vof_courant
        work = {"indicator": s.work["indicator"], "flux": s.work["flux"], "ones": self._ones}
        for q in range(nsub):
            # with particles: the fluxes of the last projection (a_f u), and a moves to its new
            # value over the sub-steps (``VoidFractionInput``)
            face, a0, a1, source = self.coupling.free_surface_arguments(s, q, nsub, dt)
            self.water_outflow += self.free_surface.advect(gr, s.F, s.vel, dt / nsub, work, face, a0, a1, source)
        self.vof_substeps += nsub

    def _properties_phase(self, ctx: StepContext) -> None:
        self._properties()
        self.coupling.after_properties(self.state)

    def _viscosity_phase(self, ctx: StepContext) -> None:
        self._viscosity()

    def _momentum_phase(self, ctx: StepContext) -> None:
        self._momentum(ctx.dt)

    def _projection_phase(self, ctx: StepContext) -> None:
        self._projection(ctx.dt)

    def _turbulence(self, ctx: StepContext) -> None:
        self._parallel_loops()
        self._fill_velocity_ghosts(self.state.vel)
        self.turbulence.transport(self.state, self.grid, ctx.dt, self._scheme)

    def _end_of_step(self, ctx: StepContext) -> None:
        """The clock and the checks; the callbacks of a fluid-only run (a coupled model runs its own)."""
        self.close_step(ctx.dt)
        end_of_step_callbacks(self, ctx.dt)

    def close_step(self, dt: float) -> None:
        self.time += dt
        self.steps += 1
        self.dt = dt
        self._check()

