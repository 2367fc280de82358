"""Simulation(model, stop_time, writers): the run steps to the union of its writers' exact
instants and calls each at its own; no Case is needed; checkpoints fall on instants the run
stops at anyway."""
import numpy as np
import pytest

from dumpflow.case import load_case
from dumpflow.case.build import build_fluid
from dumpflow.diagnostics.probes import WaterProbe
from dumpflow.simulation import Simulation
from dumpflow.simulation.schedule import every, first_at_or_after, listed
from dumpflow.simulation.writers import SnapshotWriter, TimeseriesWriter, Writer


def test_instants_are_exact_and_end_with_the_run():
    assert every(0.05, 0.15, last_at_end=True) == (0.05, 0.1, 0.15)       # 3 x 0.05 is not 0.15000000000000002
    assert every(0.02, 0.15) == (0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.15)
    assert every(0.1, 0.3, start=True)[0] == 0.0 and every(0.0, 1.0) == ()
    assert listed([0.3, -1, 0.1, 0.1, 2.0], 1.0) == (0.1, 0.3)
    # a checkpoint every 0.1 s lands on the first output instant at or after each 0.1 s
    assert first_at_or_after((0.04, 0.08, 0.12, 0.16, 0.2, 0.24), 0.1, 0.0) == (0.12, 0.2)
    assert first_at_or_after((0.04, 0.08, 0.12, 0.16, 0.2, 0.24), 0.1, 0.12) == (0.2,)


class Log(Writer):
    """A writer of our own: it records when it was called."""
    name = "log"

    def __init__(self, times):
        self.times, self.calls = tuple(times), []

    def start(self, sim):
        self.calls.append(("start", sim.model.time))

    def write(self, sim):
        self.calls.append(("write", sim.model.time))

    def finish(self, sim):
        self.calls.append(("finish", sim.model.time))


def test_a_simulation_of_a_model_and_writers_without_a_case(tmp_path):
    m = build_fluid(load_case("sloshing"))
    ts = TimeseriesWriter([WaterProbe()], every(0.05, 0.2, last_at_end=True))
    log = Log((0.07, 0.13))
    shots = SnapshotWriter((0.1,))
    summary = Simulation(m, 0.2, [ts, log, shots], out=tmp_path).run()
    # the model stopped at every instant of every writer, and each writer was called at its own
    assert [c for c in log.calls if c[0] == "write"] == [("write", pytest.approx(0.07, abs=1e-12)),
                                                         ("write", pytest.approx(0.13, abs=1e-12))]
    assert log.calls[0][0] == "start" and log.calls[-1][0] == "finish"
    assert [r[0] for r in ts.rows] == pytest.approx([0.0, 0.05, 0.1, 0.15, 0.2], abs=1e-12)
    assert [s["t"] for s in shots.records()] == pytest.approx([0.1], abs=1e-12)
    assert summary["sim_time_s"] == pytest.approx(0.2) and abs(summary["water_volume_rel_error"]) < 1e-6
    assert (tmp_path / "timeseries.csv").exists() and (tmp_path / "snapshots.npz").exists()
    header = (tmp_path / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header == ["t_s"] + WaterProbe.columns
    assert np.isfinite(summary["fluid_max_speed_m_s"])
