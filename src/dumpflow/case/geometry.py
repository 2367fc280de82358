"""The fluid grid's face coordinates from a case (uniform, by cell size, or in blocks), with
the parameter named in every refusal; used by the schema to validate and by the builder."""
from __future__ import annotations

import numpy as np


def grid_faces(case) -> list[np.ndarray]:
    """Face coordinates of the fluid grid along x, y, z [m]; ValueError naming
    the parameter for a grid that cannot be built."""
    g = case.fluid.grid
    lo, hi = case.fluid_box()
    flat = case.dimension == 2
    faces = []
    for d, a in enumerate("xyz"):
        if d == 2 and flat:
            if g.cells is not None and g.cells[2] != 1:
                raise ValueError(f"fluid.grid.cells: a 2D case has 1 cell in z (got {g.cells[2]})")
            faces.append(np.array([lo[2], lo[2] + 1.0]))     # unit depth
            continue
        ext = hi[d] - lo[d]
        if g.cells is not None:
            n = int(g.cells[d])
            where = f"fluid.grid.cells[{d}]"
            f = np.linspace(lo[d], hi[d], n + 1)
        elif g.cell_size is not None:
            if ext / g.cell_size > 100_000:
                raise ValueError(f"fluid.grid.cell_size = {g.cell_size:g} m gives {ext / g.cell_size:.3g} cells along "
                                 f"{a}; at most 100,000 per axis")
            n = int(round(ext / g.cell_size))
            where = f"fluid.grid.cell_size (gives {n} cells along {a})"
            f = np.linspace(lo[d], hi[d], max(n, 1) + 1)
        else:
            blocks = getattr(g, a)
            if blocks is None:
                raise ValueError(f"fluid.grid.{a}: the blocks along {a} are missing (the grid is given in blocks)")
            total = sum(b.length for b in blocks)
            if abs(total - ext) > 1e-9 * max(ext, 1.0):
                raise ValueError(f"fluid.grid.{a}: the blocks add up to {total:.6g} m, the domain is {ext:.6g} m long in {a}")
            pieces, x0 = [np.array([lo[d]])], lo[d]
            for b in blocks:
                pieces.append(x0 + b.length * np.arange(1, b.cells + 1) / b.cells)
                x0 += b.length
            f = np.concatenate(pieces)
            f[-1] = hi[d]
            n = len(f) - 1
            where = f"fluid.grid.{a}"
        if n < 3:
            raise ValueError(f"{where}: at least 3 cells are needed along {a} (got {n})")
        faces.append(f)
    total = int(np.prod([len(f) - 1 for f in faces]))
    if total > MAX_FLUID_CELLS:
        raise ValueError(f"fluid.grid: {total:,} cells; at most {MAX_FLUID_CELLS:,} fit the memory of a machine "
                         f"like this one (~1 kB per cell): coarsen fluid.grid")
    return faces


MAX_FLUID_CELLS = 20_000_000
