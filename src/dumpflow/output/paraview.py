"""ParaView series: fields on the grid (.vtr), particles and markers (.vtu),
each series with a .pvd that ParaView opens as it is.

Written by ``output.vtk`` (binary VTK XML files, atomically) into ``DIR/paraview/``;
the .pvd is rewritten (atomically) after every frame, so an interrupted run leaves a
series that opens, up to its last frame.  ``view.py`` beside them is a ParaView state in
ParaView's Python form (File > Load State, or ``paraview --state=DIR/paraview/view.py``):
the case's standard view — water coloured by its fraction on a fixed 0..1 scale, the beads
as spheres of their diameter, the markers as a faint texture, in 3D the middle z slice, the
camera on the domain.  Python rather than an XML ``.pvsm``: an XML state holds the camera,
the time range and the exact set of readers of the run it was saved from; this one finds
its files beside itself and frames the case it is given.

Fields (cell data): ``water_fraction`` [-], ``void_fraction`` [-],
``pressure`` [Pa], ``velocity`` [m/s] (cell centres), ``k`` [m^2/s^2],
``epsilon`` [m^2/s^3].  Particles (point data): ``velocity`` [m/s],
``diameter`` [m], ``contact_force`` [N], ``fixed`` (0/1, Int32), ``id`` (Int64: the particle's index,
the same in every frame).  Markers: positions and ``id`` (Int64).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .background import Now
from .files import write_atomic
from .vtk import write_points_vtu, write_vtr


class ParaViewSeries:
    """The three series of a run; ``write(sim)`` adds one frame: its arrays copied now, its
    files encoded and written by ``queue`` (``output.background``; None: now)."""

    def __init__(self, folder, queue=None):
        self.folder = Path(folder) / "paraview"
        self.frames = {"fields": [], "particles": [], "markers": []}
        self.queue = queue or Now()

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
            cell = {k: np.array(v, copy=True) for k, v in cell.items()}
            x, y, z = gr.faces
            if gr.flat_z:            # 2D: one cell thick, centred on the particles' plane (not 1 m from it)
                h = min(float(np.diff(x).min()), float(np.diff(y).min()))
                z = np.array([z[0] - 0.5 * h, z[0] + 0.5 * h])
            name = self.folder / f"fields_{i:05d}.vtr"
            self.queue.submit(write_vtr, name, x.copy(), y.copy(), z.copy(), cell)
            self.frames["fields"].append((t, name.name))
        if sim.has_particles:
            p = sim.dem.particles
            data = {"velocity": p.vel.copy(),
                    "diameter": 2.0 * p.radius,
                    "contact_force": np.sqrt((p.contact_force ** 2).sum(axis=1)),
                    # integers as integers; the id (the index in the particle set) follows a bead
                    # from frame to frame (ParaView: Filters > Temporal Particles To Pathlines)
                    "fixed": (~p.mobile).astype(np.int32), "id": np.arange(len(p), dtype=np.int64)}
            name = self.folder / f"particles_{i:05d}.vtu"
            self.queue.submit(write_points_vtu, name, p.pos.copy(), data)
            self.frames["particles"].append((t, name.name))
        # the markers' step runs in the background: their positions are taken there once it is done
        if sim.has_fluid and sim.markers is not None:
            name = self.folder / f"markers_{i:05d}.vtu"
            self.queue.submit(_write_markers, name, sim.markers.positions_later())
            self.frames["markers"].append((t, name.name))
        self.write_pvd()

    def write_view(self, dimension: int, lower, upper) -> None:
        """``view.py``: the standard view of the series that exist (see the module docstring)."""
        series = [k for k, v in self.frames.items() if v]
        write_atomic(self.folder / "view.py", VIEW.format(series=series, dimension=int(dimension),
                                                          lower=[float(v) for v in lower],
                                                          upper=[float(v) for v in upper],
                                                          folder=str(self.folder.resolve())))

    def write_pvd(self) -> None:
        texts = {}
        for series, frames in self.frames.items():
            if not frames:
                continue
            lines = ['<?xml version="1.0"?>',
                     '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">', "  <Collection>"]
            lines += [f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{fname}"/>' for t, fname in frames]
            lines += ["  </Collection>", "</VTKFile>", ""]
            texts[self.folder / f"{series}.pvd"] = "\n".join(lines)
        self.queue.submit(_write_all, texts)


def _write_markers(path, positions) -> None:
    m = positions.result()
    write_points_vtu(path, m, {"id": np.arange(len(m), dtype=np.int64)})


def _write_all(texts: dict) -> None:
    for path, text in texts.items():
        write_atomic(path, text)


VIEW = """# ParaView state (Python) written by dumpflow: File > Load State, or
#     paraview --state=view.py
# (DUMPFLOW_VIEW_PNG=view.png pvbatch view.py renders it to an image without a window)
# The series are looked for beside this file, else in the folder the run wrote them to.
import os
from paraview.simple import *

SERIES, DIMENSION = {series!r}, {dimension}
LOWER, UPPER = {lower!r}, {upper!r}
here = os.path.dirname(os.path.abspath(__file__)) if "__file__" in globals() else {folder!r}
if not os.path.exists(os.path.join(here, "fields.pvd")) and not os.path.exists(os.path.join(here, "particles.pvd")):
    here = {folder!r}
view = GetActiveViewOrCreate("RenderView")
view.OrientationAxesVisibility = 1
readers = {{name: PVDReader(registrationName=name, FileName=os.path.join(here, name + ".pvd")) for name in SERIES}}
if "fields" in readers:
    water = readers["fields"]
    if DIMENSION == 3:                      # the middle of the tank across z
        water = Slice(registrationName="middle z slice", Input=water)
        water.SliceType = "Plane"
        water.SliceType.Origin = [0.5 * (a + b) for a, b in zip(LOWER, UPPER)]
        water.SliceType.Normal = [0.0, 0.0, 1.0]
    shown = Show(water, view)
    shown.SetRepresentationType("Surface")      # a grid shows as its outline by default
    ColorBy(shown, ("CELLS", "water_fraction"))
    lut = GetColorTransferFunction("water_fraction")
    lut.ApplyPreset("Blues", True)
    lut.InvertTransferFunction()                # air white, water blue, as the figures
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RescaleTransferFunction(0.0, 1.0)
    shown.SetScalarBarVisibility(view, True)
if "particles" in readers:
    beads = Show(readers["particles"], view)
    beads.SetRepresentationType("Point Gaussian")
    beads.ScaleByArray = 1
    beads.SetScaleArray = ["POINTS", "diameter"]
    beads.GaussianRadius = 0.5
    beads.ScaleTransferFunction.Points = [0.0, 0.0, 0.5, 0.0, 1.0, 1.0, 0.5, 0.0]
    beads.ColorArrayName = [None, ""]
    beads.DiffuseColor = beads.AmbientColor = [0.63, 0.32, 0.18]
if "markers" in readers:
    marks = Show(readers["markers"], view)
    marks.SetRepresentationType("Points")
    marks.PointSize = 1.0
    marks.Opacity = 0.35
    marks.ColorArrayName = [None, ""]
    marks.DiffuseColor = marks.AmbientColor = [0.1, 0.1, 0.1]
centre = [0.5 * (a + b) for a, b in zip(LOWER, UPPER)]
size = max(b - a for a, b in zip(LOWER, UPPER))
if DIMENSION == 2:                          # the beads and markers in front of the one-cell slab of water
    for name in ("particles", "markers"):
        if name in readers:
            GetDisplayProperties(readers[name], view).Position = [0.0, 0.0, 0.02 * size]
view.CameraFocalPoint = centre
if DIMENSION == 2:
    view.InteractionMode = "2D"
    view.CameraPosition = [centre[0], centre[1], centre[2] + 2.0 * size]
    view.CameraViewUp = [0.0, 1.0, 0.0]
else:
    view.CameraPosition = [centre[0] + 0.8 * size, centre[1] + 0.6 * size, centre[2] + 1.6 * size]
    view.CameraViewUp = [0.0, 1.0, 0.0]
ResetCamera(view)
GetAnimationScene().UpdateAnimationUsingDataTimeSteps()
Render(view)
if os.environ.get("DUMPFLOW_VIEW_PNG"):
    SaveScreenshot(os.environ["DUMPFLOW_VIEW_PNG"], view, ImageResolution=[1200, 600])
"""
