"""A uniform suspension of 5 mm glass beads settling in a closed box of water (3D),
the hindered-settling validation's model, built through the Python API.

The beads start at rest on a face-centred cubic lattice at solid fraction
1 - a in the middle of a closed, free-slip box full of water; under gravity the
block settles while the water it displaces flows up through it (zero net
volume flux through every horizontal section, as in Richardson & Zaki's
columns).  Its speed reaches the hindered settling speed within a few
relaxation times (u_t / g ~ 0.05 s); ``settling_speed`` returns the mean
downward speed of the beads over a window after the transient and before the
block's lowest bead comes within two cells of the floor.

The grid's cells are at least one lattice spacing (and 2 d), so that every
cell holds several beads and the cloud-in-cell void fraction is the lattice's
(a lone bead in a 2 d cell would see 1 - V_p / V_cell ~ 0.93 at any mean
fraction).  ``terminal_velocity`` is the drag law's own single-bead speed
(K(u) u = V_p (rho_p - rho) g at a -> 1), the u_t of u_s / u_t = a^n.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from dumpflow.case.build import build_fluid
from dumpflow.case.loading import validate_case
from dumpflow.coupling.coupler import CoupledModel
from dumpflow.coupling.drag import coefficient
from dumpflow.model import DEMModel
from dumpflow.particles.particle_set import ParticleSet
from dumpflow.particles.walls import BoxWalls

D, RHO_P, RHO, MU, G = 0.005, 2500.0, 1000.0, 1.0e-3, 9.81
VP = math.pi * D ** 3 / 6


def fcc(a: float, lower, upper):
    """Centres of an FCC lattice of cube side a filling [lower, upper) with a/2 margins."""
    n = [max(1, int(round((u - l) / a))) for l, u in zip(lower, upper)]
    base = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) + 0.25
    cells = np.stack(np.meshgrid(*[np.arange(k) for k in n], indexing="ij"), -1).reshape(-1, 1, 3)
    pts = ((cells + base[None]) * a).reshape(-1, 3) + np.asarray(lower)
    return pts, n


def suspension(void_fraction: float, drag=None, cells_across=4, block_cells=10, time_end=0.5):
    """(model, the lattice's solid fraction, cell size [m]) for a suspension near ``void_fraction``."""
    phi = 1.0 - void_fraction
    a = D * (4 * VP / D ** 3 / phi) ** (1 / 3)          # FCC: 4 beads per cube a^3
    n_lat = math.ceil(cells_across * max(2.0 * D, a) / a)  # lattice cubes across: cells >= a and >= 2 d
    width = n_lat * a
    h = width / cells_across
    phi_true = 4 * VP / a ** 3
    u_guess = 0.5 * void_fraction ** 2.4
    fall = max(0.08, 1.5 * u_guess * time_end)            # room below the block to settle
    y0 = math.ceil(fall / h + 1) * h
    block = block_cells * h
    height = y0 + block + 2 * h
    pos, _ = fcc(a, (0.0, y0, 0.0), (width, y0 + block, width))
    p = ParticleSet(pos, D / 2, RHO_P)
    box = BoxWalls(lower=(0, 0, 0), upper=(width, height, width), open=[])
    dem = DEMModel(p, [box], gravity=(0, -G, 0), dimension=3, domain=((0, 0, 0), (width, height, width)))
    sides = {s: "free-slip" for s in ("-x", "+x", "-y", "+y", "-z", "+z")}
    case = validate_case({
        "name": "hindered-settling", "dimension": 3, "time": {"end": time_end},
        "domain": {"lower": [0, 0, 0], "upper": [width, height, width]},
        "fluid": {"grid": {"cell_size": h}, "water": [{"type": "box", "lower": [0, 0, 0],
                                                       "upper": [width, height, width]}],
                  "sides": sides, "turbulence": {"model": "laminar"},
                  "properties": {"water_density": RHO, "water_viscosity": MU}}})
    m = CoupledModel(dem, build_fluid(case), drag=drag)
    return m, phi_true, h


def settling_speed(void_fraction: float, drag=None, time_end=0.5, window=0.1, **kw):
    """(mean downward speed [m/s] of the beads that started in the middle half of the block, over
    the last ``window`` s before the block nears the floor; the lattice's void fraction; the mean
    void fraction those beads saw on the grid; the time of the window's end [s])."""
    m, phi_true, h = suspension(void_fraction, drag, time_end=time_end, **kw)
    p = m.particles
    y = p.pos[:, 1]
    lo, hi = np.percentile(y, [25, 75])
    core = (y >= lo) & (y <= hi)
    t, v, a_seen = [], [], []
    dt_out = 0.005
    while m.time < time_end - 1e-12:
        m.advance_to(min(m.time + dt_out, time_end))
        t.append(m.time)
        v.append(-float(p.vel[core, 1].mean()))
        ap = m.void_fraction_particles
        a_seen.append(float(((1 - ap) * ap).sum() / max((1 - ap).sum(), 1e-30)))   # weighted by the beads
        if float(p.pos[:, 1].min()) < 2 * h:
            break
    t, v = np.array(t), np.array(v)
    sel = t >= t[-1] - window
    return float(v[sel].mean()), 1.0 - phi_true, float(np.mean(np.array(a_seen)[sel])), float(t[-1])


def terminal_velocity(drag) -> float:
    """The law's single-bead terminal speed in still water [m/s]: K(u) u = V_p (rho_p - rho) g, a -> 1."""
    law = drag.params()
    w = VP * (RHO_P - RHO) * G
    return brentq(lambda u: coefficient(law, 1.0 - 1e-9, D, VP, u, MU, RHO) * u - w, 1e-4, 5.0)


def rz_exponent(re_t: float) -> float:
    """Richardson & Zaki (1954), wall correction neglected (analytic_richardson_zaki.csv)."""
    if re_t < 0.2:
        return 4.65
    if re_t < 1.0:
        return 4.4 * re_t ** -0.03
    if re_t < 500.0:
        return 4.4 * re_t ** -0.1
    return 2.39
