"""dumpflow: particles dumped into water, by DEM coupled with free-surface flow.

Python API (the same constructors as the case files)::

    import dumpflow
    summary = dumpflow.run("settle-slab", out="runs/slab", overrides=["time.end=0.2"])
"""
from ._version import __version__  # noqa: E402

from .api import check, run  # noqa: E402

__all__ = ["__version__", "check", "run"]
