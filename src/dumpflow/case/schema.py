"""The case schema: what a case TOML may contain.

The keys are the keyword names of the objects they build (contact laws,
walls, insertion, fixed-particle lines are those objects themselves), so
this schema is the reference documentation of a case.  All lengths in
metres, times in seconds, densities in kg/m^3.
"""
from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..models.dem import DEMModel
from ..particles.contact_laws import HertzMindlin, LinearSpringDashpot
from .defaults import default
from ..particles.fixed import FixedParticleLine
from ..particles.grading import Grading, Material
from ..particles.insertion import Insertion
from ..particles.tangential import ConstantRollingTorque, NoRollingResistance
from ..particles.walls import Wall, check_box_order
from .fluid_schema import CouplingSpec, DamBreak, FluidSpec, Gauge, Point
from .geometry import grid_faces
from .barge import Barge
from .solids import MAX_HISTORY_BYTES, Solid
from .motions import check_motions

Vec3 = tuple[float, float, float]

# the most records a run may keep in memory and write: a typo in an interval otherwise
# allocated gigabytes before failing (time.output_interval = 1e-9: 5 GB, MemoryError)
MAX_ROWS, MAX_FRAMES, MAX_BINS = 1_000_000, 100_000, 1_000_000


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class Domain(_Section):
    """The box that holds the simulation [m]; a particle that leaves it is lost.
    In 2D the z extent is zero (a flat axis)."""

    lower: Vec3 = Field(..., description="lower corner (x, y, z) [m]")
    upper: Vec3 = Field(..., description="upper corner (x, y, z) [m]; in 2D the same z as lower")

    @model_validator(mode="after")
    def _order(self):
        check_box_order(self.lower, self.upper, "domain")
        return self


class Particles(_Section):
    """The mobile particles: ``count`` spheres of one ``diameter`` and ``density``; with
    ``coarse_graining`` = k > 1 each sphere is a parcel k times the grains' diameter standing for
    k^3 of them (the contact law scaled, the drag per grain: ``contact_laws.coarse_grained``,
    ``coupling.exchange``)."""

    count: int = Field(..., gt=0, description="number of mobile spheres (parcels when coarse-grained) [-]")
    diameter: float | None = Field(None, gt=0, description=(
        "the grains' diameter [m] (a parcel's is coarse_graining times it); or give grading"))
    grading: Grading | None = Field(None, description=(
        "graded material instead of one diameter: {type = \"sieve\", sizes = [...], passing = [...]} or "
        "{type = \"lognormal\", d50, sigma_g} (by mass; particles.grading)"))
    density: float | None = Field(None, gt=0, description="the grains' density [kg/m^3]; or give materials")
    materials: list[Material] | None = Field(None, min_length=1, description=(
        "several materials, each {name, density, mass_fraction}, instead of one density"))
    coarse_graining: float = Field(1.0, ge=1.0, le=1000.0, description=(
        "k: each sphere a parcel of k^3 grains, k times their diameter (1: one sphere per grain) [-]"))
    insertion: Insertion

    @model_validator(mode="after")
    def _one_of_each(self):
        if (self.diameter is None) == (self.grading is None):
            raise ValueError("give particles.diameter (one size) or particles.grading (a size distribution), "
                             "one of them")
        if (self.density is None) == (self.materials is None):
            raise ValueError("give particles.density (one material) or particles.materials (several, each with "
                             "its density and mass fraction), one of them")
        if self.materials is not None:
            total = sum(m.mass_fraction for m in self.materials)
            if abs(total - 1.0) > 1e-6:
                raise ValueError(f"particles.materials: the mass fractions add up to {total:g}; they must add up "
                                 f"to 1")
        return self

    @property
    def sphere_diameter(self) -> float:
        """The largest simulated sphere's diameter [m]: the grains' (the largest size of a grading),
        times the coarse-graining factor."""
        d = self.diameter if self.grading is None else self.grading.largest
        return d * self.coarse_graining

    @property
    def smallest_sphere_diameter(self) -> float:
        d = self.diameter if self.grading is None else self.grading.smallest
        return d * self.coarse_graining

    @property
    def grain_diameter(self) -> float:
        """The largest grain's diameter [m]."""
        return self.diameter if self.grading is None else self.grading.largest

    @property
    def lightest_density(self) -> float:
        return self.density if self.materials is None else min(m.density for m in self.materials)


ContactSpec = Annotated[LinearSpringDashpot | HertzMindlin, Field(discriminator="type")]
RollingSpec = Annotated[NoRollingResistance | ConstantRollingTorque, Field(discriminator="type")]


class DEM(_Section):
    """Discrete element method settings."""

    contact: ContactSpec = Field(default_factory=LinearSpringDashpot)
    rolling: RollingSpec = Field(default_factory=NoRollingResistance)
    dt: Annotated[float, Field(gt=0)] | Literal["auto"] = Field("auto", description=(
        "DEM time step [s] (> 0), or 'auto' for the stable limit"))
    dashpot: Literal["explicit", "exponential", "exponential-tangential"] = Field(
        default(DEMModel, "dashpot"), description=(
            "the contacts' dashpots over a step: 'explicit' (the force of this step's velocity), 'exponential' "
            "(each dashpot slowed so that it decays the relative velocity as exp(-c dt / m*) over a step: the step "
            "is then the spring's, ~6x longer for the paper's over-damped beads), or 'exponential-tangential' "
            "(the tangential dashpot alone so: the step is the normal mode's explicit bound, ~2x longer)"))
    safety: float = Field(default(DEMModel, "safety"), gt=0, le=1, description="fraction of the single-contact stability bound used [-]")
    steps_per_contact: float = Field(default(DEMModel, "steps_per_contact"), ge=5, description="steps that must resolve the contact period [-]")
    skin: float | None = Field(None, gt=0, description="Verlet-list skin [m]; default 0.1 x the largest diameter")
    v_ref: float = Field(default(DEMModel, "v_ref"), gt=0, description="impact speed that linearises a nonlinear law for the step [m/s]")
    v_max: float = Field(default(DEMModel, "v_max"), gt=0, description="a particle faster than this stops the run as diverged [m/s]")


class Time(_Section):
    end: float = Field(..., gt=0, description="simulated time after release [s]")
    output_interval: float = Field(0.01, gt=0, description="time between rows of timeseries.csv [s]")


class Settle(_Section):
    """Preparation before t = 0: let the inserted particles come to rest with
    the walls named in ``release_walls`` in place, then remove those walls."""

    enabled: bool = Field(False, description="let the inserted particles settle (DEM only) before the release")
    max_time: float = Field(3.0, gt=0, description="longest settling time [s]")
    kinetic_energy_ratio: float = Field(1e-6, gt=0, lt=1,
                                        description="at rest when KE < this x the peak KE [-]")
    release_walls: list[str] = Field(default_factory=lambda: ["gate"], description=(
        "names of the walls removed at the release (t = 0), e.g. the gate under the hopper"))
    reuse: bool = Field(True, description=(
        "pour in the bed an earlier run settled from the same particles, walls, laws and code "
        "(kept in ~/.cache/dumpflow/settled; the same bed to the bit) instead of settling again"))


class Deposit(_Section):
    """How the deposit is measured (SPEC §4): width where the bed is at least
    ``min_thickness`` thick, height = its greatest thickness, on x bins of ``bin_width``."""

    floor_y: float = Field(0.0, description="height of the floor the thickness is measured from [m]")
    max_y: float | None = Field(None, description=(
        "particles above this height are not deposit (in the air or still in the hopper) [m]; default: the "
        "still-water level above the release axis, or the top of the domain without a fluid"))
    bin_width: float | None = Field(None, gt=0, description="default: one particle diameter [m]")
    min_thickness: float | None = Field(None, gt=0, description="default: one particle diameter [m]")
    reference_width: float | None = Field(None, gt=0, description=(
        "a measured deposit width to draw beside the run's (deposit.png), e.g. the study's 0.32 m [m]"))


class Output(_Section):
    """What a run writes beyond the contract files."""

    markers: int = Field(0, ge=0, le=10_000_000, description="massless marker particles carried by the water, for pictures [-]")
    snapshot_times: list[float] = Field(default_factory=list, description="times of the snapshot figures [s]")
    contact_force_times: list[float] = Field(default_factory=list, description="times of the contact-force figures [s]")
    figures: bool = Field(True, description="write PNG figures into figures/ (needs matplotlib)")
    paraview_interval: float | None = Field(None, ge=0, description=(
        "time between ParaView frames in paraview/ [s]; default: 10 output intervals; 0: none"))
    animation_interval: float = Field(0.0, ge=0, description=(
        "time between the frames of figures/animation.mp4 (water and beads) [s]; 0: no animation"))
    animation_format: Literal["mp4", "gif"] = Field("mp4", description=(
        "mp4: H.264 through imageio-ffmpeg (its own ffmpeg binary; plays everywhere, small); gif: Pillow"))
    checkpoint_interval: float = Field(0.1, ge=0, description=(
        "simulated time between checkpoints (checkpoint.npz, for dumpflow resume) [s]; 0: only at the end "
        "and on a signal"))


class Case(_Section):
    """A dumpflow case: particles, fluid, or both."""

    name: str = Field("case", pattern=r"^[A-Za-z0-9][A-Za-z0-9_.\-]{0,99}$", description=(
        "the case's name; the default output folder is runs/NAME (letters, digits, '_', '-', '.'; no path)"))
    description: str = Field("", description="one line shown by dumpflow cases")
    dimension: Literal[2, 3] = Field(3, description="2: motion in the x-y plane (z flat); 3")
    gravity: Vec3 = Field((0.0, -9.81, 0.0), description="gravitational acceleration [m/s^2]; y is up")
    domain: Domain | None = Field(None, description="required unless a scenario (dam_break) sets it")
    particles: Particles | None = None
    fluid: FluidSpec | None = None
    coupling: CouplingSpec = Field(default_factory=CouplingSpec)
    gauges: list[Gauge] = Field(default_factory=list)
    points: list[Point] = Field(default_factory=list, description=(
        "point probes: the water velocity [m/s] and pressure [Pa] at named points, in timeseries.csv"))
    dam_break: DamBreak | None = None
    barge: Barge | None = Field(None, description=(
        "a split-hopper barge over a basin (2D): sets the domain, the load, the hull, the walls, the settle "
        "stage and the water (case.barge)"))
    fixed_particles: list[FixedParticleLine] = Field(default_factory=list)
    walls: list[Wall] = Field(default_factory=list)
    solids: list[Solid] = Field(default_factory=list, description=(
        "your own geometry: closed polygons (2D) or STL meshes (3D), walls for the particles and obstacles "
        "for the water (case.solids)"))
    dem: DEM = Field(default_factory=DEM)
    output: Output = Field(default_factory=Output)
    time: Time
    settle: Settle = Field(default_factory=Settle)
    deposit: Deposit | None = None
    metrics: list[Literal["bed", "deposit", "terminal_velocity", "contact_extent", "cloud"]] = Field(default_factory=list,
                                                     description="extra results in summary.json")

    @model_validator(mode="after")
    def _flat(self):
        if self.dam_break is not None:
            self._apply_dam_break()
        if self.barge is not None:
            self._apply_barge()
        if self.solids:
            self._apply_solids()
        if self.domain is None:
            raise ValueError("domain is required: domain = {lower = [x, y, z], upper = [x, y, z]} [m]")
        if self.particles is None and self.fluid is None:
            raise ValueError("the case has neither particles nor fluid: give [particles], [fluid] or both")
        if self.points and self.fluid is None:
            raise ValueError(f"points: {[q.name for q in self.points]} measure the water, and the case has no "
                             f"[fluid]; remove them or add a fluid")
        names = [q.name for q in self.points]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"points: the names {dup} are used twice; each point needs its own name")
        if self.particles is None:
            if self.settle.enabled:
                raise ValueError("settle.enabled needs particles")
            if self.metrics:
                raise ValueError(f"metrics {self.metrics} need particles")
        flat = self.domain.upper[2] == self.domain.lower[2]
        if self.dimension == 2 and not flat:
            raise ValueError("dimension = 2 needs a flat domain: domain.lower z == domain.upper z")
        if self.dimension == 3 and flat:
            raise ValueError("dimension = 3 needs a domain of non-zero z extent (or set dimension = 2)")
        self._check_outputs()
        check_motions(self)
        if self.fluid is not None:
            self._check_fluid()
            if self.particles is not None:           # the 2D slab keys, refused in 3D
                self.coupling.representation(self.dimension, self.particles.count, self.particles.sphere_diameter)
        return self

    def _check_outputs(self):
        t, o = self.time, self.output
        counts = [("time.output_interval", t.output_interval, MAX_ROWS, "rows of timeseries.csv")]
        for key, v in (("output.paraview_interval", o.paraview_interval), ("output.animation_interval",
                       o.animation_interval), ("output.checkpoint_interval", o.checkpoint_interval)):
            if v:
                counts.append((key, v, MAX_FRAMES, "frames"))
        for key, v, most, what in counts:
            n = t.end / v
            if n > most:
                raise ValueError(f"{key} = {v:g} s over time.end = {t.end:g} s gives {n:.3g} {what}; at most "
                                 f"{most:,} (raise {key} to at least {t.end / most:.3g} s)")
        for key in ("snapshot_times", "contact_force_times"):
            bad = [x for x in getattr(o, key) if x < 0.0]
            if bad:
                raise ValueError(f"output.{key}: {bad} are before the release (t = 0); times are >= 0 s")
            if len(getattr(o, key)) > 1000:
                raise ValueError(f"output.{key}: {len(getattr(o, key))} times; at most 1,000 figures")
        if self.deposit is not None and self.deposit.bin_width is not None and self.domain is not None:
            n = (self.domain.upper[0] - self.domain.lower[0]) / self.deposit.bin_width
            if n > MAX_BINS:
                raise ValueError(f"deposit.bin_width = {self.deposit.bin_width:g} m gives {n:.3g} bins across the "
                                 f"domain; at most {MAX_BINS:,}")
        names = [g.name for g in self.all_gauges()]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"gauges: the names {dup} are used twice; each gauge needs its own name")

    def sloshing_mode(self):
        """(still level [m], mode) when the water starts as one sloshing mode (a ``level`` region
        with an amplitude), else None."""
        regions = self.fluid.water if self.fluid is not None else []
        if len(regions) == 1 and getattr(regions[0], "type", "") == "level" and regions[0].amplitude != 0.0:
            return float(regions[0].level), int(regions[0].mode)
        return None

    def all_gauges(self) -> list[Gauge]:
        return list(self.gauges) + (list(self.dam_break.gauges) if self.dam_break is not None else [])

    def _apply_dam_break(self):
        """The tank and the water column of the dam-break scenario."""
        from ..fluid.initial import WaterBox
        db = self.dam_break
        if db.column_width >= db.tank_length:
            raise ValueError(f"dam_break.column_width = {db.column_width} m does not fit in "
                             f"dam_break.tank_length = {db.tank_length} m: the water would be placed outside the tank")
        if db.column_height >= db.tank_height:
            raise ValueError(f"dam_break.column_height = {db.column_height} m does not fit under "
                             f"dam_break.tank_height = {db.tank_height} m: the water would be placed outside the tank")
        if (db.tank_depth == 0.0) != (self.dimension == 2):
            raise ValueError("dam_break.tank_depth must be 0 in 2D and positive in 3D")
        dom = Domain(lower=(0.0, 0.0, 0.0), upper=(db.tank_length, db.tank_height, db.tank_depth))
        if self.domain is not None and self.domain != dom:
            raise ValueError(f"with dam_break the tank sets the domain ({dom.lower}..{dom.upper} m); "
                             f"remove domain or set dam_break.tank_length/tank_height instead")
        self.domain = dom
        if self.fluid is None:
            raise ValueError("dam_break needs a [fluid] section (at least fluid.grid)")
        col = WaterBox(lower=(0.0, 0.0, 0.0), upper=(db.column_width, db.column_height, db.tank_depth or 1.0))
        if self.fluid.water and self.fluid.water != [col]:
            raise ValueError("with dam_break the water column comes from dam_break.column_width/column_height; "
                             "remove fluid.water")
        self.fluid.water = [col]

    def _apply_solids(self):
        """The solids' surfaces as walls (their cells are the fluid grid's, ``build_grid``)."""
        from pydantic import TypeAdapter
        for i, sol in enumerate(self.solids):
            if self.dimension == 2 and sol.type != "polygon":
                raise ValueError(f"solids.{i}: a 2D case takes polygon solids (an STL mesh is 3D)")
            if self.dimension == 3 and sol.type != "stl":
                raise ValueError(f"solids.{i}: a 3D case takes STL solids (a polygon is a 2D outline)")
            if not sol.walls:
                continue
            specs = sol.wall_specs()
            if self.particles is not None:
                need = 24.0 * (self.particles.count + 1) * (len(self.walls) + len(specs))
                if need > MAX_HISTORY_BYTES:
                    raise ValueError(f"solids.{i}: {len(specs):,} walls for {self.particles.count:,} particles need "
                                     f"{need / 1e9:.3g} GB of contact history; use a coarser mesh, or set "
                                     f"solids.{i}.walls = false (the water still sees it)")
            walls = [TypeAdapter(Wall).validate_python(w) for w in specs]
            if all(w in self.walls for w in walls):
                continue                       # a resolved case.toml holds them already
            self.walls = list(self.walls) + walls

    def _apply_barge(self):
        """The sections of the split-hopper barge (``case.barge``); refuses the ones it sets."""
        from pydantic import TypeAdapter
        from ..fluid.initial import WaterLevel
        b = self.barge
        if self.fluid is None:
            raise ValueError("barge needs a [fluid] section (at least fluid.grid)")
        sec = b.sections(self.dimension)
        f = self.fluid
        want = {"domain": Domain(**sec["domain"]), "particles": Particles(**sec["particles"]),
                "walls": [TypeAdapter(Wall).validate_python(w) for w in sec["walls"]],
                "fixed_particles": [FixedParticleLine(**r) for r in sec["fixed_particles"]],
                "settle": self.settle.model_copy(update=sec["settle"]),
                "fluid.lower": tuple(sec["fluid_box"]["lower"]), "fluid.upper": tuple(sec["fluid_box"]["upper"]),
                "fluid.water": [WaterLevel(**w) for w in sec["water"]], "fluid.inflow_velocity": b.current,
                "fluid.inflow_depth": b.water_depth if b.current > 0 else None,
                "fluid.inflow_profile": b.current_profile if b.current > 0 else "uniform",
                "coupling.slab_depth": b.slab_depth() if self.dimension == 2 else None}
        have = {"domain": self.domain, "particles": self.particles, "walls": self.walls,
                "fixed_particles": self.fixed_particles, "settle": self.settle, "fluid.lower": f.lower,
                "fluid.upper": f.upper, "fluid.water": f.water, "fluid.inflow_velocity": f.inflow_velocity,
                "fluid.inflow_depth": f.inflow_depth, "fluid.inflow_profile": f.inflow_profile,
                "coupling.slab_depth": self.coupling.slab_depth}
        given = [k for k in ("domain", "particles", "walls", "fixed_particles") if k in self.model_fields_set]
        given += ["settle"] if {"enabled", "release_walls"} & self.settle.model_fields_set else []
        given += [f"fluid.{k}" for k in ("lower", "upper", "water", "inflow_velocity", "inflow_depth", "inflow_profile")
                  if k in f.model_fields_set]
        given += ["coupling.slab_depth"] if "slab_depth" in self.coupling.model_fields_set else []
        # a key the barge sets may be given only as the barge sets it (a run folder's resolved case.toml)
        dump = lambda v: TypeAdapter(type(v)).dump_python(v, mode="json") if v is not None else None  # noqa: E731
        differ = [k for k in given if dump(have[k]) != dump(want[k])]
        if "represents" in self.coupling.model_fields_set:
            differ.append("coupling.represents")
        if b.current > 0:
            differ += [f"fluid.sides.{k}" for k in ("-x", "+x") if f.sides[k] not in ("no-slip", sec["fluid_sides"][k])]
        if differ:
            raise ValueError(f"with barge the barge sets {differ}; remove them, or change the barge's keys instead")
        self.domain, self.particles, self.walls = want["domain"], want["particles"], want["walls"]
        self.fixed_particles, self.settle = want["fixed_particles"], want["settle"]
        f.lower, f.upper, f.water = want["fluid.lower"], want["fluid.upper"], want["fluid.water"]
        f.sides.update(sec["fluid_sides"])
        f.inflow_velocity, f.inflow_depth, f.inflow_profile = (want["fluid.inflow_velocity"], want["fluid.inflow_depth"],
                                                               want["fluid.inflow_profile"])
        self.coupling.slab_depth = want["coupling.slab_depth"]
        # the load in the hold is not deposited: the bed's particles are those below the keel
        if self.deposit is None:
            self.deposit = Deposit(floor_y=0.0, max_y=b.keel)
        elif self.deposit.max_y is None:
            self.deposit = self.deposit.model_copy(update={"max_y": b.keel})

    def fluid_box(self):
        """(lower, upper) of the fluid grid [m]."""
        f = self.fluid
        lo = np.asarray(f.lower if f.lower is not None else self.domain.lower, float)
        hi = np.asarray(f.upper if f.upper is not None else self.domain.upper, float)
        return lo, hi

    def _check_fluid(self):
        lo, hi = self.fluid_box()
        f = self.fluid
        dlo, dhi = np.asarray(self.domain.lower), np.asarray(self.domain.upper)
        if np.any(lo < dlo - 1e-12) or np.any(hi > dhi + 1e-12) or np.any(hi[:2] <= lo[:2]):
            raise ValueError(f"fluid.lower/upper {tuple(lo)}..{tuple(hi)} m must be an increasing box inside "
                             f"the domain {self.domain.lower}..{self.domain.upper} m")
        if (hi[2] == lo[2]) != (self.dimension == 2):
            raise ValueError("fluid.lower/upper: the z extent must be 0 in 2D and positive in 3D")
        for i, w in enumerate(f.water):
            try:
                w.check(lo, hi)
            except ValueError as e:
                raise ValueError(f"fluid.water.{i}: {e}") from None
        for i, ob in enumerate(f.obstacles):
            for d, a in enumerate("xyz"):
                if d == 2 and self.dimension == 2:
                    continue
                if not (lo[d] - 1e-12 <= ob.lower[d] < ob.upper[d] <= hi[d] + 1e-12):
                    raise ValueError(f"fluid.obstacles.{i}: {a} range {ob.lower[d]}..{ob.upper[d]} m must be "
                                     f"increasing and inside the domain {lo[d]}..{hi[d]} m")
        faces = grid_faces(self)           # raises ValueError with the parameter named
        pa = self.particles
        if pa is not None and pa.coarse_graining > 1.0:
            h = min(float(np.diff(fc).min()) for d, fc in enumerate(faces) if not (d == 2 and self.dimension == 2))
            most = h / (self.coupling.min_cell_diameters * pa.grain_diameter)
            if pa.sphere_diameter * self.coupling.min_cell_diameters > h * (1 + 1e-12):
                raise ValueError(f"particles.coarse_graining = {pa.coarse_graining:g} makes parcels "
                                 f"{pa.sphere_diameter:.4g} m across; the void fraction needs fluid cells of "
                                 f"{self.coupling.min_cell_diameters:g} parcel diameters and the smallest is "
                                 f"{h:.4g} m: at most coarse_graining = {max(most, 1.0):.3g} here (or coarser cells)")
        for g in self.all_gauges():
            if not faces[0][0] <= g.x <= faces[0][-1]:
                raise ValueError(f"gauge {g.name}: x = {g.x} m is outside the domain of the fluid {lo[0]}..{hi[0]} m")
            if g.z is not None and self.dimension == 3 and not faces[2][0] <= g.z <= faces[2][-1]:
                raise ValueError(f"gauge {g.name}: z = {g.z} m is outside the fluid {lo[2]}..{hi[2]} m")
        for i, q in enumerate(self.points):
            for d, (a, v) in enumerate((("x", q.x), ("y", q.y), ("z", q.z))):
                if v is None or (d == 2 and self.dimension == 2):
                    continue
                if not faces[d][0] <= v <= faces[d][-1]:
                    raise ValueError(f"points.{i} ({q.name}): {a} = {v} m is outside the fluid grid "
                                     f"{faces[d][0]:g}..{faces[d][-1]:g} m")
        if self.dimension == 2:
            if "open" in (f.sides["-z"], f.sides["+z"]):
                raise ValueError("fluid.sides: a 2D case has no open z sides (its z axis is flat)")
            f.sides["-z"] = f.sides["+z"] = "free-slip"      # what a flat axis means
