"""The Python API: the same doors as the CLI."""
from __future__ import annotations

from pathlib import Path

from .case import build_model, load_case
from .case.schema import Case
from .simulation import Simulation


def run(case: str | Path | Case | None = None, out: str | Path | None = None,
        overrides: list[str] | None = None, progress: bool | None = False, force: bool = False) -> dict:
    """Run a case (built-in name, TOML path or a ``Case``) and return its summary.

    With ``out`` the outputs (summary.json, timeseries.csv, case.toml,
    particles_final.csv) are written there; a folder that holds a run already is
    refused unless ``force`` (which replaces it).
    """
    c = case if isinstance(case, Case) else load_case(case, overrides)
    sim = Simulation(c, build_model(c), out, progress=progress, force=force)
    return sim.run()


def check(case: str | Path | Case | None = None, overrides: list[str] | None = None) -> dict:
    """The resolved case and the derived numbers, without running it."""
    from .case.estimates import derived_numbers
    c = case if isinstance(case, Case) else load_case(case, overrides)
    return {"case": c.model_dump(mode="json"), "derived": derived_numbers(c)}
