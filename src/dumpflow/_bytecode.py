"""dumpflow's modules compiled to bytecode, as ``pip install .`` leaves them.

An editable install (README's Quick start) relies on Python writing each module's ``.pyc`` at its
first import.  Where ``PYTHONDONTWRITEBYTECODE`` is set (this project's workplace sets it), none is
ever written, and every process compiles the package's sources again before it runs anything:
measured, the dam-break-obstacle command 3.69 s against 3.28 s with the bytecode (medians of five
alternated runs; ~0.4 s in each pair), and the test suite starts ~45 such processes.  The variable
only stops the import system from writing; the bytecode written here is read.  The test suite and
the benchmarks call this first, so that what they measure is what a user's install runs; dumpflow
itself never does (a user who set the variable meant it).
"""
from __future__ import annotations

import compileall
from pathlib import Path


def compile_package() -> bool:
    """Write the bytecode of every module of this dumpflow that lacks it or whose source changed
    (~0.06 s when all are up to date).  False where some could not be written (a read-only
    install): those are compiled at import, as before."""
    return bool(compileall.compile_dir(str(Path(__file__).resolve().parent), quiet=1))
