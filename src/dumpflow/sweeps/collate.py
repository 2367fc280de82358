"""A sweep's results as one table: every member's summary numbers with its parameters.

* ``members.csv``: member, folder, each varied value, seed, status, wall time, message.
* ``results.csv`` / ``results.nc``: every number of the members' summary.json (nested keys
  joined by dots, as ``ensemble.flatten``), one row per member; in the netCDF file (written
  through xarray) the varied keys are dimensions where the sweep is a product (``combine =
  "zip"``: one dimension ``member`` with the values as coordinates) and ``seed`` is one more.
  A member that did not finish is NaN there and named in members.csv.
* ``statistics.csv`` / ``statistics.nc`` (with seeds): mean, standard deviation (N - 1), min,
  max and count over the seeds, for every number at every combination.
* ``figures/<number>-vs-<key>.png``: chosen numbers against each varied key, the mean with
  the seeds' standard deviation as error bars, one line per value of the other keys.
"""
from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..ensemble import flatten
from ..output.files import write_csv, write_netcdf
from ..output.history import units_of
from .plan import Plan, _word

STATISTICS = ("mean", "std", "min", "max", "count")
# the numbers drawn when --plot does not say: the first two a member's summary has
DEFAULT_PLOTS = ("deposit.span90_m", "deposit.width_m", "deposit.height_m", "bed_height_m", "solid_fraction",
                 "terminal_velocity_m_s", "water_volume_rel_error")


def write_members(outcome) -> Path:
    plan = outcome.plan
    keys = list(plan.vary)
    rows = []
    for m in plan.members:
        r = outcome.records.get(m.name)
        status = r["status"] if r else "not run"
        wall = r.get("wall_time_s") if r else None
        rows.append([m.name, m.name, *[_cell(m.values[k]) for k in keys], "" if m.seed is None else m.seed, status,
                     "" if wall is None else float(wall), (r or {}).get("message", "").replace("\n", " ")])
    return write_csv(outcome.out / "members.csv", ["member", "folder", *keys, "seed", "status", "wall_time_s",
                                                    "message"], rows)


def numbers(outcome) -> dict[str, dict[str, float]]:
    """member name -> its summary's numbers (finished members only)."""
    return {name: flatten(r["summary"]) for name, r in outcome.records.items()
            if r["status"] == "completed" and r.get("summary")}


def dataset(outcome):
    """The results as an xarray Dataset (see the module's docstring for its dimensions)."""
    import xarray as xr
    plan = outcome.plan
    nums = numbers(outcome)
    names = sorted(set().union(*nums.values())) if nums else []
    short = plan.dims
    keys = list(plan.vary)
    product = plan.combine == "product" or not keys
    if product:
        dims = [short[k] for k in keys]
        coords = {short[k]: _coord(plan.vary[k]) for k in keys}
    else:
        dims = ["member"]
        coords = {"member": np.arange(len(plan.vary[keys[0]]))}
        for k in keys:
            coords[short[k]] = ("member", _coord(plan.vary[k]))
    if plan.seeds is not None:
        dims.append("seed")
        coords["seed"] = np.array(plan.seeds)
    shape = [len(coords[d]) if not isinstance(coords[d], tuple) else len(coords[d][1]) for d in dims]
    data = {n: np.full(shape, np.nan) for n in names}
    status = np.full(shape, "not run", dtype=object)
    for m in plan.members:
        idx = _index(plan, m, keys)
        r = outcome.records.get(m.name)
        if r:
            status[idx] = r["status"]
        for n, v in nums.get(m.name, {}).items():
            data[n][idx] = v
    ds = xr.Dataset({n: (dims, a, {"units": units_of(n), "long_name": n.replace(".", ": ").replace("_", " ")})
                     for n, a in data.items()}, coords=coords)
    ds["status"] = (dims, status.astype(str), {"long_name": "how the member's run ended"})
    for k in keys:
        ds[short[k]].attrs.update({"long_name": f"case key {k}", "case_key": k})
    if plan.seeds is not None:
        ds["seed"].attrs["long_name"] = "particles.insertion.seed"
    ds.attrs.update({"title": f"dumpflow sweep of {plan.case}", "combine": plan.combine,
                     "fingerprint": plan.fingerprint(), "shared_overrides": "; ".join(plan.fixed)})
    return ds


def statistics(ds):
    """Mean, std (N - 1), min, max and count over ``seed`` (None without seeds)."""
    import xarray as xr
    if "seed" not in ds.dims:
        return None
    num = ds.drop_vars("status")
    parts = [num.mean("seed"), num.std("seed", ddof=1), num.min("seed"), num.max("seed"), num.count("seed")]
    st = xr.concat(parts, dim=xr.Variable("statistic", list(STATISTICS)), coords="minimal")
    for n in num.data_vars:
        st[n].attrs = dict(num[n].attrs)
    st.attrs = dict(ds.attrs)
    return st


def write_tables(outcome):
    """members.csv, results.csv/.nc, statistics.csv/.nc; returns the results Dataset."""
    write_members(outcome)
    ds = dataset(outcome)
    plan, out = outcome.plan, outcome.out
    nums = numbers(outcome)
    names = [n for n in ds.data_vars if n != "status"]
    keys = list(plan.vary)
    rows = []
    for m in plan.members:
        r = outcome.records.get(m.name)
        vals = nums.get(m.name, {})
        rows.append([m.name, *[_cell(m.values[k]) for k in keys], "" if m.seed is None else m.seed,
                     r["status"] if r else "not run", *[vals.get(n, "") for n in names]])
    write_csv(out / "results.csv", ["member", *keys, "seed", "status", *names], rows)
    write_netcdf(ds, out / "results.nc")
    st = statistics(ds)
    if st is not None:
        write_netcdf(st, out / "statistics.nc")
        frame = st.to_dataframe().reset_index()
        cols = [c for c in frame.columns if c not in names] + names
        write_csv(out / "statistics.csv", cols, [[_cell(v) for v in row] for row in frame[cols].itertuples(index=False)])
    return ds


def plot(outcome, ds, which: list[str] | None = None) -> list[Path]:
    """figures/<number>-vs-<key>.png for each chosen number and each numeric varied key."""
    plan = outcome.plan
    if not plan.vary:
        return []
    names = [n for n in ds.data_vars if n != "status"]
    chosen = which or [n for n in DEFAULT_PLOTS if n in names][:2]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from ..plotting.figures import _save
    short = plan.dims
    written = []
    fig_dir = outcome.out / "figures"
    fig_dir.mkdir(exist_ok=True)
    for n in chosen:
        for k in plan.vary:
            d = short[k]
            x = np.asarray(ds[d].values)
            if not np.issubdtype(x.dtype, np.number):
                continue
            fig, ax = plt.subplots(figsize=(6.0, 4.0))
            for label, sub in _lines(ds[n], d, plan):
                arr = sub.values.reshape(len(x), -1) if sub.ndim else sub.values.reshape(1, 1)
                with warnings.catch_warnings():          # a value no member finished: NaN, drawn as a gap
                    warnings.simplefilter("ignore", RuntimeWarning)
                    mean = np.nanmean(arr, axis=1)
                    std = np.nanstd(arr, axis=1, ddof=1) if arr.shape[1] > 1 else np.zeros(len(x))
                order = np.argsort(x)
                ax.errorbar(x[order], mean[order], yerr=np.nan_to_num(std[order]), marker="o", capsize=3,
                            label=label)
            unit = units_of(n)
            ax.set_xlabel(f"{k} (case key)")
            ax.set_ylabel(f"{n} [{unit}]" if unit != "1" else n)
            seeds = f"mean and standard deviation over {len(plan.seeds)} seeds" if plan.seeds else "one run each"
            ax.set_title(f"{plan.case}: {n} against {short[k]} ({seeds})", fontsize=9)
            if ax.get_legend_handles_labels()[1] and any(ax.get_legend_handles_labels()[1]):
                ax.legend(fontsize=8)
            ax.grid(alpha=0.3)
            fig.tight_layout()
            path = fig_dir / f"{n}-vs-{d}.png"
            _save(fig, path)
            plt.close(fig)
            written.append(path)
    return written


def _lines(da, d, plan):
    """(label, array over d [x seed]) for each value of the other varied keys."""
    others = [x for x in da.dims if x not in (d, "seed")]
    if plan.combine == "zip" and "member" in da.dims:
        da = da.swap_dims({"member": d})
        others = [x for x in da.dims if x not in (d, "seed")]
    if not others:
        yield "", da.transpose(d, ...)
        return
    stacked = da.stack(_other=others)
    for i in range(stacked.sizes["_other"]):
        sub = stacked.isel(_other=i)
        label = ", ".join(f"{o} = {sub[o].values.item()}" for o in others)
        yield label, sub.transpose(d, ...)


def _coord(values: list):
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.array(values)
    return np.array([_word(v) if isinstance(v, (list, dict)) else str(v) for v in values])


def _cell(v):
    return _word(v) if isinstance(v, (list, dict)) else v


def _index(plan: Plan, m, keys):
    if plan.combine == "product" or not keys:
        idx = [plan.vary[k].index(m.values[k]) for k in keys]
    else:
        idx = [next(i for i in range(len(plan.vary[keys[0]]))
                    if all(plan.vary[k][i] == m.values[k] for k in keys))]
    if plan.seeds is not None:
        idx.append(plan.seeds.index(m.seed))
    return tuple(idx)
