"""Simulation(model, stop_time, writers): the clock, the stages, the writers, signals.

A run has an optional preparation stage (``Settle``: the particles come to rest with the
gate walls in place, which are then removed; the clock is set to t = 0 at release) and the
main stage to ``stop_time``.  The main stage steps the model to the union of its writers'
instants (``writers``, ``schedule``: exact times, matched by equality) and calls the writers
whose instant it is; the probes (``diagnostics.probes``) give the summary's numbers.  The
summary is written at the end, and also when the run is interrupted (Ctrl-C, SIGTERM) or
diverges, with ``status`` saying which.  A Simulation knows no case file: ``case.build``
makes it (``build_simulation``) and continues one (``resume_simulation``); ``RunInfo``
carries what the outputs say about the case (its name, dimension, resolved table).
"""
from __future__ import annotations

import signal
import sys
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._version import __version__
from ..diagnostics.contacts import contact_stats
from ..diagnostics.probes import merge_summary
from ..errors import DumpflowError, SimulationDiverged
from ..models.contract import callback
from ..output.background import FileQueue, Now
from ..output.files import write_csv, write_json, write_toml
from ..progress import Progress
from .writers import CheckpointWriter

SWITCH_INTERVAL_S = 0.001
"""The interpreter's switch interval during a run (``sys.setswitchinterval``; restored after).
Every compiled kernel releases the interpreter's lock, and the model's thread takes it back after
each; where the files' or the markers' thread is running Python then, the model's thread waits
until that thread lets go, at the latest after the interval (Python's default 5 ms).  2D hopper,
three alternated runs each, the time the model's thread slept in its DEM calls (neither running
nor waiting to run: the lock): 0.39-0.46 s at 5 ms, 0.26-0.32 s at 1 ms (0.26-0.35 s at 0.2 ms;
0.05-0.08 s with the markers, files and figures off)."""


class Interrupted(Exception):
    """SIGINT or SIGTERM arrived; the run stops after writing what it has."""


@dataclass(frozen=True)
class RunInfo:
    """What the outputs say of the case: its name, dimension and resolved table (case.toml)."""
    name: str
    dimension: int
    case: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Settle:
    """The preparation stage: DEM steps until the kinetic energy falls below
    ``kinetic_energy_ratio`` of its peak or ``max_time`` [s] passed; then the walls named in
    ``release_walls`` are removed and the clock set to 0.  With ``reuse`` a bed an earlier run
    settled from the same DEM is poured in instead (``settled``)."""
    max_time: float
    kinetic_energy_ratio: float
    release_walls: tuple = ()
    reuse: bool = True


class Simulation:
    """Runs ``model`` to ``stop_time`` [s] and calls ``writers`` on their schedules; the probes
    of the time series give the summary, written with every other output into ``out`` (None:
    nothing is written, the records are kept in memory)."""

    def __init__(self, model, stop_time: float, writers=(), out: str | Path | None = None,
                 info: RunInfo | None = None, settle: Settle | None = None, progress: bool | None = None,
                 force: bool = False):
        self.model = model
        self.stop_time = float(stop_time)
        self.writers = list(writers)
        self.out = Path(out) if out is not None else None
        self.info = info or RunInfo("run", 3)
        self.settle_stage = settle
        self.progress = progress
        self.force = bool(force)          # replace a run already in ``out`` (else refused)
        self.checkpoint_time: float | None = None   # the time of the last checkpoint written [s]
        self._hard_stop = False
        self._finishing = False           # writing the final files: a signal no longer interrupts
        self.settle_info: dict | None = None
        self.status = "not started"
        self.wall_time = 0.0
        self.step_wall_time = 0.0
        self.compile_time = 0.0
        self.message = ""
        self.has_particles = model.dem is not None
        self.has_fluid = model.fluid is not None
        # the files writers hand over to be written beside the run (``output.background``)
        self.files = FileQueue() if self.out is not None else Now()

    # -- what writers and probes read ----------------------------------------------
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

    def writer(self, name: str):
        return next((w for w in self.writers if w.name == name), None)

    # -- stages --------------------------------------------------------------------------
    def _timed_advance(self, t: float) -> None:
        t0 = _time.perf_counter()
        self.model.advance_to(t)
        self.step_wall_time += _time.perf_counter() - t0

    def settle(self) -> dict:
        """Let the inserted particles come to rest (DEM only: before release the
        beads sit in the hopper, above the water), then open the release walls; or pour in
        the bed an earlier run settled from the same DEM (``settled``: the same to the bit)."""
        from . import settled
        s, m = self.settle_stage, self.dem
        start = _time.perf_counter()
        key = None
        if s.reuse:
            try:
                key = settled.bed_key(m, s)
            except DumpflowError:          # a state a checkpoint cannot hold: settled every time
                key = None
        info = settled.load_bed(m, key) if key is not None else None
        if info is not None:
            Progress("settling", s.max_time, self.progress).close(
                f"the bed settled by an earlier run from the same particles, walls and laws (settled at "
                f"{info['settle_time_s']:.2f} s; settle.reuse = false settles again)")
            info["reused"] = True
        else:
            info = self._settle()
            if key is not None:
                settled.keep_bed(m, key, info)
        info["wall_time_s"] = _time.perf_counter() - start      # this run's: settling, or pouring in
        self.model.release()
        return info

    def _settle(self) -> dict:
        """The settle stage itself: DEM steps to rest, the release walls removed, the clock at 0."""
        s, m = self.settle_stage, self.dem
        m.bodies_clock_running = False           # doors and pistons wait at their start for the release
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
        nc, overlap, _ = contact_stats(m.particles.arrays(), m.neighbors, m.wall_arrays)
        at_rest = bool(peak > 0 and ke < s.kinetic_energy_ratio * peak)
        bar.close(f"settled at {m.time - t0:.2f} s (kinetic energy {ke / peak if peak else 0:.1e} of its peak)"
                  if at_rest else f"not at rest after settle.max_time = {s.max_time:g} s (kinetic energy "
                                  f"{ke / peak if peak else 0:.1e} of its peak); released as it is")
        opened = {name: m.set_walls_enabled(name, False) for name in s.release_walls}
        missing = [k for k, v in opened.items() if v == 0]
        if missing:
            raise DumpflowError(f"settle.release_walls names {missing}, but no wall has that name; "
                                f"wall names in this case: {sorted(set(m.wall_names) - {''})}")
        info = {"settle_time_s": m.time - t0, "peak_kinetic_energy_J": peak, "kinetic_energy_J": ke,
                "at_rest": at_rest, "max_overlap_rel": float(overlap), "released_walls": list(s.release_walls),
                "dem_steps": int(round((m.time - t0) / m.dt)), "reused": False}
        m.time = 0.0
        m.steps = 0
        m.bodies_clock_running = True
        return info

    def _targets(self) -> tuple:
        """The instants of the main stage: the union of the writers' times (the checkpoints'
        resolved against the others)."""
        others = sorted({t for w in self.writers if not isinstance(w, CheckpointWriter) for t in w.times})
        for w in self.writers:
            if isinstance(w, CheckpointWriter):
                w.resolve(tuple(others), self.model.time)
        return tuple(others)

    def run(self, resume: bool = False) -> dict:
        """Settle (if asked), run to ``stop_time`` and write every output.

        With ``resume`` the model and the records come from a checkpoint
        (``case.build.resume_simulation``) and the run continues from its time.  SIGINT
        and SIGTERM are caught: the run stops at the next output time, writes a
        checkpoint and every output, and raises ``Interrupted``; a second one
        stops at once and keeps the last checkpoint as it was.  The output
        folder is claimed first (``output.run_folder``): a folder holding another
        run is refused unless ``force``, and a second writer is refused."""
        if self.out is None:
            return self._run(resume)
        from ..output.run_folder import RunFolder
        from ..runlog import attach
        with RunFolder(self.out, force=self.force, resume=resume):
            attach(self.out / "run.log", append=resume)      # the folder is ours: what was printed goes there
            return self._run(resume)

    def _run(self, resume: bool) -> dict:
        m = self.model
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
        switch = sys.getswitchinterval()
        sys.setswitchinterval(SWITCH_INTERVAL_S)      # given back in the finally below
        try:
            self.status = "running"
            if not resume:
                if self.settle_stage is not None:
                    self.settle_info = self.settle()
                if self.out is not None:
                    write_toml(self.out / "case.toml", self.info.case)
            targets = self._targets()
            self._main_started = True
            if not resume:
                for w in self.writers:
                    w.start(self)
            due = {t: [w for w in self.writers if t in w.times] for t in targets}
            bar = Progress("running", self.stop_time, self.progress, start_t=m.time)
            for t in targets:
                if t <= m.time + 1e-12:
                    continue                # done before the checkpoint this run resumed from
                self._timed_advance(t)
                for w in due[t]:
                    w.write(self)
                bar.update(m.time, self._rate())
                if self._stop is not None:
                    raise Interrupted(f"signal {self._stop}")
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
            sys.setswitchinterval(switch)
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
            try:
                if self.status in ("completed", "interrupted") and getattr(self, "_main_started", False) \
                        and not self._hard_stop and any(isinstance(w, CheckpointWriter) for w in self.writers):
                    self.write_checkpoint()     # written beside the final files and figures
                self.write_outputs()
            finally:
                self.files.close()          # every file handed over is on disk, whatever failed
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
    def checkpoint_state(self) -> dict:
        """What a checkpoint keeps: the model's state, every writer's records, the stage's."""
        return {"model": self.model, "writers": {w.name: w.records() for w in self.writers},
                "settle_info": self.settle_info, "step_wall_time": self.step_wall_time}

    def load_state(self, state: dict) -> None:
        self.model = state["model"]
        for w in self.writers:
            records = state["writers"].get(w.name)
            if records is not None:          # a writer the continued run adds starts empty
                w.load(records)
        self.settle_info, self.step_wall_time = state["settle_info"], state["step_wall_time"]

    def write_checkpoint(self) -> None:
        """DIR/checkpoint.npz: the model's state and the records, enough to continue bitwise
        (arrays and a manifest, no code: ``output.checkpoint``)."""
        if self.out is None:
            return
        from ..output import checkpoint
        checkpoint.save(self.out, self.checkpoint_state(), self.info.case, __version__, self.model.time,
                        self.model.steps, queue=self.files)
        self.checkpoint_time = float(self.model.time)

    def _rate(self) -> str:
        w = max(self.step_wall_time, 1e-9)
        if self.has_fluid:
            f = self.fluid
            limit = f.dt_limited_by.replace(" (output time)", "")     # one pair of brackets
            return f"dt {f.dt:.2e} s ({limit}), {f.grid.n_cells * f.steps / w:.2e} cell-steps/s"
        return f"{self.dem.particles.n_mobile * self.dem.steps / w:.2e} particle-steps/s"

    # -- outputs ---------------------------------------------------------------------------
    def summary(self) -> dict:
        m = self.model
        s = {
            "case": self.info.name, "version": __version__, "dimension": self.info.dimension, "status": self.status,
            "sim_time_s": m.time, "wall_time_s": self.wall_time, "compile_time_s": self.compile_time,
            "fluid_steps": 0, "dem_steps": 0, "n_particles": 0, "n_particles_lost": 0,
            "water_volume_rel_error": None,
        }
        ts = self.writer("timeseries")
        if ts is not None:                  # every probe, the end-of-run metrics (no columns) too
            t, table = ts.table(m)
            for pr in ts.probes:
                values = np.column_stack([table[c] for c in pr.columns]) if pr.columns else np.zeros((len(t), 0))
                merge_summary(s, pr.summarise(t, values, m, table))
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
        m, p = self.dem, self.dem.particles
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
        grains = p.grains[mob]
        if len(grains) and grains.max() > 1.0:             # coarse-grained parcels: what they stand for
            s["coarse_graining"] = {"factor": float(np.cbrt(grains.max())), "grains": float(grains.sum()),
                                    "grain_diameter_m": float(p.grain_diameter[mob].min())}
        if self.settle_info is not None:
            s["settle"] = self.settle_info

    def write_outputs(self) -> None:
        ts = self.writer("timeseries")
        if ts is not None:
            ts.finish(self)
        if self.has_particles:
            self.write_particles()
        summary = self.summary()
        write_json(self.out / "summary.json", summary)
        if ts is not None:
            ts.write_history(self, summary)
        for w in self.writers:
            if w is not ts:
                w.finish(self)
        self.files.close()                  # the report (a writer's close) lists what is on disk
        for w in self.writers:
            w.close(self)

    def final_particles(self) -> dict | None:
        if not self.has_particles:
            return None
        p = self.dem.particles
        return {"pos": p.pos.copy(), "radius": p.radius.copy(), "mobile": p.mobile.copy(), "lost": p.lost.copy(),
                "density": p.density.copy()}

    def write_particles(self) -> None:
        p = self.dem.particles
        header = ["x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "diameter_m", "density_kg_m3",
                  "fixed", "lost"]
        rows = [[*map(float, p.pos[i]), *map(float, p.vel[i]), float(2 * p.radius[i]), float(p.density[i]),
                 int(not p.mobile[i]), int(p.lost[i])] for i in range(len(p))]
        write_csv(self.out / "particles_final.csv", header, rows)


def _main_thread() -> bool:
    import threading
    return threading.current_thread() is threading.main_thread()
