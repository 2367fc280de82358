"""dumpflow: particles dumped into water, by DEM coupled with free-surface flow.

Python API (the same constructors as the case files)::

    import dumpflow
    summary = dumpflow.run("settle-slab", out="runs/slab", overrides=["time.end=0.2"])
    results = dumpflow.sweep("hopper", vary={"fluid.water.0.level": [0.13, 0.17, 0.21]}, seeds=5)
"""
from ._version import __version__  # noqa: E402

__all__ = ["__version__", "check", "run", "sweep"]


def __getattr__(name):
    """``dumpflow.run``, ``check`` and ``sweep`` imported at their first use (PEP 562), not with the
    package: importing any ``dumpflow.X`` imports this package first, and the figure process, which
    imports only ``dumpflow.plotting`` and ``dumpflow.output``, had loaded the whole model and Numba
    through ``api`` (``plotting.case_view``)."""
    if name in ("check", "run", "sweep"):
        from . import api
        return getattr(api, name)
    raise AttributeError(f"module 'dumpflow' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
