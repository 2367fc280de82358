"""Atomic file writing: a crash never leaves a half-written file that looks valid.

Every file is written to a temporary name in the same folder and renamed
over the target (``os.replace`` is atomic on POSIX), so a reader sees the old
complete file or the new complete file.
"""
from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np
import tomli_w

# files get the permissions the user's umask gives (mkstemp alone makes them 0600)
_UMASK = os.umask(0o022)
os.umask(_UMASK)


def write_atomic(path: str | Path, text) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename: a str (UTF-8), bytes, a
    list of byte buffers one after the other, or a function that writes into the open binary file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)
        binary = not isinstance(text, str)
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8", "newline": ""})) as f:
            if callable(text):
                text(f)
            else:
                for piece in (text if isinstance(text, list) else [text]):
                    f.write(piece)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating,)):
        return float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def write_json(path, data: dict) -> Path:
    return write_atomic(path, json.dumps(_jsonable(data), indent=2) + "\n")


def write_toml(path, data: dict) -> Path:
    return write_atomic(path, toml_text(data))


def toml_text(data: dict) -> str:
    """A case (or any table) as TOML text: None left out, NumPy values made plain."""
    return tomli_w.dumps(_jsonable(_drop_none(data)))


def _drop_none(x):
    if isinstance(x, dict):
        return {k: _drop_none(v) for k, v in x.items() if v is not None}
    if isinstance(x, list):
        return [_drop_none(v) for v in x]
    return x


def write_csv(path, header: list[str], rows: list[list]) -> Path:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([f"{v:.9g}" if isinstance(v, float) else v for v in r])
    return write_atomic(path, buf.getvalue())


def write_netcdf(ds, path) -> Path:
    """An xarray Dataset as netCDF-4 (h5netcdf), through a temporary file and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="h5netcdf")
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_npz(path, snapshots: list[dict]) -> None:
    """Snapshots as one .npz (keys ``s{i}_{name}``), written atomically.  Not compressed: the
    2D hopper's snapshots (floats: the markers, the velocities) are 4.39 MB stored, 4.07 MB
    deflated, for 6 against 193 ms of CPU (its frames 1.00 against 0.60 MB, 15 against 44 ms);
    they are written at the run's end, beside its figures."""
    import io
    arrays = {}
    for i, snap in enumerate(snapshots):
        for k, v in snap.items():
            arrays[f"s{i}_{k}"] = np.asarray(v)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    write_atomic(path, buf.getvalue())
