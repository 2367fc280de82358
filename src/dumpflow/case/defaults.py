"""Each default once: a case key's default is the keyword default of the constructor it feeds.

The schema's fields read them from the constructors (``default(MultigridPCG, "tolerance")``),
so a default changed in the code is the case file's default too, and the two cannot drift.
"""
from __future__ import annotations

import inspect


def default(cls, name: str):
    """The default of keyword ``name`` of ``cls(...)``; an error at import if it has none."""
    p = inspect.signature(cls).parameters[name]
    if p.default is inspect.Parameter.empty:
        raise TypeError(f"{cls.__name__}({name}=...) has no default for the schema to take")
    return p.default
