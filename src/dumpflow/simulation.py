"""Simulation: the clock, the stages (settle, run), outputs and progress.

A run has an optional preparation stage (``settle``: the particles come to
rest with the gate walls in place, which are then removed; the clock is set
to t = 0 at release) and the main stage to ``time.end``.  Each output
interval the diagnostics are appended to ``timeseries.csv``; the summary is
written at the end, and also when the run is interrupted (Ctrl-C, SIGTERM)
or diverges, with ``status`` saying which.
"""
from __future__ import annotations

import signal
import sys
import time as _time
from pathlib import Path

import numpy as np

from ._version import __version__
from .diagnostics.bed import bed_height, solid_fraction
from .diagnostics.contacts import contact_stats
from .diagnostics.deposit import deposit_metrics
from .diagnostics.probes import build_probes, merge_summary
from .errors import DumpflowError, SimulationDiverged
from .models.contract import callback
from .output.files import write_csv, write_json, write_toml
from .progress import Progress


class Interrupted(Exception):
    """SIGINT or SIGTERM arrived; the run stops after writing what it has."""


class Simulation:
    """Runs a model built from ``case`` and writes its outputs into ``out``."""

    def __init__(self, case, model, out: str | Path | None = None, progress: bool | None = None,
                 force: bool = False):
        self.case = case
        self.force = bool(force)          # replace a run already in ``out`` (else refused)
        self.checkpoint_time: float | None = None   # the time of the last checkpoint written [s]
        self._hard_stop = False
        self._finishing = False           # writing the final files: a signal no longer interrupts
        self.model = model
        self.out = Path(out) if out is not None else None
        self.progress = progress
        self.rows: list[list] = []
        self.settle_info: dict | None = None
        self.status = "not started"
        self.wall_time = 0.0
        self.step_wall_time = 0.0
        self.compile_time = 0.0
        self.message = ""
        self.probes = build_probes(case, model)
        self.snapshots: list[dict] = []
        self.frames: list[dict] = []          # light frames of the animation
        self.paraview = None
        self._anims: list[float] = []
        self.header = ["t_s"] + [c for pr in self.probes for c in pr.columns]
        self.has_particles = case.particles is not None
        self.has_fluid = case.fluid is not None

    # -- diagnostics ---------------------------------------------------------------
    def diagnostics_row(self) -> list:
        return [self.model.time] + [v for pr in self.probes for v in pr.sample(self.model)]

    # -- stages --------------------------------------------------------------------------
    def _timed_advance(self, t: float) -> None:
        t0 = _time.perf_counter()
        self.model.advance_to(t)
        self.step_wall_time += _time.perf_counter() - t0

    @property
    def dem(self):
        """The DEM part of the model (``models.contract``), or None."""
        return self.model.dem

    @property
    def fluid(self):
        return self.model.fluid

    @property
    def markers(self):
        """The markers of the pictures (an end-of-step callback of the model), or None."""
        return callback(self.model, "markers")

    def settle(self) -> dict:
        """Let the inserted particles come to rest (DEM only: before release the
        beads sit in the hopper, above the water), then open the release walls."""
        s, m = self.case.settle, self.dem
        chunk = max(1, int(round(0.01 / m.dt)))
        peak = m.particles.kinetic_energy()
        t0 = m.time
        ke = peak
        bar = Progress("settling", s.max_time, self.progress)
        while m.time - t0 < s.max_time:
            if getattr(self, "_stop", None) is not None:
                raise Interrupted(f"signal {self._stop}")
            m.step(chunk)
            ke = m.particles.kinetic_energy()
            peak = max(peak, ke)
            bar.update(m.time - t0, f"KE/peak {ke / peak if peak else 0:.1e}")
            if peak > 0 and ke < s.kinetic_energy_ratio * peak:
                break
        bar.close()
        nc, overlap, _ = contact_stats(m.particles.arrays(), m.neighbors, m.wall_arrays)
        at_rest = bool(peak > 0 and ke < s.kinetic_energy_ratio * peak)
        opened = {name: m.set_walls_enabled(name, False) for name in s.release_walls}
        missing = [k for k, v in opened.items() if v == 0]
        if missing:
            raise DumpflowError(f"settle.release_walls names {missing}, but no wall has that name; "
                                f"wall names in this case: {sorted(set(m.wall_names) - {''})}")
        info = {"settle_time_s": m.time - t0, "peak_kinetic_energy_J": peak, "kinetic_energy_J": ke,
                "at_rest": at_rest, "max_overlap_rel": float(overlap), "released_walls": s.release_walls,
                "dem_steps": int(round((m.time - t0) / m.dt))}
        m.time = 0.0
        m.steps = 0
        return info

    def _schedule(self):
        """(targets, output times, snapshot times, ParaView times) of the main stage."""
        c = self.case
        n_out = max(1, int(round(c.time.end / c.time.output_interval)))
        # times rounded to 1e-12 s, so that 3 x 0.05 is the 0.15 of a run that ends there
        # (a 2e-17 s difference in the last step broke bitwise resume)
        outs = [c.time.end if k == n_out else round(k * c.time.output_interval, 12) for k in range(1, n_out + 1)]
        shots = sorted(t for t in set(c.output.snapshot_times) | set(c.output.contact_force_times)
                       if 0 < t <= c.time.end)
        pv = c.output.paraview_interval
        if pv is None:
            pv = 10 * c.time.output_interval
        n_pv = int(round(c.time.end / pv)) if pv > 0 and self.out is not None else 0
        pvs = [min(round(k * pv, 12), c.time.end) for k in range(1, n_pv + 1)]
        an = c.output.animation_interval
        n_an = int(round(c.time.end / an)) if an > 0 and self.out is not None else 0
        self._anims = [min(round(k * an, 12), c.time.end) for k in range(0, n_an + 1)]
        return sorted(set(outs) | set(shots) | set(pvs) | set(self._anims[1:])), outs, shots, pvs

    def run(self, resume: bool = False) -> dict:
        """Settle (if the case asks), run to ``time.end`` and write every output.

        With ``resume`` the model and the records come from a checkpoint
        (``Simulation.resume``) and the run continues from its time.  SIGINT
        and SIGTERM are caught: the run stops at the next output time, writes a
        checkpoint and every output, and raises ``Interrupted``; a second one
        stops at once and keeps the last checkpoint as it was.  The output
        folder is claimed first (``output.run_folder``): a folder holding another
        run is refused unless ``force``, and a second writer is refused."""
        if self.out is None:
            return self._run(resume)
        from .output.run_folder import RunFolder
        with RunFolder(self.out, force=self.force, resume=resume):
            return self._run(resume)

    def _run(self, resume: bool) -> dict:
        c, m = self.case, self.model
        start = _time.perf_counter()
        t0 = _time.perf_counter()
        if self.has_particles:
            self.dem.step(0)                # compiles the kernels, or loads them from the cache
        self.compile_time = _time.perf_counter() - t0
        self._stop = None
        old = {}
        if _main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                old[sig] = signal.signal(sig, self._on_signal)
        try:
            self.status = "running"
            if not resume:
                if c.settle.enabled:
                    self.settle_info = self.settle()
                if self.out is not None:
                    write_toml(self.out / "case.toml", c.model_dump(mode="json"))
            targets, outs, shots, pvs = self._schedule()
            self._main_started = True
            if pvs and self.paraview is None:
                from .output.paraview import ParaViewSeries
                self.paraview = ParaViewSeries(self.out)
                self.paraview.write(self)
            if not resume:
                self.rows = [self.diagnostics_row()]
                if self._anims:
                    self.frames.append(take_frame(self))
            bar = Progress("running", c.time.end, self.progress)
            every = c.output.checkpoint_interval
            next_ckpt = (int(m.time / every + 1e-9) + 1) * every if every > 0 else float("inf")
            for t in targets:
                if t <= m.time + 1e-12:
                    continue                # done before the checkpoint this run resumed from
                self._timed_advance(t)
                if any(abs(t - o) < 1e-12 for o in outs):
                    self.rows.append(self.diagnostics_row())
                if any(abs(t - q) < 1e-12 for q in shots):
                    self.snapshots.append(take_snapshot(self))
                if any(abs(t - q) < 1e-12 for q in pvs):
                    self.paraview.write(self)
                if any(abs(t - q) < 1e-12 for q in self._anims):
                    self.frames.append(take_frame(self))
                bar.update(m.time, self._rate())
                if self.out is not None and len(self.rows) % 10 == 0:
                    self.write_timeseries()
                if self._stop is not None:
                    raise Interrupted(f"signal {self._stop}")
                if m.time >= next_ckpt - 1e-12:
                    self.write_checkpoint()
                    next_ckpt += every
            bar.close()
            self.status = "completed"
        except SimulationDiverged as e:
            self.status, self.message = "diverged", str(e)
            raise
        except (KeyboardInterrupt, Interrupted):
            self.status, self.message = "interrupted", "stopped by a signal (Ctrl-C or SIGTERM)"
            if self._hard_stop:
                self.message += "; stopped at once by a second signal: the last checkpoint was kept as it was"
            raise Interrupted(self.message) from None
        except DumpflowError as e:
            self.status, self.message = "failed", str(e)
            raise
        except Exception as e:                      # a full disk, an unwritable file, ...
            self.status, self.message = "failed", f"{type(e).__name__}: {e}"
            raise DumpflowError(f"the run failed at t = {m.time:.6g} s: {self.message}") from None
        finally:
            self.wall_time = _time.perf_counter() - start
            try:
                if self.out is not None:
                    self._write_final()
            finally:
                # only now: a second signal while the final files are written must reach our
                # handler (stop at once, keep the last checkpoint), not kill the process
                for sig, h in old.items():
                    signal.signal(sig, h)
        return self.summary()

    def _write_final(self) -> None:
        """The outputs at the end, however the run ended; a checkpoint only at a consistent state
        (the end, or the output time a first signal stopped at), never after a hard stop."""
        self._finishing = True
        try:
            if self.status in ("completed", "interrupted") and getattr(self, "_main_started", False) \
                    and not self._hard_stop:
                self.write_checkpoint()
            self.write_outputs()
        except Exception as e:
            if self.status != "failed":
                self.status, self.message = "failed", f"writing the outputs: {type(e).__name__}: {e}"
            try:                                     # at least say why, if anything can be written
                write_json(self.out / "summary.json", self.summary())
            except Exception:
                pass
            raise DumpflowError(f"the run's outputs could not all be written into {self.out}: "
                                f"{type(e).__name__}: {e}") from None

    def _on_signal(self, signum, frame):
        """First signal: stop at the next output time (a consistent state to checkpoint);
        a second one stops at once."""
        if self._stop is not None or self._finishing:
            self._hard_stop = True
            if self._finishing:    # the final files: let them finish, keep the checkpoint
                print("[dumpflow] finishing the outputs; the last checkpoint is kept as it was", file=sys.stderr,
                      flush=True)
                return
            raise KeyboardInterrupt
        self._stop = signum
        print(f"[dumpflow] signal {signum}: stopping at the next output time (again to stop now)",
              file=sys.stderr, flush=True)

    # -- checkpoints -----------------------------------------------------------------------
    def write_checkpoint(self) -> None:
        """DIR/checkpoint.npz: the model's state and the records, enough to continue bitwise
        (arrays and a manifest, no code: ``output.checkpoint``)."""
        if self.out is None:
            return
        from .output import checkpoint
        state = {"model": self.model, "rows": self.rows, "snapshots": self.snapshots, "frames": self.frames,
                 "settle_info": self.settle_info, "step_wall_time": self.step_wall_time,
                 "paraview_frames": self.paraview.frames if self.paraview is not None else None}
        steps = getattr(self.model, "steps", 0)
        checkpoint.save(self.out, state, self.case.model_dump(mode="json"), __version__, self.model.time, steps)
        self.checkpoint_time = float(self.model.time)

    @classmethod
    def resume(cls, out, overrides=None, progress=None) -> "Simulation":
        """A Simulation that continues the run in ``out`` from its checkpoint
        (``overrides`` may change time.end and output settings only).  The model is
        built again from ``out``/case.toml and the checkpoint's state poured into it;
        everything is written into ``out``, wherever the run first was."""
        import copy
        from .case import build_model
        from .case.loading import apply_overrides, read_case_dict, validate_case
        from .output import checkpoint
        out = Path(out)
        if not out.is_dir():
            raise DumpflowError(f"resume: '{out}' is not a folder")
        if not (out / "case.toml").exists():
            raise DumpflowError(f"resume: '{out}' has no case.toml: it is not a dumpflow run folder")
        data, _ = read_case_dict(str(out / "case.toml"))
        saved = validate_case(data, str(out / "case.toml"))
        manifest, arrays = checkpoint.load(out, saved.model_dump(mode="json"), __version__)
        for item in overrides or []:
            key = item.split("=", 1)[0].strip()
            if not (key.startswith("time.") or key.startswith("output.")):
                raise DumpflowError(f"resume --set {key}: only time.* and output.* may change when a run continues")
        case = validate_case(apply_overrides(copy.deepcopy(data), overrides or []), str(out / "case.toml"))
        if case.time.end < manifest["time_s"] - 1e-12:
            raise DumpflowError(f"resume: time.end = {case.time.end:g} s is before the checkpoint "
                                f"(t = {manifest['time_s']:.6g} s)")
        fresh = {"model": build_model(saved), "rows": [], "snapshots": [], "frames": [], "settle_info": None,
                 "step_wall_time": 0.0, "paraview_frames": None}
        state = checkpoint.restore(fresh, manifest["tree"], arrays)
        sim = cls(case, state["model"], out, progress=progress)
        sim.rows, sim.snapshots, sim.frames = state["rows"], state["snapshots"], state["frames"]
        sim.settle_info, sim.step_wall_time = state["settle_info"], state["step_wall_time"]
        if state["paraview_frames"] is not None:
            from .output.paraview import ParaViewSeries
            sim.paraview = ParaViewSeries(out)
            sim.paraview.frames = {k: [tuple(f) for f in v] for k, v in state["paraview_frames"].items()}
        if case.time.end != saved.time.end:
            write_toml(out / "case.toml", case.model_dump(mode="json"))
        return sim

    def _rate(self) -> str:
        w = max(self.step_wall_time, 1e-9)
        if self.has_fluid:
            f = self.fluid
            return f"dt {f.dt:.2e} s ({f.dt_limited_by}), {f.grid.n_cells * f.steps / w:.2e} cell-steps/s"
        return f"{self.dem.particles.n_mobile * self.dem.steps / w:.2e} particle-steps/s"

    # -- outputs ---------------------------------------------------------------------------
    def summary(self) -> dict:
        c, m = self.case, self.model
        s = {
            "case": c.name, "version": __version__, "dimension": c.dimension, "status": self.status,
            "sim_time_s": m.time, "wall_time_s": self.wall_time, "compile_time_s": self.compile_time,
            "fluid_steps": 0, "dem_steps": 0, "n_particles": 0, "n_particles_lost": 0,
            "water_volume_rel_error": None,
        }
        rows = np.array(self.rows if self.rows else [self.diagnostics_row()], dtype=float)
        t, col = rows[:, 0], 1
        for pr in self.probes:
            merge_summary(s, pr.summarise(t, rows[:, col:col + len(pr.columns)], m))
            col += len(pr.columns)
        if self.has_particles:
            self._particle_summary(s)
        if self.has_fluid:
            self._fluid_summary(s)
        if self.message:
            s["message"] = self.message
        return s

    def _fluid_summary(self, s: dict) -> None:
        m = self.fluid
        steps = max(m.steps, 1)
        cells = m.grid.n_cells
        s.update({
            "fluid_steps": m.steps, "fluid_grid": list(m.grid.n), "fluid_cells": cells,
            "fluid_dt_last_s": m.dt, "fluid_dt_limited_by": m.dt_limited_by,
            "vof_substeps": m.vof_substeps,
            "pressure_solver": m.pressure.name, "pressure_iterations_mean": m.solve_iterations / steps,
            "cell_steps_per_s": cells * m.steps / self.step_wall_time if self.step_wall_time else None,
            "phase_us_per_cell_step": {k: 1e6 * v / (cells * steps) for k, v in self.model.phase_time.items()},
            "water_volume_initial_m3": m.initial_water_volume,
            "water_redistributed_m3": getattr(m.free_surface, "redistributed", 0.0),
        })
        if self.has_particles:
            c = self.model
            s.update({"dem_substeps_per_fluid_step": c.dem_substeps / steps,
                      "void_fraction_min": float(m.state.void_fraction[m.grid.interior()].min()),
                      "cells_raised_to_void_fraction_min": int(c.void_fraction_raised),
                      "fluid_steps_limited_by": dict(sorted(c.limit_steps.items(), key=lambda kv: -kv[1])),
                      "slab_depth_m": c.slab_depth, "void_fraction_rule": c.representation.name,
                      "wall_time_per_simulated_s": self.wall_time / max(m.time, 1e-12)})

    def _particle_summary(self, s: dict) -> None:
        c, m, p = self.case, self.dem, self.dem.particles
        mob = p.mobile
        steps = m.steps
        lim = m.time_step_limit
        s.update({
            "dem_steps": steps,
            "n_particles": int(mob.sum()), "n_fixed_particles": int((~mob).sum()),
            "n_particles_lost": int(p.lost.sum()),
            "dem_dt_s": m.dt, "dem_dt_limit_s": lim.dt_max, "dem_dt_limited_by": lim.limited_by,
            "particle_steps_per_s": int(mob.sum()) * steps / self.step_wall_time if self.step_wall_time else None,
            "neighbor_list_rebuilds": m.rebuilds,
        })
        if self.settle_info is not None:
            s["settle"] = self.settle_info
        live = mob & p.active
        y, r = p.pos[live, 1], p.radius[live]
        if "bed" in c.metrics and live.any():
            h = bed_height(y - c.domain.lower[1], r)
            ext = np.asarray(c.domain.upper) - np.asarray(c.domain.lower)
            area = ext[0] * ext[2]          # the domain's cross-section (x-z) [m^2]
            s["bed_height_m"] = h
            s["solid_fraction"] = solid_fraction(y - c.domain.lower[1], r, area, h) if c.dimension == 3 else None
        if "terminal_velocity" in c.metrics and live.any():
            # the settling speed at the end, and how steady it was over the last tenth of the run
            s["terminal_velocity_m_s"] = float(-p.vel[live, 1].mean())
            sp = np.array([r[2] for r in self.rows])
            tail = sp[int(0.9 * len(sp)):]
            s["terminal_velocity_spread_rel"] = float((tail.max() - tail.min()) / max(tail.mean(), 1e-12)) if len(tail) else None
        if "deposit" in c.metrics and live.any() and c.deposit is not None:
            d = c.deposit
            diam = 2.0 * float(p.radius[mob].max())
            top = d.max_y if d.max_y is not None else (c.fluid_box()[1][1] if c.fluid else c.domain.upper[1])
            dep = y <= top
            s["deposit"] = deposit_metrics(p.pos[live, 0][dep], y[dep], r[dep], d.floor_y, d.bin_width or diam,
                                           d.min_thickness or diam, (c.domain.lower[0], c.domain.upper[0]))

    def write_timeseries(self) -> None:
        write_csv(self.out / "timeseries.csv", self.header, self.rows)

    def write_outputs(self) -> None:
        self.write_timeseries()
        if self.has_particles:
            self.write_particles()
        summary = self.summary()
        write_json(self.out / "summary.json", summary)
        try:
            from .output.files import toml_text
            from .output.history import write_history
            write_history(self.out / "history.h5", self.header, self.rows, summary,
                          toml_text(self.case.model_dump(mode="json")))
        except ImportError:          # h5py is a dependency; a broken install still keeps the CSV
            pass
        if self.snapshots or self.frames:
            from .output.files import write_npz
            write_npz(self.out / "snapshots.npz", self.snapshots)
            write_npz(self.out / "frames.npz", self.frames)
        if self.case.output.figures and self.status in ("completed", "interrupted", "diverged"):
            from .plotting.figures import write_figures
            write_figures(self.out / "figures", self.case, self.header, self.rows, self.snapshots,
                          self.final_particles(), self.frames)

    def final_particles(self) -> dict | None:
        if not self.has_particles:
            return None
        p = self.dem.particles
        return {"pos": p.pos.copy(), "radius": p.radius.copy(), "mobile": p.mobile.copy(), "lost": p.lost.copy()}

    def write_particles(self) -> None:
        p = self.dem.particles
        header = ["x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "diameter_m", "density_kg_m3",
                  "fixed", "lost"]
        rows = [[*map(float, p.pos[i]), *map(float, p.vel[i]), float(2 * p.radius[i]), float(p.density[i]),
                 int(not p.mobile[i]), int(p.lost[i])] for i in range(len(p))]
        write_csv(self.out / "particles_final.csv", header, rows)


def _raise_interrupted(signum, frame):
    raise Interrupted(f"signal {signum}")


def _main_thread() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()


def take_snapshot(sim) -> dict:
    """The state the paper's figures show, at the current time (2D: the x-y plane; 3D: the middle z slice)."""
    snap = {"t": float(sim.model.time)}
    if sim.has_fluid:
        f = sim.fluid
        k = f.grid.n[2] // 2
        snap["water_fraction"] = f.water_fraction()[:, :, k].copy()
        snap["velocity"] = f.cell_velocity()[:, :, k, :2].copy()
        snap["x_faces"], snap["y_faces"] = f.grid.faces[0].copy(), f.grid.faces[1].copy()
        if sim.markers is not None:
            snap["markers"] = sim.markers.pos[:, :2].copy()
    if sim.has_particles:
        p = sim.dem.particles
        snap["particles"] = p.pos[:, :2].copy()
        snap["radius"] = p.radius.copy()
        snap["mobile"] = p.mobile.copy()
        snap["contact_force"] = np.sqrt((p.contact_force ** 2).sum(axis=1))
        snap["particle_velocity"] = p.vel[:, :2].copy()
        if sim.has_fluid:
            # the water velocity at each bead the coupled step used (0 outside the water)
            snap["water_velocity_at_particles"] = p.drag_vel[:, :2].copy()
    return snap


def take_frame(sim) -> dict:
    """A light frame of the animation: the water fraction and where the beads are."""
    fr = {"t": float(sim.model.time)}
    if sim.has_fluid:
        f = sim.fluid
        fr["water_fraction"] = f.water_fraction()[:, :, f.grid.n[2] // 2].astype(np.float32)
        fr["x_faces"], fr["y_faces"] = f.grid.faces[0].copy(), f.grid.faces[1].copy()
    if sim.has_particles:
        p = sim.dem.particles
        fr["particles"] = p.pos[:, :2].astype(np.float32)
        fr["mobile"] = p.mobile.copy()
    return fr
