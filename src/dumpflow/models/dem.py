"""DEMModel: the solid phase assembled from its parts.

It holds the particle set, walls, contact and rolling laws and the state of
the neighbour lists.  Its step is one phase, ``dem steps``: n DEM steps in one
compiled call (``particles.stepper.advance``, whose loop runs the DEM's own
named phases: neighbour lists, contacts, forces, integration), so that no
Python runs between DEM steps.  It keeps the contract of ``models.contract``;
``CoupledModel`` runs its ``step(n)`` as the sub-steps of a fluid step.
"""
from __future__ import annotations

import time as _time

import numpy as np

from .._numba import use_threads_for
from ..errors import DumpflowError, SimulationDiverged
from ..particles.contact_laws import LinearSpringDashpot, law_table
from ..particles.dashpot import DASHPOTS, PAIR_COLUMNS, exact_modes, keeps_rates
from ..particles.integrator import motion_masks
from ..particles.motion import body_arrays, move_bodies
from ..particles.neighbors import CellGrid, empty_neighbor_list
from ..particles.stepper import advance
from ..particles.tangential import NoRollingResistance
from ..particles.timestep import case_time_step
from ..particles.walls import wall_arrays
from .contract import end_of_step_callbacks


class DEMModel:
    """Particles, walls and contact laws; ``step(n)`` advances n DEM steps.

    Parameters: ``particles`` (ParticleSet), ``walls`` (wall objects),
    ``contact`` and ``rolling`` laws, ``gravity`` [m/s^2], ``dimension`` (2:
    motion in the x-y plane; 3), ``domain`` = (lower, upper) [m] outside of
    which a particle is lost, ``dt`` [s] or None for the automatic step,
    ``skin`` [m] of the Verlet lists (default 0.1 of the largest diameter),
    ``safety`` and ``steps_per_contact`` of the time step rule, ``v_ref``
    [m/s] the impact speed that linearises a nonlinear law, ``v_max`` [m/s]
    past which the run is stopped as diverged, ``fixed_motions``: pairs (motion, indices of
    fixed particles) of the rows that move (a wall's motion is its own ``motion``),
    ``dashpot``: the dashpots' scheme over a step (``particles.dashpot``: "explicit";
    "exponential", whose step is the spring's, ~6x longer for the paper's over-damped beads; or
    "exponential-tangential", the tangential dashpot alone exponential, ~2x longer).

    The bodies' clock is the model's time while ``bodies_clock_running`` (a settle stage stops
    it: the doors stay closed while the beads settle on them).
    """

    def __init__(self, particles, walls=(), contact=None, rolling=None, gravity=(0.0, -9.81, 0.0),
                 dimension=3, domain=None, dt=None, skin=None, safety=0.25, steps_per_contact=20.0,
                 v_ref=2.0, v_max=100.0, fixed_motions=(), materials=(), dashpot="explicit"):
        self.particles = particles
        self.walls = list(walls)
        self.contact = contact or LinearSpringDashpot()
        # the contact laws of materials 1.. (``particles.material``; 0 is ``contact``), as a table of
        # materials x materials, each pair's law the mixture of its two (``contact_laws.mixed_with``)
        try:
            self.contact_table = law_table([self.contact] + list(materials))
        except ValueError as e:
            raise DumpflowError(str(e)) from None
        self._law_rows = np.array([law.params() for law in self.contact_table], np.float64)
        self.rolling = rolling or NoRollingResistance()
        self.gravity = np.asarray(gravity, np.float64)
        self.dimension = int(dimension)
        self.wall_arrays, self.wall_names = wall_arrays(self.walls)
        p = particles
        if domain is None:
            domain = (p.pos.min(axis=0) - 1.0, p.pos.max(axis=0) + 1.0)
        self.lower = np.asarray(domain[0], np.float64)
        self.upper = np.asarray(domain[1], np.float64)
        mob = p.mobile
        if not mob.any():
            raise DumpflowError("the case has no mobile particles")
        if dashpot not in DASHPOTS:
            raise DumpflowError(f"dem.dashpot = {dashpot!r}: choose one of {sorted(DASHPOTS)}")
        self.dashpot = dashpot
        self.dashpot_scheme = DASHPOTS[dashpot]
        # each particle's damping rates (S_n, S_t) [1/s] of the last step: the exponential dashpots'
        self.damping_rates = np.zeros((len(p) if keeps_rates(dashpot) else 0, 2))
        try:
            self.dt, self.time_step_limit = case_time_step(
                self.contact_table, float(p.mass[mob].min()), float(p.radius[mob].min()), v_ref, safety,
                steps_per_contact, dt, exact_modes=exact_modes(dashpot))
        except ValueError as e:
            raise DumpflowError(str(e)) from None
        # the largest DEM step a coupled model may use: the user's dem.dt when given, else the limit
        self.dt_max = self.dt
        self.skin = float(skin if skin is not None else 0.2 * p.radius.max())
        self.v_max = float(v_max)
        self.tmask, self.rmask = motion_masks(self.dimension)
        self.grid = CellGrid(self.lower, self.upper, float(p.radius.max()), self.skin, len(p))
        self.time = 0.0
        self.bodies = self._bodies(fixed_motions)
        self.bodies_clock_running = True
        move_bodies(self.bodies, self.bodies_time(), p.pos, p.vel, p.omega, self.wall_arrays)
        self.wall_hist = np.zeros((len(p), len(self.wall_arrays.kind), 3))
        self.neighbors = self.grid.build(
            p.arrays(), empty_neighbor_list(len(p), PAIR_COLUMNS[type(self.dashpot_scheme)]), self.wall_arrays)
        self.time = 0.0
        self.steps = 0
        self.rebuilds = 1
        self.on_step_end: list = []
        self.phase_time = {"dem steps": 0.0}

    def _bodies(self, fixed_motions):
        """The moving bodies: each fixed-particle row with a motion, each wall with one."""
        motions, pm, wm = [], [], []
        for motion, idx in fixed_motions:
            idx = np.asarray(idx, np.int64)
            if self.particles.mobile[idx].any():
                raise DumpflowError("a prescribed motion is for fixed particles only (internal error)")
            motions.append(motion)
            pm.append(idx)
            wm.append([])
        row = 0
        for w in self.walls:
            n = len(w.rows())
            if w.motion is not None:
                motions.append(w.motion)
                pm.append([])
                wm.append(list(range(row, row + n)))
            row += n
        try:
            return body_arrays(motions, pm, wm, self.particles.pos, self.wall_arrays, self.particles.mass,
                               self.particles.radius)
        except ValueError as e:
            raise DumpflowError(str(e)) from None

    def bodies_time(self) -> float:
        """The clock of the prescribed motions [s]: the model's time, or before all of them
        (their first row) while the clock is stopped."""
        return self.time if self.bodies_clock_running else -1e300

    # -- the contract (models.contract) -------------------------------------------------
    @property
    def dem(self):
        return self

    @property
    def fluid(self):
        return None

    @property
    def phases(self) -> tuple:
        return ("dem steps",)

    def release(self) -> None:
        """The settle stage is over: nothing of the DEM's own changes (its clock is reset by the
        settle stage; ``bodies_clock_running`` starts the prescribed motions)."""

    # -- walls that open (the hopper gate) --------------------------------------
    def set_walls_enabled(self, name: str, enabled: bool) -> int:
        hit = [i for i, n in enumerate(self.wall_names) if n == name]
        self.wall_arrays.enabled[hit] = enabled
        return len(hit)

    # -- the step ------------------------------------------------------------------
    def advance_to(self, t: float) -> None:
        """DEM steps up to time t [s] (to the nearest step), then the end-of-step callbacks."""
        t0 = _time.perf_counter()
        self.step(max(0, int(round((t - self.time) / self.dt))))
        self.phase_time["dem steps"] += _time.perf_counter() - t0
        end_of_step_callbacks(self, self.dt)

    def step(self, nsteps: int) -> None:
        """``nsteps`` DEM steps of ``dt`` in one compiled call."""
        p = self.particles
        use_threads_for(len(p))
        nl, done, rebuilds, _, bad = advance(
            int(nsteps), p.arrays(), self.neighbors, self.wall_arrays, self.wall_hist,
            self.contact.params(), self._law_rows, p.material, self.rolling.params(),
            self.dt, self.gravity, p.external_force, p.force, p.torque, p.contact_force,
            self.tmask, self.rmask, self.lower, self.upper, self.grid.lower, 1.0 / self.grid.size,
            self.grid.shape, self.skin, self.v_max, p.lost, p.drag_k, p.drag_vel, p.drag_impulse,
            self.bodies, self.bodies_time(), self.dashpot_scheme, self.damping_rates)
        self.neighbors = nl
        self.steps += done
        self.rebuilds += rebuilds
        self.time += done * self.dt
        if bad >= 0:
            raise SimulationDiverged(
                f"the DEM diverged at t = {self.time:.6g} s (step {self.steps}): particle {bad} at "
                f"{tuple(round(float(v), 5) for v in p.pos[bad])} m has velocity "
                f"{tuple(round(float(v), 4) for v in p.vel[bad])} m/s "
                f"(limit {self.v_max} m/s); lower dem.dt (now {self.dt:.3g} s)")
