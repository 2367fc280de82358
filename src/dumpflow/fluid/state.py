"""The arrays of the liquid phase on a grid (padded, see ``grid.py``)."""
from __future__ import annotations

import numpy as np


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
        self.inv_void_fraction_mu = grid.cells(np.inf)     # 1 / void_fraction_mu (momentum.reciprocal)
        self.k = grid.cells(0.0)
        self.eps = grid.cells(1.0)
        self.work = {name: grid.cells(0.0) for name in ("adv_k", "adv_e", "s2", "k_new", "e_new", "indicator",
                                                       "nu", "nu_t")}
        self.work["flux"] = tuple(np.zeros(grid.face_shape(d)) for d in range(3))
