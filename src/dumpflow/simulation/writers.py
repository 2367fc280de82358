"""Writers: every output of a run, each with its schedule.

A writer has ``times`` (exact instants, ``schedule``) and four moments: ``start`` (the start
of the main stage, t = 0; not on resume), ``write`` (at each of its times), ``finish`` (the
end, however the run ended: its files) and ``close`` (after every writer's finish: waits for
work it left in flight, the figures drawn in a second process).  What it has recorded so far is its ``records``, which a
checkpoint keeps and a resume gives back (``load``).  The simulation steps to the union of the
writers' times and calls the writers whose instant it is; a new output is a new writer, built
where the case is read (``case.build``), not an edit of the run loop.
"""
from __future__ import annotations

import numpy as np

from ..output.files import toml_text, write_csv, write_npz


class Writer:
    name = "writer"
    times: tuple = ()

    def start(self, sim) -> None:
        pass

    def write(self, sim) -> None:
        pass

    def finish(self, sim) -> None:
        pass

    def close(self, sim) -> None:
        pass

    def records(self):
        return None

    def load(self, records) -> None:
        pass


class TimeseriesWriter(Writer):
    """``timeseries.csv`` (one row per output time: t and every probe's columns) and, at the
    end, ``history.h5`` (the same with units, the summary and the case)."""

    name = "timeseries"

    def __init__(self, probes, times):
        self.probes, self.times = list(probes), tuple(times)
        self.header = ["t_s"] + [c for pr in self.probes for c in pr.columns]
        self.rows: list[list] = []

    def row(self, model) -> list:
        return [model.time] + [v for pr in self.probes for v in pr.sample(model)]

    def start(self, sim):
        self.rows = [self.row(sim.model)]

    def write(self, sim):
        self.rows.append(self.row(sim.model))
        if sim.out is not None and len(self.rows) % 10 == 0:       # a long run's table grows on disk
            self.write_csv(sim)

    def write_csv(self, sim):
        write_csv(sim.out / "timeseries.csv", self.header, self.rows)

    def table(self, model) -> tuple:
        """(times, {column: values}) of the rows so far (one row of now if there is none)."""
        rows = np.array(self.rows if self.rows else [self.row(model)], dtype=float)
        return rows[:, 0], {c: rows[:, i] for i, c in enumerate(self.header)}

    def finish(self, sim):
        self.write_csv(sim)

    def write_history(self, sim, summary):
        from ..output.history import write_history
        long_names = {c: pr.long_names[c] for pr in self.probes for c in pr.columns if c in pr.long_names}
        positions = {k: v for pr in self.probes for k, v in pr.positions().items()}
        write_history(sim.out / "history.h5", self.header, self.rows, summary, toml_text(sim.info.case),
                      long_names, positions)

    def records(self):
        return self.rows

    def load(self, records):
        self.rows = records


class _RecordsWriter(Writer):
    """Takes one record (a dict of arrays) at each of its times, ``take(sim)``, and writes them
    all as ``file`` (npz) at the end; ``at_start`` also at t = 0."""

    file = ""
    at_start = False

    def __init__(self, times):
        self.times = tuple(t for t in times if t > 0) if self.at_start else tuple(times)
        self.items: list[dict] = []

    @staticmethod
    def take(sim) -> dict:
        raise NotImplementedError

    def start(self, sim):
        self.items = [self.take(sim)] if self.at_start else []

    def write(self, sim):
        self.items.append(self.take(sim))

    def finish(self, sim):
        # the records are final: written beside the figures, which the run draws next
        if self.items:
            sim.files.submit(write_npz, sim.out / self.file, list(self.items))

    def records(self):
        return self.items

    def load(self, records):
        self.items = records


class SnapshotWriter(_RecordsWriter):
    """The state the paper's figures show, at the listed times (``snapshots.npz``)."""

    name, file = "snapshots", "snapshots.npz"
    take = staticmethod(lambda sim: take_snapshot(sim))


class FrameWriter(_RecordsWriter):
    """Light frames of the animation (``frames.npz``), from t = 0 every ``animation_interval``."""

    name, file, at_start = "frames", "frames.npz", True
    take = staticmethod(lambda sim: take_frame(sim))


class ParaViewWriter(Writer):
    """The ParaView series (``paraview/``: fields, particles, markers, each with its .pvd)."""

    name = "paraview"

    def __init__(self, times):
        self.times = tuple(times)
        self.series = None
        self._restored = None              # the frames of the run a resume continues

    def _series(self, sim):
        if self.series is None:
            from ..output.paraview import ParaViewSeries
            self.series = ParaViewSeries(sim.out, sim.files)
            if self._restored is not None:
                self.series.frames = {k: [tuple(f) for f in v] for k, v in self._restored.items()}
        return self.series

    def start(self, sim):
        self._series(sim).write(sim)
        self._view(sim)

    def write(self, sim):
        self._series(sim).write(sim)
        if not (sim.out / "paraview" / "view.py").exists():      # a resume of an older run
            self._view(sim)

    def _view(self, sim):
        dom = sim.info.case["domain"]
        self.series.write_view(sim.info.dimension, dom["lower"], dom["upper"])

    def records(self):
        return self.series.frames if self.series is not None else self._restored

    def load(self, records):
        self.series, self._restored = None, records


class CheckpointWriter(Writer):
    """``checkpoint.npz`` every ``interval`` of simulated time, at the first output instant at or
    after each (a time the run stops at anyway: a checkpoint never changes the steps), and at
    the end.  Its times are resolved against the other writers' (``resolve``)."""

    name = "checkpoint"

    def __init__(self, interval: float):
        self.interval = float(interval)
        self.times = ()

    def resolve(self, targets: tuple, t0: float) -> None:
        from .schedule import first_at_or_after
        self.times = first_at_or_after(targets, self.interval, t0)

    def write(self, sim):
        sim.write_checkpoint()


WORKER_AFTER_S = 1.0
"""Run time [s] after which the snapshot figures are drawn in a second process: starting it
costs ~1.5 s of CPU (a Python with matplotlib), which a shorter run does not win back."""


class FiguresWriter(Writer):
    """The paper's figures (``figures/``): each snapshot's figures as soon as it is taken, the
    run's (gauges, deposit) at the end; in a second process while the run goes on once it has
    taken ``WORKER_AFTER_S`` (``plotting.worker``), else here; ``close`` waits for them.  The
    animation is ``AnimationWriter``'s."""

    name = "figures"

    def __init__(self, case, times=()):
        from ..plotting.case_view import figure_case
        from ..plotting.worker import FigureJobs
        # the figures draw the case's geometry and times; plain data, so that the figure process
        # does not import the model to read it (``plotting.case_view``)
        self.case = figure_case(case)
        self.times = tuple(times)           # the snapshot times
        self.jobs = FigureJobs()
        self._drawn: set = set()            # snapshots drawn by this process (not on resume)

    def write(self, sim):
        from ..plotting.figures import snapshot_figures
        snaps = sim.writer("snapshots")
        if snaps is None or not snaps.records():
            return
        snap = snaps.records()[-1]
        self._drawn.add(snap["t"])
        # a second process pays once the run has taken a few seconds (WORKER_AFTER_S)
        self.jobs.submit(snapshot_figures, sim.out / "figures", self.case, snap,
                         start_worker=sim.step_wall_time > WORKER_AFTER_S)

    def finish(self, sim):
        if sim.status not in ("completed", "interrupted", "diverged"):
            return
        from ..plotting.figures import run_figures, snapshot_figures
        ts, snaps = sim.writer("timeseries"), sim.writer("snapshots")
        for snap in (snaps.records() if snaps else []):
            if snap["t"] not in self._drawn:        # taken before the checkpoint a resume continues
                self.jobs.submit(snapshot_figures, sim.out / "figures", self.case, snap)
        from ..diagnostics.probes import DepositProbe
        deposit = next((pr for pr in ts.probes if isinstance(pr, DepositProbe)), None)
        # the animation is the AnimationWriter's
        self.jobs.submit(run_figures, sim.out / "figures", self.case, ts.header, list(ts.rows),
                         sim.final_particles(), (), deposit.top if deposit is not None else None)

    def close(self, sim):
        self.jobs.wait()


class AnimationWriter(Writer):
    """``figures/animation.mp4`` (``plotting.animation``), drawn frame by frame in the figure
    worker as the frames writer takes them, while the run goes on, and saved at the end.  A frame
    is never drawn here during the run (it would slow it): the frames the worker did not draw (it
    was not running yet, or the run resumed from a checkpoint) are sent to it once it runs, or
    drawn at the end with the other figures.  Its times are the frames writer's, and it comes
    after that writer (``case.build``)."""

    name = "animation"

    def __init__(self, case, times):
        from ..plotting.animation import spec
        from ..plotting.worker import FigureJobs
        self.spec = spec(case)
        self.times = tuple(times)
        self.jobs = FigureJobs()
        self.sent = 0                       # the frames handed to the worker, in order

    @staticmethod
    def _path(sim):
        return sim.out / "figures" / "animation"

    def start(self, sim):
        self._send(sim, start_worker=False)

    def write(self, sim):
        self._send(sim, start_worker=sim.step_wall_time > WORKER_AFTER_S)

    def _send(self, sim, start_worker: bool) -> None:
        from ..plotting.animation import draw_frame
        frames = sim.writer("frames").records()
        while self.sent < len(frames):
            if not self.jobs.submit(draw_frame, self._path(sim), self.spec, self.sent, frames[self.sent],
                                    start_worker=start_worker, worker_only=True):
                return
            self.sent += 1

    def finish(self, sim):
        from ..plotting import animation
        frames = sim.writer("frames").records()
        if sim.status in ("completed", "interrupted", "diverged") and len(frames) > 1:
            self.jobs.submit(animation.finish, self._path(sim), self.spec, list(frames), self.sent)
        elif self.sent:
            self.jobs.submit(animation.drop, self._path(sim), self.spec)

    def close(self, sim):
        self.jobs.wait()


class DumpWriter(Writer):
    """The mound at the end as files: ``deposit_profile.csv`` (x, thickness), in 3D also
    ``deposit_map.nc`` (thickness over x and z, netCDF through xarray); with ``figures``,
    ``figures/cloud.png`` and ``figures/mound.png`` (``plotting.dump``)."""

    name = "dump"

    def __init__(self, probe, figures: bool):
        from ..plotting.worker import FigureJobs
        self.probe, self.figures = probe, bool(figures)
        self.jobs = FigureJobs()

    def finish(self, sim):
        found = self.probe.mound_now(sim.model)
        if found is not None:
            numbers, profile = found
            write_csv(sim.out / "deposit_profile.csv", ["x_m", "thickness_m"],
                      [[float(a), float(b)] for a, b in zip(profile["x_m"], profile["thickness_m"])])
            if "thickness_map_m" in profile:
                self._write_map(sim.out / "deposit_map.nc", profile, sim.info.name)
        if self.figures and sim.status in ("completed", "interrupted", "diverged"):
            from ..plotting.dump import draw_cloud, draw_mound
            ts = sim.writer("timeseries")
            # beside the run's figures, which the worker draws now (FiguresWriter.finish)
            self.jobs.submit(draw_cloud, sim.out / "figures" / "cloud.png", sim.info.name, ts.table(sim.model)[1],
                             beside=True)
            if found is not None:
                self.jobs.submit(draw_mound, sim.out / "figures" / "mound.png", sim.info.name, profile, numbers,
                                 beside=True)

    def close(self, sim):
        self.jobs.wait()

    @staticmethod
    def _write_map(path, profile, name):
        import xarray as xr
        from ..output.files import write_netcdf
        ds = xr.Dataset({"thickness": (("x", "z"), profile["thickness_map_m"],
                                       {"units": "m", "long_name": "deposit thickness (top of the highest deposited "
                                                                   "particle above the floor)"})},
                        coords={"x": ("x", profile["x_m"], {"units": "m"}), "z": ("z", profile["z_m"], {"units": "m"})},
                        attrs={"title": f"dumpflow {name}: deposit thickness map", "Conventions": "CF-1.8"})
        write_netcdf(ds, path)


def take_snapshot(sim) -> dict:
    """The state the paper's figures show, at the current time (2D: the x-y plane; 3D: the middle z slice)."""
    snap = {"t": float(sim.model.time)}
    f, dem = sim.model.fluid, sim.model.dem
    if f is not None:
        k = f.grid.n[2] // 2
        snap["water_fraction"] = f.water_fraction()[:, :, k].copy()
        snap["velocity"] = f.cell_velocity()[:, :, k, :2].copy()
        snap["x_faces"], snap["y_faces"] = f.grid.faces[0].copy(), f.grid.faces[1].copy()
        if sim.markers is not None:
            snap["markers"] = sim.markers.pos[:, :2].copy()
    if dem is not None:
        p = dem.particles
        snap["particles"] = p.pos[:, :2].copy()
        snap["radius"] = p.radius.copy()
        snap["mobile"] = p.mobile.copy()
        snap["contact_force"] = np.sqrt((p.contact_force ** 2).sum(axis=1))
        from ..diagnostics.contacts import contact_network
        snap["contact_pairs"], snap["contact_normal_force"] = contact_network(dem)
        snap["particle_velocity"] = p.vel[:, :2].copy()
        if f is not None:
            # the water velocity at each bead the coupled step used (0 outside the water)
            snap["water_velocity_at_particles"] = p.drag_vel[:, :2].copy()
    return snap


def take_frame(sim) -> dict:
    """A light frame of the animation: the water fraction and where the beads are."""
    fr = {"t": float(sim.model.time)}
    f, dem = sim.model.fluid, sim.model.dem
    if f is not None:
        fr["water_fraction"] = f.water_fraction()[:, :, f.grid.n[2] // 2].astype(np.float32)
        fr["x_faces"], fr["y_faces"] = f.grid.faces[0].copy(), f.grid.faces[1].copy()
    if dem is not None:
        p = dem.particles
        fr["particles"] = p.pos[:, :2].astype(np.float32)
        fr["mobile"] = p.mobile.copy()
    return fr


class ReportWriter(Writer):
    """``report.html`` (``plotting.report``): written in ``close``, after the figures are drawn
    (it is the last writer), for a run that completed, was interrupted or diverged."""

    name = "report"

    def close(self, sim):
        if sim.status in ("completed", "interrupted", "diverged"):
            from ..plotting.report import write_report
            write_report(sim.out)           # summary.json is written before any writer finishes
