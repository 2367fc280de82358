"""Building the model from a validated case: the same constructors the
Python API calls."""
from __future__ import annotations

import numpy as np

from ..errors import DumpflowError
from ..model import DEMModel
from ..particles.insertion import random_fill
from ..particles.particle_set import ParticleSet
from ..particles.walls import wall_arrays
from .schema import Case


def build_particles(case: Case) -> ParticleSet:
    """Mobile particles by insertion, then the fixed particles."""
    r = 0.5 * case.particles.diameter
    fixed_pos = [line.positions() for line in case.fixed_particles]
    fixed_r = [np.full(len(x), 0.5 * line.diameter) for line, x in zip(case.fixed_particles, fixed_pos)]
    fixed_rho = [np.full(len(x), line.density) for line, x in zip(case.fixed_particles, fixed_pos)]
    fp = np.vstack(fixed_pos) if fixed_pos else np.zeros((0, 3))
    fr = np.concatenate(fixed_r) if fixed_r else np.zeros(0)
    pos = random_fill(case.particles.insertion, case.particles.count, r, case.walls, fp, fr)
    mobile = ParticleSet(pos, r, case.particles.density)
    if len(fp):
        mobile = mobile.append(ParticleSet(fp, fr, np.concatenate(fixed_rho), mobile=np.zeros(len(fp), bool)))
    check_particles(mobile, case)
    return mobile


def check_particles(p: ParticleSet, case: Case) -> None:
    """Refuse particles that overlap a wall or start outside the domain."""
    lo, hi = np.asarray(case.domain.lower), np.asarray(case.domain.upper)
    outside = np.any((p.pos < lo) | (p.pos > hi), axis=1)
    if outside.any():
        i = int(np.argmax(outside))
        raise DumpflowError(f"particle {i} at {tuple(p.pos[i])} m starts outside the domain "
                            f"{case.domain.lower}..{case.domain.upper}; enlarge domain or move it")
    wa, names = wall_arrays(case.walls)
    from ..particles.walls import wall_direction
    for i in np.flatnonzero(p.mobile):
        for w in range(len(wa.kind)):
            *_, dist = wall_direction(w, wa, *map(float, p.pos[i]))
            if dist < p.radius[i] * (1.0 - 1e-9):
                raise DumpflowError(
                    f"particle {i} at {tuple(np.round(p.pos[i], 6))} m overlaps wall {names[w] or w} "
                    f"(distance {dist:.4g} m < radius {p.radius[i]:.4g} m); particles must start clear of walls")


def build_model(case: Case, particles: ParticleSet | None = None) -> DEMModel:
    p = particles if particles is not None else build_particles(case)
    d = case.dem
    return DEMModel(p, case.walls, contact=d.contact, rolling=d.rolling, gravity=case.gravity,
                    dimension=case.dimension, domain=(case.domain.lower, case.domain.upper),
                    dt=None if d.dt == "auto" else float(d.dt), skin=d.skin, safety=d.safety,
                    steps_per_contact=d.steps_per_contact, v_ref=d.v_ref, v_max=d.v_max)
