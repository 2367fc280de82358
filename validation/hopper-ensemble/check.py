"""hopper-ensemble: the default 2D hopper as ensembles over seeds, its convergence in
the fluid step and the cell size, and its sensitivity to the modelling choices.

Each variant runs N = 5 insertion seeds (``dumpflow.ensemble``) and reports the
mean +- standard deviation of the deposit's ``span90_m`` (central 90 % of the
beads), ``width_m`` (>= 1 d of bed) and ``height_m``.

Criteria (issue 11):
* ``span90_m`` within 15 % of the paper's 0.32 m (the deposit width "about 0.32 m"
  in experiment and simulation, SPEC §5);
* convergence: halving the step limits (fluid.cfl 0.45, coupling.bead_courant 0.25,
  coupling.max_void_change 0.025) and 0.75 cm cells each move the ensemble means of
  ``span90_m`` and ``width_m`` by less than one standard deviation (the larger of
  the two ensembles' spreads).
Reported (not counted): ``width_m`` against 0.32 m; the sensitivity to the initial
turbulence (near-laminar start, k_fraction = 0), the paper's drag (Ergun / Wen-Yu,
model A and as printed), the Kawaguchi 2D void fraction and the old one-bead-deep
slab (2.8x the load).
"""
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from common import Report, main_guard  # noqa: E402

PAPER_WIDTH = 0.32
QUIET = ["output.markers=0", "output.figures=false", "output.paraview_interval=0", "output.animation_interval=0",
         "output.checkpoint_interval=0"]
VARIANTS = {
    "default": [],
    "half step": ["fluid.cfl=0.45", "coupling.bead_courant=0.25", "coupling.max_void_change=0.025"],
    # 0.75 cm is 1.5 d to round-off: the cell-size guard is eased by 1 % to admit it
    "cells 0.75 cm": ["fluid.grid.cell_size=0.0075", "coupling.min_cell_diameters=1.485"],
    "near-laminar start": ["fluid.turbulence.k_fraction=0.0"],
    "paper's drag, model A": ["coupling.drag={type='ergun-wen-yu'}"],
    "paper's drag as printed": ["coupling.drag={type='ergun-wen-yu', form='as-printed'}"],
    "kawaguchi": ["coupling.void_fraction_2d='kawaguchi'"],
    "one-bead slab (2.8x load)": ["coupling.represents={count=660, depth=0.005}"],
}
KEYS = ("deposit.span90_m", "deposit.width_m", "deposit.height_m")


def main(seeds: int = 5) -> int:
    from dumpflow.sweeps import run_ensemble
    work = HERE / "runs"
    r = Report("hopper-ensemble", HERE)
    r.reference = "Harada et al. (the study): deposit width about 0.32 m (SPEC §5); ensembles over seeds"
    stats = {}
    for name, ov in VARIANTS.items():
        folder = work / "".join(c if c.isalnum() else "-" for c in name)
        done = folder / "ensemble.json"
        res = json.loads(done.read_text()) if done.exists() else None
        if res is None or res["n_members"] != seeds:          # a finished ensemble is not run again
            res = run_ensemble("hopper", QUIET + ov, seeds, folder, force=True)
        stats[name] = {k: res["statistics"][k] for k in KEYS}
        line = ", ".join(f"{k.split('.')[1]} {stats[name][k]['mean']:.4f} +- {stats[name][k]['std']:.4f} m" for k in KEYS)
        r.note(f"{name} ({' '.join(ov) or 'the case as shipped'}; N = {seeds}): {line}")
        for k in KEYS:
            r.figures[f"{name}: {k} mean, std [m]"] = [stats[name][k]["mean"], stats[name][k]["std"]]
    d = stats["default"]
    r.check("span90_m (ensemble mean) vs the paper's 0.32 m, relative error",
            abs(d["deposit.span90_m"]["mean"] / PAPER_WIDTH - 1), 0.15)
    r.info("width_m (ensemble mean) vs the paper's 0.32 m, relative error",
           abs(d["deposit.width_m"]["mean"] / PAPER_WIDTH - 1), 0.15)
    for var in ("half step", "cells 0.75 cm"):
        for k in ("deposit.span90_m", "deposit.width_m"):
            a, b = d[k], stats[var][k]
            sd = max(a["std"], b["std"])
            r.check(f"convergence, {var}: |change of the mean {k.split('.')[1]}| / std", abs(b["mean"] - a["mean"]) / sd, 1.0)
    for var in ("near-laminar start", "paper's drag, model A", "paper's drag as printed", "kawaguchi",
                "one-bead slab (2.8x load)"):
        k = "deposit.span90_m"
        r.figures[f"sensitivity {var}: change of mean span90 [m]"] = stats[var][k]["mean"] - d[k]["mean"]
    (HERE / "ensembles.json").write_text(json.dumps(stats, indent=1) + "\n")

    def draw(ax):
        names = list(stats)
        y = np.arange(len(names))
        for k, c, off in (("deposit.span90_m", "C0", -0.15), ("deposit.width_m", "C1", 0.15)):
            ax.errorbar([stats[n][k]["mean"] for n in names], y + off, xerr=[stats[n][k]["std"] for n in names],
                        fmt="o", color=c, capsize=3, label=k.split(".")[1] + f" (mean +- std, N = {seeds})")
        ax.axvline(PAPER_WIDTH, color="k", ls="--", label="the study: 0.32 m")
        ax.set_yticks(y, names)
        ax.invert_yaxis()
    r.plot("deposit_ensembles", draw, "deposit extent [m]", "", "2D hopper: deposit over seeds, per variant")
    r.plot("deposit_profiles", lambda ax: draw_profiles(ax, work / "default"), "x [m]", "bed thickness [m]",
           "2D hopper, default: what sets width_m and span90_m")
    return r.write()


def draw_profiles(ax, folder):
    """Each member's deposit profile, the 1 d threshold that sets width_m, and the central 90 %
    of the beads (span90_m): the width is set by single beads at the mound's feet."""
    import csv
    from dumpflow.diagnostics.deposit import deposit_profile
    for k, member in enumerate(sorted(folder.glob("seed-*"))):
        rows = list(csv.DictReader((member / "particles_final.csv").open()))
        P = np.array([[float(q["x_m"]), float(q["y_m"]), 0.5 * float(q["diameter_m"]), int(q["fixed"])] for q in rows])
        m = (P[:, 3] == 0) & (P[:, 1] < 0.3)
        x, h = deposit_profile(P[m, 0], P[m, 1], P[m, 2], 0.0, 0.005, (-0.45, 0.45))
        ax.step(x, h, where="mid", lw=0.8, color=f"C{k}", label=f"{member.name}" if k < 5 else None)
        lo, hi = np.percentile(P[m, 0], [5, 95])
        ax.plot([lo, hi], [-0.002 - 0.0015 * k] * 2, color=f"C{k}", lw=2)
    ax.axhline(0.005, color="k", ls="--", lw=0.8, label="1 d: width_m is where the bed is thicker")
    ax.axvspan(-0.16, 0.16, color="grey", alpha=0.15, label="the study's deposit width, 0.32 m")
    ax.text(-0.44, -0.012, "bars: central 90 % of the beads (span90_m)", fontsize=7)
    ax.set_xlim(-0.35, 0.35)


if __name__ == "__main__":
    main_guard(main)
