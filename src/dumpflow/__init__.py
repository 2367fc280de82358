"""dumpflow: particles dumped into water, by DEM coupled with free-surface flow.

Python API (the same constructors as the case files)::

    import dumpflow
    summary = dumpflow.run("settle-slab", out="runs/slab", overrides=["time.end=0.2"])
    results = dumpflow.sweep("hopper", vary={"fluid.water.0.level": [0.13, 0.17, 0.21]}, seeds=5)
"""
from ._version import __version__  # noqa: E402

from .api import check, run, sweep  # noqa: E402

__all__ = ["__version__", "check", "run", "sweep"]
