"""Probes: what a run records at every output time and sums up at the end.

A probe names its ``columns`` of timeseries.csv (units in the names),
``sample``s them from the model and gives its entries of summary.json from
the whole series (``summarise``: the times, its own columns, the model at the
end, and every column of the table by name).  The simulation only loops over
probes, so a new measurement is a new probe, not an edit of the run loop.  The
end-of-run metrics (bed height, deposit, terminal velocity) are probes without
columns.
"""
from __future__ import annotations

import math

import numpy as np

from .bed import bed_height, solid_fraction
from .contacts import contact_stats
from .deposit import deposit_metrics
from .dump import bottom_surge_radius, classify, cloud_numbers, mound
from .free_surface import column_level, front_position, leading_edge, linear_sloshing_period, zero_crossing_period


class Probe:
    columns: list[str] = []
    long_names: dict = {}          # column -> what it is, for history.h5 (``long_name``)

    def sample(self, model) -> list:
        return []

    def positions(self) -> dict:
        """Where the probe measures: {variable name: (value, units, long name)} for history.h5."""
        return {}

    def summarise(self, t: np.ndarray, values: np.ndarray, model, table: dict) -> dict:
        return {}


def _settled(model):
    """(positions, radii, velocities) of the mobile particles still in the domain."""
    p = model.dem.particles
    live = p.mobile & p.active
    return p.pos[live], p.radius[live], p.vel[live]


class BedProbe(Probe):
    """The settled bed at the end: its height h99 above ``floor_y`` [m] and, in 3D, its
    solid fraction over the cross-section ``area`` [m^2] (``diagnostics.bed``)."""

    def __init__(self, floor_y: float, area: float, dimension: int):
        self.floor_y, self.area, self.dimension = float(floor_y), float(area), int(dimension)

    def summarise(self, t, values, model, table):
        pos, r, _ = _settled(model)
        if not len(pos):
            return {}
        y = pos[:, 1] - self.floor_y
        h = bed_height(y, r)
        return {"bed_height_m": h,
                "solid_fraction": solid_fraction(y, r, self.area, h) if self.dimension == 3 else None}


class TerminalVelocityProbe(Probe):
    """The settling speed at the end [m/s], and how steady the fastest speed was over the
    last tenth of the run (relative spread of the ``max_speed_m_s`` column)."""

    def summarise(self, t, values, model, table):
        _, _, vel = _settled(model)
        if not len(vel):
            return {}
        sp = table["max_speed_m_s"]
        tail = sp[int(0.9 * len(sp)):]
        return {"terminal_velocity_m_s": float(-vel[:, 1].mean()),
                "terminal_velocity_spread_rel": float((tail.max() - tail.min()) / max(tail.mean(), 1e-12))
                if len(tail) else None}


class DepositProbe(Probe):
    """The deposit at the end (``diagnostics.deposit``) of the particles below ``top`` [m]:
    width, span90, height; ``bin_width`` and ``min_thickness`` [m], ``x_range`` the domain's."""

    def __init__(self, floor_y, top, bin_width, min_thickness, x_range):
        self.floor_y, self.top = float(floor_y), float(top)
        self.bin_width, self.min_thickness = float(bin_width), float(min_thickness)
        self.x_range = tuple(x_range)

    def summarise(self, t, values, model, table):
        pos, r, _ = _settled(model)
        if not len(pos):
            return {}
        dep = pos[:, 1] <= self.top
        if not dep.any():                    # nothing has reached the bed yet; the bound, for a redraw
            return {"deposit": {"n_particles": 0, "max_y_m": self.top}}
        return {"deposit": {**deposit_metrics(pos[dep, 0], pos[dep, 1], r[dep], self.floor_y, self.bin_width,
                                              self.min_thickness, self.x_range), "max_y_m": self.top}}


class ParticleProbe(Probe):
    """Kinetic energy, speed, contacts and losses of the mobile particles."""

    columns = ["kinetic_energy_J", "max_speed_m_s", "n_contacts", "max_overlap_rel", "n_particles_lost"]
    long_names = {"kinetic_energy_J": "kinetic energy of the mobile particles (translation and rotation)",
                  "max_speed_m_s": "largest speed of a mobile particle", "n_contacts": "number of contacts",
                  "max_overlap_rel": "largest contact overlap over the smaller diameter",
                  "n_particles_lost": "particles that left the domain"}

    def sample(self, model):
        dem = model.dem
        p = dem.particles
        live = p.mobile & p.active
        speed = float(np.sqrt((p.vel[live] ** 2).sum(axis=1)).max()) if live.any() else 0.0
        nc, overlap, _ = contact_stats(p.arrays(), dem.neighbors, dem.wall_arrays)
        return [p.kinetic_energy(), speed, int(nc), float(overlap), int(p.lost.sum())]

    def summarise(self, t, values, model, table):
        return {"kinetic_energy_J": float(values[-1, 0]), "max_overlap_rel": float(values[-1, 3])}


class ContactExtentProbe(Probe):
    """Where the strong contact forces are (SPEC §5, Fig. 6): the largest |x - x0|
    of a mobile bead whose summed contact force exceeds ``fraction`` of the
    largest one [m], and how many such beads there are."""

    columns = ["strong_contact_max_abs_x_m", "n_strong_contacts"]
    long_names = {"strong_contact_max_abs_x_m": "largest |x - x0| of a bead whose contact force exceeds 0.1 of "
                                                "the largest", "n_strong_contacts": "beads with such a contact force"}

    def __init__(self, x0=0.0, fraction=0.1):
        self.x0, self.fraction = float(x0), float(fraction)

    def sample(self, model):
        p = model.dem.particles
        live = p.mobile & p.active
        f = np.sqrt((p.contact_force[live] ** 2).sum(axis=1))
        if len(f) == 0 or f.max() <= 0:
            return [0.0, 0]
        strong = f > self.fraction * f.max()
        return [float(np.abs(p.pos[live][strong, 0] - self.x0).max()), int(strong.sum())]


class CloudProbe(Probe):
    """The falling cloud (SPEC §5, Fig. 5): how deep its front is, how wide it is,
    and the water's upflow inside it.  Beads below ``y_release`` count as the
    cloud; its width is the x range holding the middle 90 % of them; the upflow
    is the mean vertical water velocity over the wet cells the cloud occupies
    (beads' void fraction below 0.95) [m, m, m/s]."""

    columns = ["cloud_front_y_m", "cloud_width_m", "cloud_upflow_m_s", "cloud_upflow_max_m_s"]
    long_names = {"cloud_front_y_m": "height of the lowest falling bead (the cloud's front)",
                  "cloud_width_m": "horizontal extent of the falling beads",
                  "cloud_upflow_m_s": "mean upward water speed beside the cloud",
                  "cloud_upflow_max_m_s": "largest upward water speed beside the cloud"}

    def __init__(self, y_release):
        self.y_release = float(y_release)

    def sample(self, model):
        p = model.dem.particles
        live = p.mobile & p.active & (p.pos[:, 1] < self.y_release)
        if live.sum() < 2:
            return [self.y_release, 0.0, 0.0, 0.0]
        x = p.pos[live, 0]
        lo, hi = np.percentile(x, [5, 95])
        front = float(p.pos[live, 1].min() - p.radius[live].min())
        f = model.fluid
        a_p = model.void_fraction_particles         # a coupled model's: the probe needs both phases
        up, upmax = 0.0, 0.0
        if a_p is not None:
            cloud = (a_p < 0.95) & (f.water_fraction() > 0.5)
            if cloud.any():
                v = f.cell_velocity()[..., 1][cloud]
                up, upmax = float(v.mean()), float(v.max())
        return [front, float(hi - lo), up, upmax]


class HingeProbe(Probe):
    """The angle of a turning body (a door leaf, a half hull) against time [deg]: the first body
    of that name (the rows of one half hull share it), from its table or, for a free hinge, its
    state (``particles.motion``, ``particles.hinge``)."""

    def __init__(self, name: str, body: int):
        self.name, self.body = name, int(body)
        self.columns = [f"angle_{name}_deg"]
        self.long_names = {self.columns[0]: f"angle of {name} about its hinge (0: as written in the case)"}

    def sample(self, model):
        from ..particles.motion import body_state
        th, *_ = body_state(self.body, model.dem.bodies, model.dem.bodies_time())
        return [math.degrees(th)]


class WaterProbe(Probe):
    """Water volume and its conservation, the fastest flow, the fluid step."""

    columns = ["water_volume_m3", "water_outflow_m3", "water_volume_rel_error", "fluid_max_speed_m_s",
               "fluid_dt_s", "pressure_iterations"]
    long_names = {"water_volume_m3": "water volume in the grid (a F V summed)",
                  "water_outflow_m3": "water that left through open sides, summed",
                  "water_volume_rel_error": "water volume error relative to the start, outflow counted",
                  "fluid_max_speed_m_s": "largest water speed", "fluid_dt_s": "fluid time step",
                  "pressure_iterations": "pressure solver iterations of the last step"}

    def sample(self, model):
        f = model.fluid
        # the model's own water volume: a coupled model counts the particles' volume out
        return [model.water_volume(), f.water_outflow, model.water_volume_error(), f.max_speed(), model.dt,
                f.last_solve[0]]

    def summarise(self, t, values, model, table):
        err = values[:, 2]
        return {"water_volume_rel_error": float(np.abs(err).max()) if len(err) else None,
                "water_volume_m3": float(values[-1, 0]), "water_outflow_m3": float(values[-1, 1]),
                "fluid_max_speed_m_s": float(values[:, 3].max())}


class GaugeProbe(Probe):
    """Water level [m] at a gauge: the water height of the column at (x, z)."""

    def __init__(self, name, x, z=None):
        self.name, self.x, self.z = name, float(x), z
        self.columns = [f"gauge_{name}_m"]
        self.long_names = {self.columns[0]: f"water level at gauge {name} (x = {self.x:g} m)"}

    def positions(self):
        out = {f"gauge_{self.name}_x_m": (self.x, "m", f"x of gauge {self.name}")}
        if self.z is not None:
            out[f"gauge_{self.name}_z_m"] = (float(self.z), "m", f"z of gauge {self.name}")
        return out

    def sample(self, model):
        return [column_level(model.fluid, self.x, self.z)]

    def summarise(self, t, values, model, table):
        i = int(np.argmax(values[:, 0]))
        return {"gauges": {self.name: {"x_m": self.x, "max_level_m": float(values[i, 0]),
                                       "t_of_max_s": float(t[i])}}}


class PointProbe(Probe):
    """The water velocity [m/s] and pressure [Pa] at the point (x, y, z) [m]: each velocity
    component linear between its own faces (``markers.velocity_at``, as the markers move),
    the pressure linear between the cell centres (the CIC weights of the coupling)."""

    def __init__(self, name, x, y, z, dimension):
        self.name, self.at = name, (float(x), float(y), float(z))
        self.comps = "uv" if dimension == 2 else "uvw"
        self.columns = [f"point_{name}_{c}_m_s" for c in self.comps] + [f"point_{name}_p_Pa"]
        where = f"at point {name} ({', '.join(f'{v:g}' for v in self.at)}) m"
        self.long_names = {**{f"point_{name}_{c}_m_s": f"water velocity {a} {where}"
                              for c, a in zip(self.comps, "xyz")}, f"point_{name}_p_Pa": f"pressure {where}"}

    def positions(self):
        return {f"point_{self.name}_{a}_m": (v, "m", f"{a} of point {self.name}") for a, v in zip("xyz", self.at)}

    def sample(self, model):
        from ..coupling.interpolation import cic_grid, point_weights, uniform_scale
        from .markers import trilinear, velocity_at
        f = model.fluid
        c = cic_grid(f.grid)
        x, y, z = self.at
        scale = (uniform_scale(c.fx), uniform_scale(c.fy), uniform_scale(c.fz))
        u = velocity_at(x, y, z, *f.state.vel, c.cx, c.cy, c.cz, c.fx, c.fy, c.fz, c.g, c.flat, scale)
        # the pressure lives at the cell centres, without ghosts
        pv = trilinear(f.problem.p, *point_weights(c.cx, c.cy, c.cz, x, y, z, c.flat), 0, 0, 0, c.flat)
        return [float(v) for v in u[:len(self.comps)]] + [float(pv)]

    def summarise(self, t, values, model, table):
        speed = np.sqrt((values[:, :-1] ** 2).sum(axis=1))
        return {"points": {self.name: {"x_m": self.at[0], "y_m": self.at[1], "z_m": self.at[2],
                                       "max_speed_m_s": float(speed.max()), "p_min_Pa": float(values[:, -1].min()),
                                       "p_max_Pa": float(values[:, -1].max())}}}


class SloshingProbe(Probe):
    """The sloshing period at a gauge (from the downward zero crossings of its level about the
    still level) against linear theory for the mode the water started in (``summary.json``:
    ``sloshing``)."""

    def __init__(self, gauge, still_level, length, depth, mode, g):
        self.column = f"gauge_{gauge}_m"
        self.gauge, self.still = gauge, float(still_level)
        self.theory = linear_sloshing_period(length, depth, mode, g)

    def summarise(self, t, values, model, table):
        period, n = zero_crossing_period(table["t_s"], table[self.column] - self.still)
        out = {"gauge": self.gauge, "linear_theory_period_s": self.theory, "periods_measured": n}
        if n:
            out.update(period_s=period, period_error_rel=period / self.theory - 1.0)
        return {"sloshing": out}


class DamBreakProbe(Probe):
    """The surge front along the floor and the water height at the left wall
    (Martin & Moyce 1952), in metres from the left wall; scale them with
    Z = x / a, T = t sqrt(2 g / a) to compare with the experiment."""

    columns = ["front_x_m", "front_leading_x_m", "column_height_m"]
    long_names = {"front_x_m": "surge front along the floor from the left wall (Martin and Moyce)",
                  "front_leading_x_m": "farthest wet floor cell from the left wall",
                  "column_height_m": "water height at the left wall"}

    def __init__(self, column_width, column_height):
        self.a, self.h = float(column_width), float(column_height)

    def sample(self, model):
        f = model.fluid
        x0 = float(f.grid.faces[0][0])
        return [front_position(f) - x0, leading_edge(f) - x0, column_level(f, x0 + 1e-12, None)]

    def summarise(self, t, values, model, table):
        return {"column_width_m": self.a, "column_height_m": self.h,
                "front_final_x_m": float(values[-1, 0])}


class DumpProbe(Probe):
    """The outputs dredging engineers use (``diagnostics.dump``): the cloud's centroid depth,
    horizontal radius and descent speed, the bottom surge's radius and the fractions of the
    particles in the air, deposited and suspended, at every output time; the mound at the end.
    ``surface_y`` the still-water level and ``x0`` the release axis [m] (from the case, so that
    the probe keeps no state of its own); ``held_y`` [m]: the particles above it are held (in the
    air, in a hopper or a barge's hold) and neither deposited nor suspended (default: the still
    water; a barge's hold reaches below it, its keel is the level)."""

    columns = ["cloud_centroid_depth_m", "cloud_radius_m", "cloud_descent_speed_m_s", "bottom_surge_radius_m",
               "fraction_in_air", "fraction_deposited", "fraction_suspended"]
    long_names = {"cloud_centroid_depth_m": "depth of the suspended beads' centroid below the still water",
                  "cloud_radius_m": "horizontal RMS radius of the suspended beads about their centroid",
                  "cloud_descent_speed_m_s": "descent speed of the suspended beads (-mean v_y)",
                  "bottom_surge_radius_m": "radius of the bottom surge from the release axis",
                  "fraction_in_air": "fraction of the beads above the still water (or held in a barge's hold)",
                  "fraction_deposited": "fraction of the beads deposited (below the water, at rest, touching)",
                  "fraction_suspended": "fraction of the beads suspended in the water"}

    def __init__(self, surface_y, x0, floor_y, bin_width, diameter, x_range, dimension, slab_depth=None,
                 held_y=None):
        self.surface_y, self.x0, self.floor_y = float(surface_y), float(x0), float(floor_y)
        self.held_y = float(surface_y if held_y is None else min(held_y, surface_y))
        self.bin_width, self.diameter, self.x_range = float(bin_width), float(diameter), tuple(x_range)
        self.dimension, self.slab_depth = int(dimension), slab_depth

    def _state(self, model):
        p = model.dem.particles
        live = p.mobile & p.active
        touching = (p.contact_force[live] ** 2).sum(axis=1) > 0.0
        return p.pos[live], p.vel[live], p.radius[live], touching

    def sample(self, model):
        pos, vel, _, touching = self._state(model)
        n = max(len(pos), 1)
        air, dep, sus = classify(pos, vel, touching, self.held_y)
        depth, radius, speed = cloud_numbers(pos, vel, sus, self.surface_y, self.dimension)
        # Python numbers, as every probe gives: a row of them is its own checkpoint tree (``output.checkpoint``)
        return [depth, radius, speed, bottom_surge_radius(model.fluid, self.x0),
                float(air.sum() / n), float(dep.sum() / n), float(sus.sum() / n)]

    def mound_now(self, model):
        """(the mound's numbers, its thickness profile or map) of the deposited particles, or None."""
        pos, vel, r, touching = self._state(model)
        _, dep, _ = classify(pos, vel, touching, self.held_y)
        return mound(pos, r, dep, self.floor_y, self.bin_width, self.diameter, self.x_range, self.slab_depth)

    def summarise(self, t, values, model, table):
        m = self.mound_now(model)
        i = int(np.argmax(values[:, 2])) if len(values) else 0
        out = {"cloud": {"descent_speed_max_m_s": float(values[i, 2]) if len(values) else 0.0,
                         "t_of_descent_speed_max_s": float(t[i]) if len(t) else 0.0,
                         "bottom_surge_radius_max_m": float(values[:, 3].max()) if len(values) else 0.0,
                         "fraction_deposited_final": float(values[-1, 5]) if len(values) else 0.0}}
        if m is not None:
            out["mound"] = m[0]
        return out


def merge_summary(into: dict, extra: dict) -> None:
    for k, v in extra.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            into[k].update(v)
        else:
            into[k] = v
