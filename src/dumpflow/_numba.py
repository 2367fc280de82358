"""Numba set-up shared by every kernel.

* ``cache=True`` everywhere, so a second process loads the compiled kernels
  (~0.3 s) instead of compiling them again (seconds).
* The cache lives in a folder named by a hash of the package's sources
  (``~/.cache/dumpflow/numba-<hash>``, or ``$NUMBA_CACHE_DIR`` when set):
  Numba checks only a kernel's own file, so a kernel whose callee in another
  file had changed ran the callee it was compiled with.  Measured: the 3D
  hopper's DEM took 7.1 s from a cache kept across edits of neighbors.py and
  5.1 s compiled afresh; a dumpflow upgraded in place could run old code.
  The three newest folders are kept.
* OpenMP threading layer first: on this machine kind TBB was 1.5-3x slower
  for the gather-form DEM kernels (DESIGN.md, performance notes).  The
  priority must be set before the first parallel kernel runs, hence here.
"""
import hashlib
import os
import shutil
from pathlib import Path

os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp workqueue tbb")


def source_stamp(root: Path) -> str:
    """A hash of every ``.py`` file below ``root``, names and contents (~5 ms for the package)."""
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def cache_home() -> Path:
    """dumpflow's cache folder: $XDG_CACHE_HOME/dumpflow, else ~/.cache/dumpflow (not made here;
    RuntimeError or KeyError without a home folder)."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "dumpflow"


SOURCES = source_stamp(Path(__file__).resolve().parent)
"""The stamp of this dumpflow's sources: what the kernels' cache and the kept settled beds
(``simulation.settled``) are valid for."""


def _cache_dir() -> str | None:
    """The kernels' cache folder for these sources, made (None: leave Numba's default)."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    try:
        base = cache_home()
        here = base / f"numba-{SOURCES}"
        here.mkdir(parents=True, exist_ok=True)
        old = sorted((p for p in base.glob("numba-*") if p != here), key=lambda p: p.stat().st_mtime)[:-2]
        for p in old:                  # keep this one and the two newest others
            shutil.rmtree(p, ignore_errors=True)
    except (OSError, RuntimeError, KeyError):     # no home folder, or not writable: Numba's default
        return None
    return str(here)


_dir = _cache_dir()
if _dir is not None:
    os.environ["NUMBA_CACHE_DIR"] = _dir

import numba  # noqa: E402

if _dir is not None:
    numba.config.CACHE_DIR = _dir      # numba may have been imported (and its config read) before us
numba.config.THREADING_LAYER_PRIORITY = os.environ["NUMBA_THREADING_LAYER_PRIORITY"].split()

from numba.core import caching as _caching  # noqa: E402

_PACKAGE = Path(__file__).resolve().parent
# the names of Numba's cache classes (underscored before 0.6x): without them, Numba's locators alone
_Impl = getattr(_caching, "CacheImpl", None) or getattr(_caching, "_CacheImpl", None)
_UserLocator = getattr(_caching, "UserProvidedCacheLocator", None) or getattr(_caching, "_UserProvidedCacheLocator",
                                                                           object)


class PackageCacheLocator(_UserLocator):
    """Numba's cache for dumpflow's kernels, in the cache folder by their path in the package
    (``particles/forces.py`` -> ``<CACHE_DIR>/dumpflow/particles``), not by the folder the package
    was installed in: Numba names a kernel's cache by its file's absolute folder, so the same
    sources installed twice (``pip install .`` and then ``pip install -e .``, as CI does; a second
    checkout of the same commit) compiled everything twice, ~1.5 min of CPU each for the kernels of
    the 2D hopper.  The cache folder is already named by the stamp of all of the package's sources
    (``SOURCES``), and Numba checks each kernel's own file again (this Numba, 0.68, by a hash of
    its contents; older ones by its time and size, where a copy only compiles again), so kernels
    found here were compiled from these very sources.  Files outside the package: Numba's own
    locators."""

    def __init__(self, py_func, py_file):
        super().__init__(py_func, py_file)
        rel = Path(py_file).resolve().parent.relative_to(_PACKAGE)
        self._cache_path = os.path.join(numba.config.CACHE_DIR, "dumpflow", *rel.parts)

    @classmethod
    def from_function(cls, py_func, py_file):
        try:
            Path(py_file).resolve().relative_to(_PACKAGE)
        except (ValueError, OSError):
            return None
        return super().from_function(py_func, py_file)


if _Impl is not None and _UserLocator is not object and PackageCacheLocator not in _Impl._locator_classes:
    _Impl._locator_classes.insert(0, PackageCacheLocator)

njit = numba.njit(cache=True, fastmath=False, nogil=True)
"""Decorator for serial kernels and pointwise laws (inlined into callers)."""

njit_inline = numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
"""Decorator for a small function called once per particle or contact that takes arrays or
tuples of arrays: inlined by Numba itself, before its reference-count pruning.  As a call,
each array argument is an atomic increment and decrement of its reference count (a
``ParticleArrays`` argument, 15 of each): measured with perf, the calls of ``_scan_cells``,
``_scan_walls`` and ``wall_direction`` were most of a neighbour-list build."""


def njit_parallel(fn):
    """Decorator for kernels that loop over particles with ``prange``."""
    return numba.njit(cache=True, parallel=True, fastmath=False, nogil=True)(fn)


prange = numba.prange


def law_dispatcher(name: str, nargs: int, table: dict):
    """A jittable function ``name(params, *args)`` that calls ``table[type(params)]``.

    The law is chosen by the *type* of its parameter tuple (one namedtuple
    class per law), so each kernel is compiled once per law, the call is
    resolved at compile time (no branch in the loop), and the compiled kernel
    can be cached on disk: a jitted function passed as an argument cannot be,
    its type changes from one process to the next.
    """
    from numba import types
    from numba.extending import overload

    arg_names = ", ".join(["params"] + [f"a{i}" for i in range(nargs)])
    ns: dict = {}
    exec(f"def {name}({arg_names}):\n    raise NotImplementedError('jit only')", ns)
    stub = ns[name]

    def select(params, *args):
        if isinstance(params, types.BaseNamedTuple):
            for cls, fn in table.items():
                if params.instance_class is cls:
                    ns2 = {"fn": fn}
                    exec(f"def impl({arg_names}):\n    return fn({arg_names})", ns2)
                    return ns2["impl"]
        return None

    ns3 = {"select": select}
    exec(f"def typer({arg_names}):\n    return select({arg_names})", ns3)
    overload(stub)(ns3["typer"])
    return stub


# -- threads by the work, not by the machine ------------------------------------------------
# Measured (2D hopper, 700 beads, markers off, run time): 2 threads 7.1 s quiet but 26.4 s beside
# one CPU-bound process (OpenMP threads that spin and wait on each other); 1 thread 9.1 s quiet and
# 8.6 s loaded.  OMP_WAIT_POLICY=PASSIVE: 12.9 s quiet, 8.6 s loaded; GOMP_SPINCOUNT=1000: 11.4 s
# loaded.  So by default a loop gets one thread per 20,000 items (a few hundred beads: one thread,
# robust on a shared machine and for several runs at once); --threads N asks for N, whatever the work
# (a quiet machine: the 2D hopper 22 % faster with 2).
MIN_ITEMS_PER_THREAD = 20_000
_requested: int | None = None
_ceiling: int | None = None


def request_threads(n: int | None) -> None:
    """The thread count every parallel loop uses (``--threads``, capped by NUMBA_NUM_THREADS);
    None: by the work (``threads_for``)."""
    global _requested
    if n is not None and n < 1:
        from .errors import DumpflowError
        raise DumpflowError(f"--threads {n}: give at least 1")
    _requested = n


def limit_threads(n: int | None) -> None:
    """At most ``n`` threads in any parallel loop, whatever is asked or the work would take
    (a sweep member: the cores over the members running at once); None: no limit but
    NUMBA_NUM_THREADS.  A limit, not a count: a member of a few hundred beads still runs on one
    thread.  Giving such a member the two cores of a one-worker sweep made its OpenMP threads wait
    on each other beside any other process: a 0.25 s settle-slab member (~2 s alone) ran for
    minutes beside the test suite."""
    global _ceiling
    _ceiling = None if n is None else max(1, int(n))


def cores() -> int:
    """The cores this process may run on (its CPU affinity; the machine's count where there is none)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                      # not Linux
        return os.cpu_count() or 1


def threads_for(items: int) -> int:
    """Threads for a parallel loop over ``items``: the user's count if given, else one per
    MIN_ITEMS_PER_THREAD; never more than NUMBA_NUM_THREADS or the limit (``limit_threads``)."""
    top = numba.config.NUMBA_NUM_THREADS if _ceiling is None else min(numba.config.NUMBA_NUM_THREADS, _ceiling)
    if _requested is not None:
        return max(1, min(top, _requested))
    return max(1, min(top, items // MIN_ITEMS_PER_THREAD))


def use_threads_for(items: int) -> None:
    n = threads_for(items)
    if numba.get_num_threads() != n:
        numba.set_num_threads(n)
