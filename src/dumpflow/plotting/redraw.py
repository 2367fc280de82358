"""``dumpflow plot DIR``: the figures again, from what a run wrote."""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import DumpflowError


def load_snapshots(path: Path) -> list[dict]:
    if not path.exists():
        return []
    snaps: dict[int, dict] = {}
    try:
        with np.load(path, allow_pickle=False) as data:
            for key in data.files:
                i, name = key[1:].split("_", 1)
                v = data[key]
                snaps.setdefault(int(i), {})[name] = float(v) if v.ndim == 0 else v
    except Exception as e:                      # truncated, damaged, not ours
        raise DumpflowError(f"plot: '{path}' cannot be read ({type(e).__name__}: {e}); it is damaged or not a "
                            f"dumpflow file") from None
    return [snaps[i] for i in sorted(snaps)]


def _read_rows(path: Path):
    """(header, rows) of timeseries.csv, with the line of a row that is not numbers named."""
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            raise DumpflowError(f"plot: '{path}' is empty")
        rows = []
        for line, r in enumerate(reader, start=2):
            if not r:
                continue
            try:
                rows.append([float(v) for v in r])
            except ValueError:
                raise DumpflowError(f"plot: '{path}' line {line} is not a row of numbers: {','.join(r)[:80]!r}") from None
            if len(r) != len(header):
                raise DumpflowError(f"plot: '{path}' line {line} has {len(r)} values for {len(header)} columns")
    return header, rows


def _full_precision(history: Path, header, rows):
    """(header, rows) of the table with its values as the run held them, from ``history.h5`` (the
    same columns as doubles) where that file is the table's to its 9 digits, else as read: the
    gauges drawn from the 9 digits moved by a pixel's antialiasing from the run's own figure."""
    if not history.exists() or not rows:
        return header, rows
    from ..output.history import read_history_table
    try:
        data = read_history_table(history, header)
    except Exception:                           # damaged, older, another layout: the table as read
        return header, rows
    if data.shape != (len(rows), len(header)) or not np.allclose(data, rows, rtol=1e-8, atol=0, equal_nan=True):
        return header, rows                     # not this table (a run whose history was not rewritten)
    return header, data.tolist()


def redraw(folder: Path, load_case) -> list[Path]:
    """Every figure of the run in ``folder`` again; ``load_case(path)`` reads its case.toml."""
    from .figures import write_figures
    folder = Path(folder)
    if not folder.is_dir():
        raise DumpflowError(f"plot: '{folder}' is not a folder")
    if not (folder / "case.toml").exists() or not (folder / "timeseries.csv").exists():
        raise DumpflowError(f"plot: '{folder}' is not a dumpflow run (no case.toml and timeseries.csv)")
    case = load_case(str(folder / "case.toml"))
    header, rows = _full_precision(folder / "history.h5", *_read_rows(folder / "timeseries.csv"))
    particles = load_final_particles(folder / "particles_final.csv")
    return write_figures(folder / "figures", case, header, rows, load_snapshots(folder / "snapshots.npz"), particles,
                         load_snapshots(folder / "frames.npz"), _deposit_top(folder))


def load_final_particles(path: Path) -> dict | None:
    """The particles at the end (``particles_final.csv``) as the figures take them: positions,
    radii, mobile, lost, density; None without the file or a particle."""
    if not path.exists():
        return None
    with path.open() as f:
        rr = list(csv.DictReader(f))
    if not rr:
        return None
    return {"pos": np.array([[float(r["x_m"]), float(r["y_m"]), float(r["z_m"])] for r in rr]),
            "radius": np.array([0.5 * float(r["diameter_m"]) for r in rr]),
            "mobile": np.array([r["fixed"] == "0" for r in rr]),
            "lost": np.array([r["lost"] == "1" for r in rr]),
            "density": np.array([float(r["density_kg_m3"]) for r in rr])}


def _deposit_top(folder: Path):
    """The deposit's bound the run used (summary.json): the particles above it are not deposit;
    -inf where no bead had reached it and the summary does not name it (a run before 2026-12-21:
    the figure then says no deposit without its bound); None when the summary does not say."""
    import json
    try:
        dep = json.loads((folder / "summary.json").read_text()).get("deposit") or {}
    except (OSError, ValueError):
        return None
    if "max_y_m" in dep:
        return dep["max_y_m"]
    return float("-inf") if dep.get("n_particles") == 0 else None
