"""The Python API: the same doors as the CLI."""
from __future__ import annotations

from pathlib import Path

from .case import load_case
from .case.schema import Case


def run(case: str | Path | Case | None = None, out: str | Path | None = None,
        overrides: list[str] | None = None, progress: bool | None = False, force: bool = False) -> dict:
    """Run a case (built-in name, TOML path or a ``Case``) and return its summary.

    With ``out`` the outputs (summary.json, timeseries.csv, case.toml,
    particles_final.csv) are written there; a folder that holds a run already is
    refused unless ``force`` (which replaces it).
    """
    c = case if isinstance(case, Case) else load_case(case, overrides)
    from .case.build import build_simulation
    sim = build_simulation(c, out, progress=progress, force=force)
    return sim.run()


def check(case: str | Path | Case | None = None, overrides: list[str] | None = None) -> dict:
    """The resolved case and the derived numbers, without running it."""
    from .case.estimates import derived_numbers
    c = case if isinstance(case, Case) else load_case(case, overrides)
    return {"case": c.model_dump(mode="json"), "derived": derived_numbers(c)}


def sweep(case: str | Path | None = None, vary: dict | None = None, seeds: int | None = None,
          out: str | Path | None = None, combine: str = "product", overrides: list[str] | None = None,
          scheduler: str | None = None, workers: int | None = None, force: bool = False,
          plot: list[str] | None = None, progress: bool = False):
    """Run a sweep on Dask and return its results as an xarray Dataset (``DIR/results.nc``).

    ``vary`` maps dotted case keys to lists of values, e.g. ``{"fluid.water.0.level": [0.13, 0.17]}``;
    ``seeds`` repeats every combination over N insertion seeds; ``combine`` is ``"product"`` or
    ``"zip"``; ``scheduler`` a running Dask scheduler (default: a LocalCluster on this machine).
    Members that finished before in ``out`` are not run again.  See ``dumpflow.sweeps``.
    """
    from .sweeps import sweep as _sweep
    return _sweep(case, vary, seeds, out, combine, overrides, scheduler, workers, force, plot, progress)
