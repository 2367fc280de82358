"""The time history as one HDF5 file (``history.h5``), beside timeseries.csv.

Written with h5py: one 1-D dataset per column of timeseries.csv over the
dimension ``time``, with CF-style attributes (``units`` in UDUNITS spelling,
``long_name``), the time coordinate marked as such, and the run's summary
and resolved case as file attributes (JSON / TOML text), so that the file is
self-describing; netCDF-4 readers open it as HDF5.  Written to a temporary
name and renamed, like every output.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .files import _UMASK

# column-name suffix -> UDUNITS unit (longest suffix first)
_UNITS = [("_m3_s", "m3 s-1"), ("_m_s", "m s-1"), ("_m3", "m3"), ("_J", "J"), ("_N", "N"), ("_Pa", "Pa"),
          ("_s", "s"), ("_m", "m"), ("_rel", "1")]


def units_of(name: str) -> str:
    for suf, unit in _UNITS:
        if name.endswith(suf):
            return unit
    return "1"


def write_history(path, header, rows, summary: dict, case_toml: str) -> Path:
    import h5py
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.fchmod(fd, 0o666 & ~_UMASK)                 # as the user's umask says, not mkstemp's 0600
    os.close(fd)
    data = np.asarray(rows, float).reshape(-1, len(header))
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["Conventions"] = "CF-1.8"
            f.attrs["title"] = f"dumpflow run: {summary.get('case', '')}"
            f.attrs["source"] = f"dumpflow {summary.get('version', '')}"
            f.attrs["summary_json"] = json.dumps(summary, default=float)
            f.attrs["case_toml"] = case_toml
            t = f.create_dataset("time", data=data[:, 0])
            t.attrs.update({"units": "s", "long_name": "simulated time since release", "axis": "T",
                            "standard_name": "time"})
            t.make_scale("time")
            for j, name in enumerate(header[1:], start=1):
                ds = f.create_dataset(name, data=data[:, j])
                ds.attrs.update({"units": units_of(name), "long_name": name.replace("_", " ")})
                ds.dims[0].attach_scale(t)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path
