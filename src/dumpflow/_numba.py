"""Numba set-up shared by every kernel.

* ``cache=True`` everywhere, so a second process loads the compiled kernels
  (~0.3 s) instead of compiling them again (seconds).
* OpenMP threading layer first: on this machine kind TBB was 1.5-3x slower
  for the gather-form DEM kernels (DESIGN.md, performance notes).  The
  priority must be set before the first parallel kernel runs, hence here.
"""
import os

os.environ.setdefault("NUMBA_THREADING_LAYER_PRIORITY", "omp workqueue tbb")

import numba  # noqa: E402

numba.config.THREADING_LAYER_PRIORITY = os.environ["NUMBA_THREADING_LAYER_PRIORITY"].split()

njit = numba.njit(cache=True, fastmath=False, nogil=True)
"""Decorator for serial kernels and pointwise laws (inlined into callers)."""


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
