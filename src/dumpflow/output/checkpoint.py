"""Checkpoints that load no code: arrays plus a JSON manifest in one ``.npz``.

A checkpoint holds the state of a run, enough to continue it bitwise: every
array and number of the model's objects (particles, neighbour lists, contact
history, the fluid's fields, the pressure's first guess, markers, counters)
and the run's records (time-series rows, snapshots, animation frames).  It
holds no objects: on resume the model is built again from the folder's
``case.toml`` by the same constructors a run uses, and the state is poured
into it (``state_tree`` / ``restore``); the laws and parameters come from the
case, never from the file.

File: ``checkpoint.npz``, read with ``allow_pickle=False`` (NumPy refuses an
object array instead of unpickling it): ``manifest``, the UTF-8 JSON of: format, dumpflow
version, the SHA-256 of the resolved case, time, steps, the state tree (numbers, strings,
the names of the arrays), where each array lies, and the SHA-256 of the arrays' bytes; and
the arrays themselves, those of one dtype end to end in one member (``g0``, ``g1``, ...).
One member per dtype, not one per array (format 3), so that each dtype's arrays are written
back to back from their own memory (``_write``): the copies np.savez made of them (``tobytes``,
its BytesIO) held the interpreter's lock in the files' thread while the model's thread waited
for it after each compiled kernel (the 2D hopper's ~590 arrays, 11 checkpoints: 0.58-0.61 ->
0.37 s of CPU; the grouping alone under np.savez had given 0.61 -> 0.58 s).  One file,
written atomically, so the last consistent checkpoint is replaced only by a
complete new one.  ``load`` refuses, with the reason, a file that is not a
checkpoint, of another format or version, of another case than the folder's,
or whose arrays do not match their checksum.

Why not pickle (as before): a pickle runs code when loaded, so resuming a run
folder received from someone else ran whatever it held.
"""
from __future__ import annotations

import dataclasses
import hashlib
import io
import json
from pathlib import Path

import numpy as np

from ..errors import DumpflowError

# 2: the state's names follow the model's (``void_fraction`` for ``alpha``, the models/ room): a
# format-1 file would pour into attributes that no longer exist, so it is refused, not half-restored
FORMAT = 3
NAME = "checkpoint.npz"


def case_hash(case_dict: dict) -> str:
    """SHA-256 of the resolved case (canonical JSON)."""
    return hashlib.sha256(json.dumps(case_dict, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _is_namedtuple(x) -> bool:
    return isinstance(x, tuple) and hasattr(x, "_fields")


def is_parameters(x) -> bool:
    """Whether ``x`` is parameters a run rebuilds from the case (a pydantic model, a frozen
    dataclass, a slice): the state tree skips it."""
    return hasattr(x, "model_dump") or isinstance(x, slice) or (
        dataclasses.is_dataclass(x) and x.__dataclass_params__.frozen)


def state_tree(obj, arrays: dict, path: str = "s", _open=None):
    """The JSON tree of ``obj``'s state; its arrays go into ``arrays`` under their path.
    Parameter objects (pydantic models) and slices are rebuilt from the case: skipped."""
    _open = set() if _open is None else _open
    if isinstance(obj, (dict, list, tuple)) or hasattr(obj, "__dict__"):
        if id(obj) in _open:
            raise DumpflowError(f"checkpoint: {path} refers back to itself (internal error)")
        _open.add(id(obj))
        try:
            return _tree(obj, arrays, path, _open)
        finally:
            _open.discard(id(obj))
    return _tree(obj, arrays, path, _open)


_PLAIN = (float, int, bool, str, type(None))
"""The exact types whose value is their own tree (``_tree``; a subclass, such as a NumPy scalar,
goes through it)."""


def _tree(obj, arrays, path, _open):
    sub = lambda v, p: state_tree(v, arrays, p, _open)  # noqa: E731
    if isinstance(obj, np.ndarray):
        if obj.dtype == object:
            raise DumpflowError(f"checkpoint: {path} is an object array (internal error)")
        arrays[path] = obj
        return {"$a": path}
    if isinstance(obj, np.generic):
        return obj.item()
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    if isinstance(obj, dict):
        return {"$d": {str(k): sub(v, f"{path}.{k}") for k, v in obj.items()}}
    if _is_namedtuple(obj):
        return {"$n": [sub(v, f"{path}.{f}") for f, v in zip(obj._fields, obj)]}
    if isinstance(obj, (list, tuple)):
        key = "$l" if isinstance(obj, list) else "$t"
        if all(type(v) in _PLAIN for v in obj):
            # numbers and strings are their own tree: the same tree, without a call for each (the
            # time-series rows, 30 numbers a row, more rows at each checkpoint: the 2D hopper's
            # whole tree at 0.5 s 3.2 -> 1.9 ms; its rows' alone at 1.0 s were 5.7 ms before)
            return {key: list(obj)}
        return {key: [sub(v, f"{path}[{i}]") for i, v in enumerate(obj)]}
    if is_parameters(obj):
        return {"$skip": type(obj).__name__}           # parameters: rebuilt from the case
    if hasattr(obj, "__dict__"):
        # an object with work in flight (the markers' background step) names its state itself
        state = obj.checkpoint_state() if hasattr(obj, "checkpoint_state") else vars(obj)
        return {"$o": {k: sub(v, f"{path}.{k}") for k, v in state.items()}}
    raise DumpflowError(f"checkpoint: cannot store {path} of type {type(obj).__name__} (internal error)")


def restore(target, tree, arrays):
    """The state of ``tree`` poured into ``target`` (an object of the same structure, built
    from the case); returns the value to put where ``target`` was."""
    if isinstance(tree, dict):
        if "$a" in tree:
            a = np.array(arrays[tree["$a"]], copy=True, order="C")
            if isinstance(target, np.ndarray) and not target.flags.writeable:
                # read-only as built (the particles' radii): to Numba a type of its own, so a
                # writable copy made every kernel compile again (~40 s on a resume or a kept bed)
                a.flags.writeable = False
            return a
        if "$skip" in tree:
            return target
        if "$d" in tree:
            old = target if isinstance(target, dict) else {}
            return {k: restore(old.get(k), v, arrays) for k, v in tree["$d"].items()}
        if "$n" in tree:
            if not _is_namedtuple(target) or len(target) != len(tree["$n"]):
                raise DumpflowError("checkpoint: its structure does not match the model the case builds")
            return type(target)(*[restore(t, v, arrays) for t, v in zip(target, tree["$n"])])
        for key, kind in (("$l", list), ("$t", tuple)):
            if key in tree:
                old = list(target) if isinstance(target, (list, tuple)) and len(target) == len(tree[key]) \
                    else [None] * len(tree[key])
                return kind(restore(t, v, arrays) for t, v in zip(old, tree[key]))
        if "$o" in tree:
            if target is None:              # made lazily on first use (a solver's work space): made again
                return None
            if not hasattr(target, "__dict__"):
                raise DumpflowError("checkpoint: its structure does not match the model the case builds")
            for k, v in tree["$o"].items():
                setattr(target, k, restore(getattr(target, k, None), v, arrays))
            return target
    return tree


def _digest(layout: list, groups: list) -> str:
    """SHA-256 of where every array lies (names, dtypes, shapes, offsets) and of the groups' bytes
    (each group a list of arrays end to end: the same digest as of their concatenation)."""
    h = hashlib.sha256(json.dumps(layout).encode())
    for parts in groups:
        for a in parts:
            h.update(a)
    return h.hexdigest()


def arrays_digest(arrays: dict) -> str:
    """SHA-256 of named arrays as a checkpoint stores them (``_digest`` of their layout and groups)."""
    return _digest(*_grouped(arrays))


def _grouped(arrays: dict) -> tuple[list, list]:
    """(layout, groups): each array's [name, group, offset, shape] and, per dtype in the order met,
    its arrays' bytes (flat uint8 views, no copy of a contiguous array)."""
    index: dict = {}
    parts: list[list] = []
    layout = []
    sizes: list[int] = []
    for name, a in arrays.items():
        k = index.setdefault(a.dtype.str, len(index))
        if k == len(parts):
            parts.append([])
            sizes.append(0)
        parts[k].append(np.ascontiguousarray(a).reshape(-1).view(np.uint8))
        layout.append([name, k, sizes[k], list(a.shape)])
        sizes[k] += a.size
    return layout, parts


def _write(f, tree: dict, arrays: dict, header: dict) -> None:
    """The ``.npz`` of a state tree and its arrays into the binary file ``f``: the manifest, then
    each group as one ``.npy`` member whose arrays are written one after the other from their own
    memory, not joined, and not copied through ``np.savez``'s buffers (in the files' thread
    those copies, ~25 ms of the 2D hopper's ~55 ms a checkpoint, held the interpreter's lock)."""
    import zipfile
    layout, groups = _grouped(arrays)
    manifest = {"format": FORMAT, **header, "tree": tree, "arrays": layout, "arrays_sha256": _digest(layout, groups)}
    dtypes = {}
    for name, k, _, _ in layout:
        dtypes.setdefault(k, arrays[name].dtype)
    members = [("manifest", np.dtype(np.uint8), [np.frombuffer(json.dumps(manifest).encode(), np.uint8)])]
    members += [(f"g{k}", dtypes[k], parts) for k, parts in enumerate(groups)]
    with zipfile.ZipFile(f, "w", zipfile.ZIP_STORED, allowZip64=True) as z:
        for name, dtype, parts in members:
            size = sum(len(b) for b in parts) // dtype.itemsize
            with z.open(f"{name}.npy", "w", force_zip64=True) as m:
                np.lib.format.write_array_header_1_0(m, {"descr": np.lib.format.dtype_to_descr(dtype),
                                                         "fortran_order": False, "shape": (size,)})
                for b in parts:
                    m.write(b)


def pack(state, header: dict) -> bytes:
    """The ``.npz`` bytes of ``state`` (its arrays and a manifest: ``header``, the state tree, the
    arrays' names and checksum); a checkpoint and a kept settled bed (``simulation.settled``)."""
    arrays: dict = {}
    tree = state_tree(state, arrays)
    return pack_tree(tree, arrays, header)


def taken(state) -> tuple[dict, dict]:
    """(state tree, copies of its arrays) of ``state`` now: what ``pack_tree`` may pack later, in
    another thread, while the model changes its arrays in place (~3 ms for the 2D hopper's 10 MB)."""
    arrays: dict = {}
    tree = state_tree(state, arrays)
    return tree, {n: np.array(a, copy=True) for n, a in arrays.items()}


def pack_tree(tree: dict, arrays: dict, header: dict) -> bytes:
    """The ``.npz`` bytes of a state tree and its arrays (``pack``)."""
    buf = io.BytesIO()
    _write(buf, tree, arrays, header)
    return buf.getvalue()


def unpack(path: Path) -> tuple[dict, dict, bool]:
    """(manifest, arrays by path, whether the arrays match their checksum) of a file ``pack``
    wrote; ValueError with the reason for a file that is not one (truncated, foreign, pickled).
    A file of an earlier format gives its manifest (and no arrays), for ``load`` to say so."""
    try:
        with np.load(path, allow_pickle=False) as z:
            manifest = json.loads(bytes(z["manifest"]).decode())
            if manifest.get("format") != FORMAT:
                return manifest, {}, False
            layout = manifest["arrays"]
            groups = [z[f"g{k}"] for k in range(len({g for _, g, _, _ in layout}))]
            arrays = {}
            for name, g, offset, shape in layout:
                size = int(np.prod(shape, dtype=np.int64))
                arrays[name] = groups[g][offset:offset + size].reshape(shape)
    except Exception as e:                          # truncated, foreign, object arrays
        raise ValueError(f"{type(e).__name__}: {e}") from None
    return manifest, arrays, _digest(layout, [[g.view(np.uint8)] for g in groups]) == manifest.get("arrays_sha256")


def save(folder: Path, state: dict, case_dict: dict, version: str, time: float, steps: int, queue=None) -> None:
    """Write ``folder``/checkpoint.npz atomically from a state dict of objects and records: the
    state taken now, packed and written by ``queue`` (``output.background``; None: now)."""
    from .background import Now
    from .files import write_atomic
    header = {"dumpflow_version": version, "case_sha256": case_hash(case_dict), "time_s": float(time),
              "steps": int(steps)}
    tree, arrays = taken(state)
    (queue or Now()).submit(write_atomic, Path(folder) / NAME, lambda f: _write(f, tree, arrays, header))


def load(folder: Path, case_dict: dict, version: str) -> tuple[dict, dict]:
    """(the state tree, its arrays by path) of ``folder``/checkpoint.npz, checked against the
    folder's case and this dumpflow; DumpflowError with the reason otherwise."""
    path = Path(folder) / NAME
    if not path.exists():
        old = Path(folder) / "checkpoint.pkl"
        if old.exists():
            raise DumpflowError(f"resume: '{old}' is the old pickle checkpoint, which runs code when loaded; this "
                                f"dumpflow does not load it: run the case again")
        raise DumpflowError(f"resume: '{folder}' has no {NAME} (not a dumpflow run, or one stopped before its "
                            f"first checkpoint); run it again with dumpflow run")
    try:
        manifest, arrays, intact = unpack(path)
    except ValueError as e:
        raise DumpflowError(f"resume: '{path}' cannot be read ({e}); it is not a dumpflow checkpoint") from None
    if manifest.get("format") != FORMAT:
        raise DumpflowError(f"resume: '{path}' is checkpoint format {manifest.get('format')}, this dumpflow reads "
                            f"format {FORMAT}")
    if manifest.get("dumpflow_version") != version:
        raise DumpflowError(f"resume: the checkpoint was written by dumpflow {manifest.get('dumpflow_version')}, "
                            f"this is {version}; continue it with that version")
    if manifest.get("case_sha256") != case_hash(case_dict):
        raise DumpflowError(f"resume: '{path}' belongs to another case than '{Path(folder) / 'case.toml'}' (their "
                            f"hashes differ): the checkpoint was copied in, or the folder's case was edited or "
                            f"replaced by a run that stopped before its first checkpoint; run the case again")
    if not intact:
        raise DumpflowError(f"resume: '{path}' is damaged (its arrays do not match their checksum); run the case "
                            f"again")
    return manifest, arrays
