"""The settled bed, kept: a settle stage runs once per bed, not once per run.

A settle stage (``run.Settle``) is the DEM alone, from the model as built to a bed at rest.
What it gives depends on the DEM model and on nothing else: not on the water, the drag, the
end time or the outputs.  So the bed is kept (``~/.cache/dumpflow/settled/<key>.npz``, under
``$XDG_CACHE_HOME`` when set), and a later run whose DEM is built to the same state, by the
same code, for the same stage, pours the kept state into its model instead of settling
again: the same bed to the bit, and so the same run after it (tests/test_settled.py).
Measured 2026-12-20 on the 2-core machine: the 2D hopper's settle stage is 15,252 DEM steps,
1.3-1.5 s of its 6-8 s run, 0.014 s to pour in; hopper-3d's 12,546 steps, 17-20 s of 88 s,
0.03 s to pour in.  A sweep over the water, the drag or the end time settles each bed once.

The key, SHA-256 of:

* the sources' stamp (``_numba.SOURCES``): an edit of any module settles again;
* the stage's parameters (``run.Settle``);
* the DEM's whole state before the stage (``output.checkpoint.state_tree``: every array and
  number of the model, so the particles as inserted, their radii and densities, the walls, the
  fixed rows and bodies, the law table, the step, the skin, gravity) and the repr of the
  parameter objects that tree skips (the contact and rolling laws, the walls: every field).

What reaches the settle stage reaches it through the DEM model, so it is in the key; a
change anywhere else (the fluid, the coupling, the outputs, the time) keeps it.  The file is
a checkpoint's format (arrays and a manifest, no code, checksummed, written atomically); one
that cannot be read, fails its checksum or was written for another key is said so, settled
again and replaced.  ``settle.reuse = false`` neither reads nor writes one.  The
``KEEP`` most recently used beds are kept, within ``MAX_BYTES``, the others deleted.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import sys
from pathlib import Path

from .._numba import SOURCES, cache_home
from ..errors import DumpflowError
from ..output import checkpoint
from ..output.files import write_atomic

KEEP = 64
MAX_BYTES = 1 << 30
"""At most this many beds, and of at most this many bytes in all (hopper-3d's is 5 MB; a
field-scale load of a million parcels ~0.5 GB)."""


def folder() -> Path | None:
    """Where the beds are kept (None: no home folder to keep them in)."""
    try:
        return cache_home() / "settled"
    except (RuntimeError, KeyError):
        return None


def _skipped(obj) -> dict:
    """The repr of each parameter object among ``obj``'s attributes (and in its lists): what
    ``state_tree`` leaves out because a run rebuilds it from the case."""
    param = checkpoint.is_parameters
    out = {}
    for k, v in vars(obj).items():
        if param(v):
            out[k] = repr(v)
        elif isinstance(v, (list, tuple)) and any(param(x) for x in v):
            out[k] = [repr(x) for x in v]
    return out


def bed_key(dem, stage) -> str:
    """The key of the bed that ``stage`` makes of ``dem`` as it is now (see the module)."""
    arrays: dict = {}
    tree = checkpoint.state_tree(dem, arrays, "dem")
    h = hashlib.sha256()
    h.update(json.dumps({"format": checkpoint.FORMAT, "sources": SOURCES, "stage": dataclasses.asdict(stage),
                         "tree": tree, "parameters": _skipped(dem)}, sort_keys=True, default=repr).encode())
    h.update(checkpoint.arrays_digest(arrays).encode())
    return h.hexdigest()


def load_bed(dem, key: str) -> dict | None:
    """Pour the bed kept under ``key`` into ``dem`` and return its settle record, or None when
    none is kept (a file that cannot serve is said so on stderr and left to be replaced)."""
    where = folder()
    path = where / f"{key}.npz" if where is not None else None
    if path is None or not path.exists():
        return None
    try:
        manifest, arrays, intact = checkpoint.unpack(path)
        if not intact or manifest.get("format") != checkpoint.FORMAT or manifest.get("key") != key:
            raise ValueError("damaged, or not written for this bed")
        checkpoint.restore(dem, manifest["tree"], arrays)
    except (ValueError, KeyError, TypeError, DumpflowError) as e:
        print(f"[dumpflow] settling: the kept bed '{path}' cannot be used ({e}); settling again",
              file=sys.stderr, flush=True)
        return None
    try:
        os.utime(path)                     # recently used: kept by the pruning
    except OSError:
        pass
    return dict(manifest["settle"])


def keep_bed(dem, key: str, info: dict) -> Path | None:
    """Keep ``dem``'s state, just settled by the stage of ``key``, with its settle record
    ``info``; None (and a line on stderr) when it cannot be written: the run goes on."""
    where = folder()
    if where is None:
        return None
    try:
        path = write_atomic(where / f"{key}.npz", checkpoint.pack(dem, {"key": key, "settle": info}))
        _prune(where)
    except OSError as e:
        print(f"[dumpflow] settling: the settled bed could not be kept in '{where}' ({e}); the next run settles "
              f"again", file=sys.stderr, flush=True)
        return None
    return path


def _prune(where: Path, keep: int = KEEP, max_bytes: int = MAX_BYTES) -> None:
    """Delete all but the ``keep`` most recently used beds, and the older ones past
    ``max_bytes`` in all (the newest is always kept)."""
    beds = []
    for p in where.glob("*.npz"):
        try:
            st = p.stat()
            beds.append((st.st_mtime, st.st_size, p))
        except OSError:                    # deleted by another run meanwhile
            pass
    total = 0
    for n, (_, size, p) in enumerate(sorted(beds, key=lambda b: b[0], reverse=True)):
        total += size
        if n == 0 or (n < keep and total <= max_bytes):
            continue
        try:
            p.unlink()
        except OSError:
            pass
