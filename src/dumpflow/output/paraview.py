"""ParaView series: fields on the grid (.vtr), particles and markers (.vtu),
each series with a .pvd that ParaView opens as it is.

Written with pyevtk (binary VTK XML files; a small, well-kept writer made for
exactly this), into ``DIR/paraview/``.  Each file is written under a temporary
name and renamed, and the .pvd is rewritten (atomically) after every frame,
so an interrupted run leaves a series that opens, up to its last frame.

Fields (cell data): ``water_fraction`` [-], ``void_fraction`` [-],
``pressure`` [Pa], ``velocity`` [m/s] (cell centres), ``k`` [m^2/s^2],
``epsilon`` [m^2/s^3].  Particles (point data): ``velocity`` [m/s],
``diameter`` [m], ``contact_force`` [N], ``fixed`` (0/1, Int32), ``id`` (Int64: the particle's index,
the same in every frame).  Markers: positions and ``id`` (Int64).
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .files import write_atomic


def _atomic_evtk(writer, target: Path, ext: str, *args, **kw) -> Path:
    """Run a pyevtk writer into a temporary name beside ``target`` and rename it."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", dir=target.parent)
    os.close(fd)
    os.unlink(tmp)
    try:
        written = writer(tmp, *args, **kw)      # pyevtk appends the extension
        os.replace(written, target)
    except BaseException:                       # a full disk: no half-written frame left behind
        Path(tmp + ext).unlink(missing_ok=True)
        raise
    return target


class ParaViewSeries:
    """The three series of a run; ``write(sim)`` adds one frame."""

    def __init__(self, folder):
        self.folder = Path(folder) / "paraview"
        self.frames = {"fields": [], "particles": [], "markers": []}

    def write(self, sim) -> None:
        from pyevtk.hl import gridToVTK, pointsToVTK
        t = float(sim.model.time)
        i = max(len(v) for v in self.frames.values())          # the frame number
        if sim.has_fluid:
            f = sim.fluid
            gr, s = f.grid, f.state
            sl = gr.interior()
            vel = f.cell_velocity()
            cell = {"water_fraction": np.ascontiguousarray(s.F[sl]),
                    "void_fraction": np.ascontiguousarray(s.void_fraction[sl]),
                    "pressure": np.ascontiguousarray(f.problem.p),
                    "velocity": tuple(np.ascontiguousarray(vel[..., d]) for d in range(3)),
                    "k": np.ascontiguousarray(s.k[sl]), "epsilon": np.ascontiguousarray(s.eps[sl])}
            x, y, z = (np.ascontiguousarray(fc) for fc in gr.faces)
            name = self.folder / f"fields_{i:05d}.vtr"
            _atomic_evtk(gridToVTK, name, ".vtr", x, y, z, cellData=cell)
            self.frames["fields"].append((t, name.name))
            if sim.markers is not None:
                m = sim.markers.pos
                name = self.folder / f"markers_{i:05d}.vtu"
                _atomic_evtk(pointsToVTK, name, ".vtu", *(np.ascontiguousarray(m[:, d]) for d in range(3)),
                             data={"id": np.arange(len(m), dtype=np.int64)})
                self.frames["markers"].append((t, name.name))
        if sim.has_particles:
            p = sim.dem.particles
            data = {"velocity": tuple(np.ascontiguousarray(p.vel[:, d]) for d in range(3)),
                    "diameter": 2.0 * p.radius,
                    "contact_force": np.sqrt((p.contact_force ** 2).sum(axis=1)),
                    # integers as integers; the id (the index in the particle set) follows a bead
                    # from frame to frame (ParaView: Filters > Temporal Particles To Pathlines)
                    "fixed": (~p.mobile).astype(np.int32), "id": np.arange(len(p), dtype=np.int64)}
            name = self.folder / f"particles_{i:05d}.vtu"
            _atomic_evtk(pointsToVTK, name, ".vtu", *(np.ascontiguousarray(p.pos[:, d]) for d in range(3)), data=data)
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
