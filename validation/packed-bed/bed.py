"""A fixed bed of 5 mm beads on a lattice under a uniform upflow (3D), the
packed-bed validation's model, built through the Python API (the lattice is
not a case-file insertion).  ``pressure_gradient(U, eps)`` runs it to steady
state and returns (-dP/dx - rho g, the bed's void fraction) from the pressure
in the middle of the bed."""
from __future__ import annotations

import numpy as np

from dumpflow.case.build import build_fluid
from dumpflow.case.loading import validate_case
from dumpflow.models import CoupledModel
from dumpflow.models import DEMModel
from dumpflow.particles.particle_set import ParticleSet

D = 0.005
NX = 8                               # beads across; the column is NX lattice spacings wide
HEIGHT = 0.3
BED = (0.05, 0.20)
RHO, MU = 998.2, 1.002e-3          # as analytic_ergun.csv


def lattice(eps: float):
    """Centres of a simple cubic lattice whose nominal porosity 1 - N V_p / V is eps
    (spacing below d for eps < 0.476: neighbours overlap; fixed beads do not mind)."""
    s = D * (np.pi / 6 / (1 - eps)) ** (1 / 3)
    nx = NX
    ny = int(round((BED[1] - BED[0]) / s))
    xs = (np.arange(nx) + 0.5) * s
    ys = BED[0] + (np.arange(ny) + 0.5) * s
    X, Y, Z = np.meshgrid(xs, ys, xs, indexing="ij")
    eps_true = 1 - nx * nx * ny * np.pi * D ** 3 / 6 / ((nx * s) ** 2 * ny * s)
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()]), eps_true, (BED[0], BED[0] + ny * s)


def model(U: float, eps: float, cell=None, drag=None):
    pos, eps_true, bed = lattice(eps)
    WIDTH = NX * D * (np.pi / 6 / (1 - eps)) ** (1 / 3)
    cell = cell or WIDTH / 4
    # one mobile bead resting above the column, outside the fluid grid: a DEM model needs one
    p = ParticleSet(np.vstack([pos, [[WIDTH / 2, HEIGHT + 0.05, WIDTH / 2]]]), D / 2, 2500.0,
                    mobile=np.r_[np.zeros(len(pos), bool), True])
    dem = DEMModel(p, [], gravity=(0, 0, 0), dimension=3,
                   domain=((-0.01, -0.01, -0.01), (WIDTH + 0.01, HEIGHT + 0.1, WIDTH + 0.01)))
    case = validate_case({
        "name": "packed-bed", "dimension": 3, "time": {"end": 1.0},
        "domain": {"lower": [0, 0, 0], "upper": [WIDTH, HEIGHT, WIDTH]},
        "fluid": {"grid": {"cell_size": cell}, "water": [{"type": "box", "lower": [0, 0, 0], "upper": [WIDTH, HEIGHT, WIDTH]}],
                  "sides": {"-x": "free-slip", "+x": "free-slip", "-z": "free-slip", "+z": "free-slip",
                            "-y": "inlet", "+y": "open"},
                  "inflow_velocity": U, "turbulence": {"type": "laminar"},
                  "properties": {"water_density": RHO, "water_viscosity": MU}}})
    return CoupledModel(dem, build_fluid(case), drag=drag), eps_true, bed


def pressure_gradient(U: float, eps: float, t_end=0.3, **kw):
    m, eps_true, bed = model(U, eps, **kw)
    m.advance_to(t_end)
    f = m.fluid
    yc = f.grid.centres[1]
    p = f.problem.p[:, :, :].mean(axis=(0, 2))
    L = bed[1] - bed[0]
    sel = (yc > bed[0] + 0.25 * L) & (yc < bed[1] - 0.25 * L)
    slope = np.polyfit(yc[sel], p[sel], 1)[0]
    a = f.state.void_fraction[f.grid.interior()].mean(axis=(0, 2))
    return -slope - RHO * 9.81, eps_true, float(a[sel].mean())
