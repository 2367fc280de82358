"""What the figures read of a case, as plain data (``figure_case``).

The figure process (``worker``) is sent each job's arguments by pickle.  A ``Case`` pickled
there made it import the case's schema and with it the model, its kernels and Numba: ~0.6 s of
its CPU and ~75 MB of its memory at every command, beside a run already short of CPU (the 2D
hopper's figure process used 4.7-6.3 s of CPU; RSS 140 against 64 MB for matplotlib alone).
A ``FigureCase`` holds only numbers, strings, lists and simple namespaces, so the process
imports matplotlib and the plotting modules only.  A moving wall keeps its motion (its
position at a snapshot's time is the motion's), so a case with one still loads the model there.

The figures read a ``FigureCase`` and a ``Case`` alike: the same attribute names and the same
three methods (``all_gauges``, ``sloshing_mode``, ``fluid_box``), whose answers are taken once.
"""
from __future__ import annotations

from types import SimpleNamespace


class FigureCase:
    """The case as the figures read it (``figure_case``)."""

    def __init__(self, **fields):
        self.__dict__.update(fields)

    def all_gauges(self) -> list:
        return self._gauges

    def sloshing_mode(self):
        return self._sloshing

    def fluid_box(self):
        return self._fluid_box


def figure_case(case) -> FigureCase:
    """The plain-data view of ``case`` (a ``case.schema.Case``) that the figures need."""
    p, dep, db = case.particles, case.deposit, case.dam_break
    walls = [SimpleNamespace(name=w.name, type=w.type, motion=getattr(w, "motion", None),
                             **{k: getattr(w, k) for k in ("a", "b", "lower", "upper", "open") if hasattr(w, k)})
             for w in case.walls]
    return FigureCase(
        name=case.name, metrics=list(case.metrics), gravity=tuple(case.gravity),
        domain=SimpleNamespace(lower=tuple(case.domain.lower), upper=tuple(case.domain.upper)),
        output=SimpleNamespace(snapshot_times=list(case.output.snapshot_times),
                               contact_force_times=list(case.output.contact_force_times)),
        settle=SimpleNamespace(enabled=case.settle.enabled, release_walls=list(case.settle.release_walls)),
        walls=walls,
        particles=None if p is None else SimpleNamespace(lightest_density=p.lightest_density, grading=p.grading,
                                                         coarse_graining=p.coarse_graining),
        deposit=None if dep is None else SimpleNamespace(bin_width=dep.bin_width, min_thickness=dep.min_thickness,
                                                         floor_y=dep.floor_y, reference_width=dep.reference_width),
        dam_break=None if db is None else SimpleNamespace(column_width=db.column_width),
        _gauges=[SimpleNamespace(name=g.name, x=g.x) for g in case.all_gauges()],
        _sloshing=case.sloshing_mode(),
        _fluid_box=case.fluid_box() if case.fluid is not None else None,
    )
