"""The run of a model: ``Simulation(model, stop_time, writers)`` (``run``), the writers of every
output with their schedules (``writers``, ``schedule``).  ``case.build.build_simulation`` makes
one from a case, ``case.build.resume_simulation`` continues one from its checkpoint."""
from .run import Interrupted, RunInfo, Settle, Simulation
from .writers import take_frame, take_snapshot

__all__ = ["Interrupted", "RunInfo", "Settle", "Simulation", "take_frame", "take_snapshot"]
