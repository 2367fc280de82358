"""Statistics of an ensemble: every number of the members' summaries as mean +- spread.

A particle cloud is chaotic: one run is one sample (the hopper's deposit width
moves by +-0.01 to 0.02 m between seeds and between output schedules).
``dumpflow run --seeds N`` (``sweep.run_ensemble``) runs the case with
``particles.insertion.seed`` = s0, s0 + 1, ..., s0 + N - 1 on Dask, each member
an ordinary run folder ``DIR/seed-S/``, and writes ``DIR/ensemble.json`` with,
for every number of the members' summary.json (nested keys joined by dots,
e.g. ``deposit.span90_m``), the statistics computed here: the mean, the
sample standard deviation (N - 1), min, max and count.
"""
from __future__ import annotations

import math

import numpy as np


# numbers of a summary that describe the run, not its result: not averaged
_SKIP = ("wall_time_s", "compile_time_s", "version", "particle_steps_per_s", "cell_steps_per_s", "wall_time_per_simulated_s")


def flatten(summary: dict, prefix: str = "") -> dict[str, float]:
    """The numeric leaves of a summary, keyed by their dotted path."""
    out: dict[str, float] = {}
    for k, v in summary.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            if k == "phase_us_per_cell_step":
                continue
            out.update(flatten(v, key + "."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and k not in _SKIP and math.isfinite(v):
            out[key] = float(v)
    return out


def statistics(summaries: list[dict]) -> dict[str, dict]:
    """Mean, standard deviation (N - 1), min, max and count of every number the members share."""
    flat = [flatten(s) for s in summaries]
    keys = sorted(set().union(*flat)) if flat else []
    stats = {}
    for k in keys:
        v = np.array([f[k] for f in flat if k in f])
        stats[k] = {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
                    "min": float(v.min()), "max": float(v.max()), "count": int(len(v))}
    return stats


def describe(stats: dict, keys=("deposit.span90_m", "deposit.width_m", "deposit.height_m",
                                "water_volume_rel_error")) -> list[str]:
    """Lines 'key  mean +- std (min..max, N)' for the keys present."""
    lines = []
    for k in keys:
        if k in stats:
            s = stats[k]
            lines.append(f"{k:<26}{s['mean']:.4g} +- {s['std']:.2g}  ({s['min']:.4g}..{s['max']:.4g}, N = {s['count']})")
    return lines
