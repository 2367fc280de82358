"""FluidModel: the liquid phase assembled from its parts, and its time step.

One fluid step, written out once as named phases:

    1. time step      adaptive: advective CFL, viscous and gravity-wave limits, a maximum
    2. free surface   water fraction carried by u^n (``free_surface``)
    3. properties     mixture density and viscosity at cells and faces (``properties``)
    4. viscosity      a (mu + mu_t), wall functions in the ghosts (``turbulence``)
    5. momentum       predictor u* with gravity and the coupling source (``momentum``)
    6. projection     pressure so that div(a u) = -da/dt, velocity corrected (``pressure``)
    7. turbulence     k and epsilon transported with u^(n+1)
    8. checks         NaN or a velocity past ``v_max`` stops the run with when and where

The coupling of the later issue fills ``void_fraction``, ``dvoid_dt`` and
``source`` (zero here: no particles) and calls the same step.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import SimulationDiverged
from ..grid import fill_scalar_ghosts, fill_velocity_ghosts, fill_water_ghosts
from .advection import Upwind
from .free_surface import THINCVOF
from .momentum import predictor
from .pressure import HSMAC, MultigridPCG, PressureProblem
from .properties import Fluids, face_average, face_density, mixture_cells
from .turbulence import Laminar
from .timestep import first_bad_face, max_courant_rate, max_kinematic_viscosity, water_depth


class FluidState:
    """Arrays of the liquid phase on a grid (padded, see ``grid.py``)."""

    def __init__(self, grid, gravity):
        self.grid = grid
        self.gravity = np.asarray(gravity, np.float64)
        self.gravity_magnitude = float(np.linalg.norm(self.gravity))
        self.vel = tuple(np.zeros(grid.face_shape(d)) for d in range(3))
        self.ustar = tuple(np.zeros(grid.face_shape(d)) for d in range(3))
        self.source = tuple(np.zeros(grid.face_shape(d)) for d in range(3))
        self.rho_face = tuple(np.ones(grid.face_shape(d)) for d in range(3))
        self.void_fraction_face = tuple(np.ones(grid.face_shape(d)) for d in range(3))
        self.F = grid.cells(0.0)
        self.void_fraction = grid.cells(1.0)
        self.dvoid_dt = grid.cells(0.0)
        self.rho = grid.cells(1.0)
        self.mu = grid.cells(0.0)
        self.mu_t = grid.cells(0.0)
        self.void_fraction_mu = grid.cells(0.0)
        self.k = grid.cells(0.0)
        self.eps = grid.cells(1.0)
        self.work = {name: grid.cells(0.0) for name in ("adv_k", "adv_e", "s2", "k_new", "e_new", "indicator")}
        self.work["flux"] = tuple(np.zeros(grid.face_shape(d)) for d in range(3))


class FluidModel:
    """Water and air on a staggered grid with a VOF surface.

    Parameters: ``grid`` (Grid), ``water_fraction`` (compact cells, from
    ``initial.initial_water_fraction``), ``fluids`` (Fluids), ``gravity``
    [m/s^2], ``advection`` (Upwind | TVD), ``pressure`` (MultigridPCG |
    HSMAC), ``free_surface`` (THINCVOF), ``turbulence`` (Laminar | KEpsilon),
    ``cfl`` the largest Courant number summed over axes, sum_d |u_d| dt / h_d [-] (<= 1),
    ``vof_courant`` the largest per-axis Courant number of a free-surface sub-step (<= 0.5), ``max_dt`` [s],
    ``v_max`` [m/s] a speed that stops the run as diverged, ``inflow_velocity``
    [m/s] the normal velocity of water entering through inlet sides.
    """

    def __init__(self, grid, water_fraction, fluids=None, gravity=(0.0, -9.81, 0.0), advection=None,
                 pressure=None, free_surface=None, turbulence=None, cfl=0.9, vof_courant=0.45, max_dt=0.01,
                 v_max=50.0, inflow_velocity=0.0):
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
        # inlet faces hold the inflow velocity, normal and into the domain
        for side in range(6):
            if grid.side_kind[side] == 3:
                d = side // 2
                sl = list(grid.interior_faces(d))
                sl[d] = grid.g[d] if side % 2 == 0 else grid.g[d] + grid.n[d]
                s.vel[d][tuple(sl)] = (1.0 if side % 2 == 0 else -1.0) * float(inflow_velocity) * \
                    (grid.flow_face[d][tuple(sl)] > 0)
        self._g, self._n = np.array(grid.g), np.array(grid.n)
        fill_water_ghosts(s.F, self._g, self._n, grid.side_kind)
        self.problem = PressureProblem(grid)
        self._p_prev, self._dt_prev = None, 0.0
        self.singular = not any(k == 2 for k in grid.side_kind)      # no open side: p up to a constant
        self.turbulence.initialise(s, grid)
        self._scheme = self.advection.params()
        self.time = 0.0
        self.steps = 0
        self.dt = 0.0
        self._dt_free = 0.0          # the last step before clipping to an output time
        self.external_limits: dict = {}   # limits set by a coupled model, by name [s]
        self.markers = None               # diagnostics.markers.Markers, for the pictures
        self.coupled = False              # set by a coupled model: the void fraction varies
        self._void_fraction_used = None
        self._void_fraction_face_used = None
        self._ones = tuple(np.ones(grid.face_shape(d)) for d in range(3)) + (grid.cells(1.0),)
        self.dt_limited_by = ""
        self.last_solve = (0, 0.0)
        self.solve_iterations = 0
        self.phase_time = {k: 0.0 for k in ("free_surface", "properties", "momentum", "projection", "turbulence")}
        gr = grid
        h = [gr.width[d][gr.g[d]:gr.g[d] + gr.n[d]] for d in range(3) if gr.active[d]]
        self._inv_h2_sum = sum(float((1.0 / hh ** 2).max()) for hh in h)
        self._h_min = min(float(hh.min()) for hh in h)
        self._h_min_horizontal = min(float(hh.min()) for d, hh in enumerate(h) if d != 1)
        self._properties()
        self.initial_water_volume = self.water_volume()
        self.water_outflow = 0.0      # water that left through open sides [m^3]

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
    def _choose_dt(self, t_limit: float) -> float:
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
            limits["gravity wave"] = self.cfl * self._h_min_horizontal / math.sqrt(s.gravity_magnitude * depth)
        limits.update(self.external_limits)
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

    def _fill_velocity_ghosts(self, vel):
        for d in range(3):
            if self.grid.active[d]:
                fill_velocity_ghosts(vel[d], d, self._g, self._n, self.grid.side_kind)

    def _momentum(self, dt):
        s, gr = self.state, self.grid
        self._fill_velocity_ghosts(s.vel)
        active = np.array(gr.active)
        for d in range(3):
            if gr.active[d]:
                predictor(self._scheme, d, s.vel, s.rho_face[d], s.void_fraction_face[d], s.void_fraction_mu, s.rho, tuple(gr.width),
                          tuple(gr.dist), tuple(gr.area), gr.open_face[d], float(s.gravity[d]), s.source[d],
                          self._g, self._n, active, dt, s.ustar[d])

    def _projection(self, dt):
        s, pb = self.state, self.problem
        pb.assemble(s.rho_face, s.void_fraction_face, dt)
        if isinstance(self.pressure, HSMAC):
            for d in range(3):
                s.vel[d][...] = s.ustar[d]
            pb.correct(s.vel, s.rho_face, dt)          # start from last step's pressure
            it, err = self.pressure.solve_velocity(pb, s.vel, s.rho_face, s.void_fraction_face, s.dvoid_dt, dt)
        else:
            pb.divergence(s.ustar, s.void_fraction_face, s.dvoid_dt, out=pb.rhs)
            pb.rhs *= -1.0
            # first guess: last pressure extrapolated linearly in time
            if self._p_prev is not None and self._dt_prev > 0:
                p_now = pb.p.copy()
                pb.p += (pb.p - self._p_prev) * (dt / self._dt_prev)
                self._p_prev = p_now
            else:
                self._p_prev = pb.p.copy()
            self._dt_prev = dt
            it, err = self.pressure.solve(pb, dt, self.singular)
            for d in range(3):
                s.vel[d][...] = s.ustar[d]
            pb.correct(s.vel, s.rho_face, dt)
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

    # -- the coupling's input ------------------------------------------------------------
    def set_void_fraction(self, start, end, rate) -> None:
        """The void fraction over the coming step (compact cells): ``start`` the one of the
        water the cells hold now, ``end`` after the step, ``rate`` = the volume source
        d(a)/dt of the projection [1/s].  The free surface carries a F from start to end."""
        s, sl = self.state, self.grid.interior()
        if self._void_fraction_used is None:
            self._void_fraction_used = s.void_fraction.copy()
        self._void_fraction_used[sl] = start
        s.void_fraction[sl] = end
        s.dvoid_dt[sl] = rate
        fill_scalar_ghosts(self._void_fraction_used, self._g, self._n)
        fill_scalar_ghosts(s.void_fraction, self._g, self._n)

    # -- the step ---------------------------------------------------------------------
    def step(self, t_limit: float = math.inf) -> float:
        """One fluid step, no later than ``t_limit``; returns its dt [s]."""
        dt = self.choose_dt(t_limit)
        self.advance_step(dt)
        return dt

    def choose_dt(self, t_limit: float = math.inf) -> float:
        """Phase 1: the step [s] the limits allow, no later than ``t_limit``."""
        return self._choose_dt(t_limit)

    def advance_step(self, dt: float) -> None:
        """Phases 2-8 over a step ``dt`` [s] chosen by ``choose_dt``."""
        import time as _t
        s, gr = self.state, self.grid
        c0 = _t.perf_counter()
        nsub = max(1, math.ceil(self._axis_rate * dt / self.vof_courant - 1e-9))
        work = {"indicator": s.work["indicator"], "flux": s.work["flux"], "ones": self._ones}
        coupled = self._void_fraction_used is not None
        for q in range(nsub):
            # with particles: the fluxes of the last projection (a_f u), and a moves to
            # its new value over the sub-steps
            a0 = a1 = None
            if coupled:
                a0 = self._void_fraction_used + (s.void_fraction - self._void_fraction_used) * (q / nsub)
                a1 = self._void_fraction_used + (s.void_fraction - self._void_fraction_used) * ((q + 1) / nsub)
            self.water_outflow += self.free_surface.advect(
                gr, s.F, s.vel, dt / nsub, work, self._void_fraction_face_used if coupled else None, a0, a1,
                s.dvoid_dt * (dt / nsub) if coupled else None)
        self.vof_substeps += nsub
        c1 = _t.perf_counter()
        self._properties()
        if self.coupled:
            self._void_fraction_face_used = tuple(a.copy() for a in s.void_fraction_face)
        self._viscosity()
        c2 = _t.perf_counter()
        self._momentum(dt)
        c3 = _t.perf_counter()
        self._projection(dt)
        c4 = _t.perf_counter()
        self._fill_velocity_ghosts(s.vel)
        self.turbulence.transport(s, gr, dt, self._scheme)
        c5 = _t.perf_counter()
        pt = self.phase_time
        pt["free_surface"] += c1 - c0
        pt["properties"] += c2 - c1
        pt["momentum"] += c3 - c2
        pt["projection"] += c4 - c3
        pt["turbulence"] += c5 - c4
        self.time += dt
        self.steps += 1
        self.dt = dt
        self._check()
        if self.markers is not None:
            self.markers.advect(self, dt)

    def advance_to(self, t: float) -> None:
        while self.time < t - 1e-12:
            self.step(t)
