"""ParaView series: fields on the grid (.vtr), particles and markers (.vtu),
each series with a .pvd that ParaView opens as it is.

Written by ``output.vtk`` (binary VTK XML files, atomically) into ``DIR/paraview/``;
the .pvd is rewritten (atomically) after every frame, so an interrupted run leaves a
series that opens, up to its last frame.

Fields (cell data): ``water_fraction`` [-], ``void_fraction`` [-],
``pressure`` [Pa], ``velocity`` [m/s] (cell centres), ``k`` [m^2/s^2],
``epsilon`` [m^2/s^3].  Particles (point data): ``velocity`` [m/s],
``diameter`` [m], ``contact_force`` [N], ``fixed`` (0/1, Int32), ``id`` (Int64: the particle's index,
the same in every frame).  Markers: positions and ``id`` (Int64).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .files import write_atomic
from .vtk import write_points_vtu, write_vtr


class ParaViewSeries:
    """The three series of a run; ``write(sim)`` adds one frame."""

    def __init__(self, folder):
        self.folder = Path(folder) / "paraview"
        self.frames = {"fields": [], "particles": [], "markers": []}

    def write(self, sim) -> None:
        t = float(sim.model.time)
        i = max(len(v) for v in self.frames.values())          # the frame number
        if sim.has_fluid:
            f = sim.fluid
            gr, s = f.grid, f.state
            sl = gr.interior()
            vel = f.cell_velocity()
            cell = {"water_fraction": s.F[sl], "void_fraction": s.void_fraction[sl], "pressure": f.problem.p,
                    "velocity": vel, "k": s.k[sl], "epsilon": s.eps[sl]}
            x, y, z = gr.faces
            if gr.flat_z:            # 2D: one cell thick, centred on the particles' plane (not 1 m from it)
                h = min(float(np.diff(x).min()), float(np.diff(y).min()))
                z = np.array([z[0] - 0.5 * h, z[0] + 0.5 * h])
            name = self.folder / f"fields_{i:05d}.vtr"
            write_vtr(name, x, y, z, cell)
            self.frames["fields"].append((t, name.name))
            if sim.markers is not None:
                m = sim.markers.pos
                name = self.folder / f"markers_{i:05d}.vtu"
                write_points_vtu(name, m, {"id": np.arange(len(m), dtype=np.int64)})
                self.frames["markers"].append((t, name.name))
        if sim.has_particles:
            p = sim.dem.particles
            data = {"velocity": p.vel,
                    "diameter": 2.0 * p.radius,
                    "contact_force": np.sqrt((p.contact_force ** 2).sum(axis=1)),
                    # integers as integers; the id (the index in the particle set) follows a bead
                    # from frame to frame (ParaView: Filters > Temporal Particles To Pathlines)
                    "fixed": (~p.mobile).astype(np.int32), "id": np.arange(len(p), dtype=np.int64)}
            name = self.folder / f"particles_{i:05d}.vtu"
            write_points_vtu(name, p.pos, data)
            self.frames["particles"].append((t, name.name))
        self.write_pvd()

    def write_pvd(self) -> None:
        for series, frames in self.frames.items():
            if not frames:
                continue
            lines = ['<?xml version="1.0"?>',
                     '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">', "  <Collection>"]
            lines += [f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{fname}"/>' for t, fname in frames]
            lines += ["  </Collection>", "</VTKFile>", ""]
            write_atomic(self.folder / f"{series}.pvd", "\n".join(lines))
