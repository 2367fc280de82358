"""The time history as one netCDF-4/HDF5 file (``history.h5``), beside timeseries.csv.

Written as netCDF-4 with h5netcdf (xarray's own netCDF engine, without importing xarray and
pandas: 0.5 s less per run), so that ``xarray.open_dataset("history.h5")`` gives it back as it
was written: one variable per column of timeseries.csv over the coordinate
``time`` [s] (the simulated time since the release, t = 0 when the gate opens), CF
attributes (``units`` in UDUNITS spelling, a ``long_name`` that says what the column is,
given by the probe that measures it), the gauges' and point probes' positions as scalar
variables, and the run's summary and resolved case as attributes (JSON / TOML text).
The time's units are ``s``, a duration: CF's ``seconds since <date>`` needs a calendar
date, and a simulation has none (xarray would fail to decode "seconds since the release").
Written to a temporary name and renamed, like every output.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np


# column-name suffix -> UDUNITS unit (longest suffix first)
_UNITS = [("_m3_s", "m3 s-1"), ("_m_s", "m s-1"), ("_m3", "m3"), ("_J", "J"), ("_N", "N"), ("_Pa", "Pa"),
          ("_s", "s"), ("_m", "m"), ("_deg", "degree"), ("_rel", "1")]


def units_of(name: str) -> str:
    for suf, unit in _UNITS:
        if name.endswith(suf):
            return unit
    return "1"


def write_history(path, header, rows, summary: dict, case_toml: str, long_names=None, positions=None) -> Path:
    """``long_names``: {column: text}; ``positions``: {variable: (value, units, long name)}."""
    import os
    import tempfile

    import h5netcdf
    from .files import _UMASK
    long_names, positions = long_names or {}, positions or {}
    data = np.asarray(rows, float).reshape(-1, len(header))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with h5netcdf.File(tmp, "w") as f:
            f.attrs.update({"Conventions": "CF-1.8", "title": f"dumpflow run: {summary.get('case', '')}",
                            "source": f"dumpflow {summary.get('version', '')}",
                            "summary_json": json.dumps(summary, default=float), "case_toml": case_toml})
            f.dimensions["time"] = len(data)
            t = f.create_variable("time", ("time",), float, data=data[:, 0])
            t.attrs.update({"units": "s", "standard_name": "time", "axis": "T",
                            "long_name": "simulated time since the release"})
            for j, name in enumerate(header[1:], start=1):
                v = f.create_variable(name, ("time",), float, data=data[:, j])
                v.attrs.update({"units": units_of(name), "long_name": long_names.get(name, name.replace("_", " "))})
            for name, (value, units, long) in positions.items():
                v = f.create_variable(name, (), float, data=np.float64(value))
                v.attrs.update({"units": units, "long_name": long})
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_history_table(path, header) -> np.ndarray:
    """The columns ``header`` of timeseries.csv (its ``t_s`` is the coordinate ``time``) as
    ``write_history`` wrote them, doubles, one row per output time.  Raises OSError or KeyError
    for a file that is not such a history."""
    import h5netcdf
    with h5netcdf.File(path, "r") as f:
        return np.column_stack([f.variables["time" if c == "t_s" else c][:] for c in header])


RESULT_KEYS = ["sim_time_s", "wall_time_s", "dem_steps", "particle_steps_per_s", "n_particles_lost",
               "kinetic_energy_J", "bed_height_m", "solid_fraction", "deposit", "fluid_steps", "cell_steps_per_s",
               "water_volume_rel_error", "fluid_max_speed_m_s", "gauges", "points", "sloshing", "cloud", "mound",
               "terminal_velocity_m_s"]


def result_rows(summary: dict, keys=RESULT_KEYS) -> list[tuple[str, str]]:
    """A run's main numbers as (name, value with its unit), rounded, nested ones flattened
    (``deposit span90``): what the end of a run prints and the report shows."""
    rows = []

    def add(key, v):
        if isinstance(v, dict):
            for k, x in v.items():
                add(f"{key}.{k}", x)
        elif isinstance(v, bool) or v is None or isinstance(v, str):
            return
        elif isinstance(v, (int, float)):
            unit = "1/s" if key.endswith("_per_s") else units_of(key)
            name = key
            for suf in ("_per_s", "_m_s", "_m3", "_rel", "_J", "_Pa", "_s", "_m"):
                if name.endswith(suf):
                    name = name[: -len(suf)]
                    break
            text = f"{v:d}" if isinstance(v, int) else f"{v:.4g}"
            rows.append((name.replace("_", " ").replace(".", " "), text + ("" if unit == "1" else f" {unit}")))
    for k in keys:
        if k in summary:
            add(k, summary[k])
    return rows
