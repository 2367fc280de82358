"""hopper: the paper's experiment (SPEC §4-5), the default case.

Criteria (issue 4; the only numbers the paper gives, SPEC §5):
* deposit: span90_m (the central 90 % of the beads) 0.32 m +- 15 % (experiment and
  simulation agree on a width of about 0.32 m); width_m (>= 1 d of bed, set by single
  outlying beads) reported.  One run is one sample: the ensemble over seeds and the
  convergence are validation/hopper-ensemble;
* the water pushed out to both sides around 0.32 s: the side gauges
  (x = -0.30 m and A, +0.30 m) rise and peak between 0.25 and 0.6 s;
* the collision and rise at the centre at 0.44-0.56 s: the centre gauge
  climbs during 0.44-0.56 s;
* strong contact forces only within |x| <~ 0.1 m at 0.32-0.36 s;
* water volume kept within 1e-3; no bead lost.
Where the result differs from the paper the report says so with the figures;
no constant is tuned to meet it."""
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common import Report, main_guard, run_case  # noqa: E402

HERE = Path(__file__).resolve().parent


def main() -> int:
    s, ts = run_case("hopper", HERE / "out", sys.argv[1:])
    t = ts["t_s"]
    r = Report("hopper", HERE)
    r.reference = "the paper's experiment and simulation (SPEC §5: deposit width 0.32 m, surface motion, contact forces)"
    r.check("deposit span90 (one seed) vs the paper's 0.32 m, relative error", abs(s["deposit"]["span90_m"] / 0.32 - 1), 0.15)
    r.info("deposit width (>= 1 d, one seed) vs the paper's 0.32 m, relative error",
           abs(s["deposit"]["width_m"] / 0.32 - 1), 0.15)
    for g in ("L30", "A"):
        tmax = s["gauges"][g]["t_of_max_s"]
        rise = s["gauges"][g]["max_level_m"] - 0.17
        r.check(f"gauge {g}: time of the highest level (water pushed out), inside 0.25-0.6 s",
                abs(tmax - 0.425), 0.175, "s")
        r.check(f"gauge {g}: rise of the level", rise, 0.005, "m", kind=">=")
    c = ts["gauge_C_m"]
    climb = float(np.interp(0.56, t, c) - np.interp(0.44, t, c))
    r.check("centre gauge climbs during 0.44-0.56 s (the collision)", climb, 0.0, "m", kind=">=")
    win = (t >= 0.32 - 1e-9) & (t <= 0.36 + 1e-9)
    r.check("strong contact forces: largest |x| at 0.32-0.36 s", float(ts["strong_contact_max_abs_x_m"][win].max()),
            0.1, "m")
    r.check("water volume relative error", abs(s["water_volume_rel_error"]), 1e-3)
    r.check("beads lost", s["n_particles_lost"], 0)
    r.figures.update({"deposit": s["deposit"], "gauges": s["gauges"],
                      "centre_gauge_min_m": float(c.min()), "t_centre_min_s": float(t[np.argmin(c)]),
                      "wall_time_s": round(s["wall_time_s"], 1), "fluid_steps": s["fluid_steps"],
                      "dem_steps": s["dem_steps"], "phase_us_per_cell_step": s["phase_us_per_cell_step"]})
    def draw(ax):
        for g in ("C", "L30", "A"):
            ax.plot(t, ts[f"gauge_{g}_m"], lw=2 if g == "A" else 1, label=g)
        ax.axvspan(0.44, 0.56, color="grey", alpha=0.2, label="paper: collision at the centre")
        ax.axvline(0.32, color="k", ls=":", label="paper: water pushed out")
    r.plot("gauges", draw, "t [s]", "water level [m]", "hopper: gauges (figures of the run in out/figures)")
    cloud_flow(r, HERE / "out" / "snapshots.npz", ts)
    return r.write()


def cloud_flow(r, path, ts, times=(0.32, 0.36, 0.40, 0.44)):
    """The flow in and around the cloud during landing (SPEC §5, Fig. 5: "strong upflow inside
    the falling cloud, fastest at its dense centre"): the water in the lab frame (vertical
    velocity and vectors) and the water relative to the beads (u_f - u_p at every wet bead)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    z = np.load(path)
    keys = {float(z[k]): k.split("_")[0] for k in z.files if k.endswith("_t")}
    fig, axes = plt.subplots(2, len(times), figsize=(3.2 * len(times), 5.2), sharex=True, sharey=True)
    for col, t in enumerate(times):
        tag = keys.get(min(keys, key=lambda x: abs(x - t)))
        xf, yf = z[f"{tag}_x_faces"], z[f"{tag}_y_faces"]
        v = z[f"{tag}_velocity"]
        F = z[f"{tag}_water_fraction"]
        pos, mob = z[f"{tag}_particles"], z[f"{tag}_mobile"]
        up, uf = z[f"{tag}_particle_velocity"], z[f"{tag}_water_velocity_at_particles"]
        i = np.clip(np.searchsorted(xf, pos[:, 0]) - 1, 0, len(xf) - 2)
        j = np.clip(np.searchsorted(yf, pos[:, 1]) - 1, 0, len(yf) - 2)
        inside = (pos[:, 1] >= yf[0]) & (pos[:, 1] <= yf[-1])
        wet = mob & inside & (F[i, j] > 0.5)              # beads in water (not in the air cavity above)
        ax = axes[0, col]
        X, Y = np.meshgrid(xf, yf, indexing="ij")
        vy = np.where(F > 0.5, v[..., 1], np.nan)
        im = ax.pcolormesh(X, Y, vy, cmap="RdBu_r", vmin=-0.4, vmax=0.4, shading="flat")
        xc, yc = 0.5 * (xf[1:] + xf[:-1]), 0.5 * (yf[1:] + yf[:-1])
        XC, YC = np.meshgrid(xc, yc, indexing="ij")
        sl = (slice(None, None, 2), slice(None, None, 2))
        w = F[sl] > 0.5
        ax.quiver(XC[sl][w], YC[sl][w], v[..., 0][sl][w], v[..., 1][sl][w], scale=6, width=0.004)
        ax.scatter(pos[mob, 0], pos[mob, 1], s=1, c="sienna", lw=0)
        ax.set_title(f"t = {float(z[f'{tag}_t']):.2f} s: water, lab frame", fontsize=8)
        ax = axes[1, col]
        rel = uf[wet] - up[wet]
        ax.scatter(pos[mob, 0], pos[mob, 1], s=1, c="0.7", lw=0)
        ax.quiver(pos[wet, 0][::2], pos[wet, 1][::2], rel[::2, 0], rel[::2, 1], rel[::2, 1], cmap="RdBu_r",
                  clim=(-0.4, 0.4), scale=15, width=0.004)
        ax.set_title("water relative to the beads", fontsize=8)
        r.figures[f"t={t:.2f}s: mean vertical water velocity relative to the wet beads [m/s]"] = \
            float(rel[:, 1].mean()) if len(rel) else 0.0
        r.figures[f"t={t:.2f}s: mean vertical water velocity at the wet beads, lab frame [m/s]"] = \
            float(uf[wet, 1].mean()) if wet.any() else 0.0
    for ax in axes.ravel():
        ax.set(xlim=(-0.2, 0.2), ylim=(0.0, 0.3))
        ax.set_aspect("equal")
    for ax in axes[1]:
        ax.set_xlabel("x [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("y [m]")
    fig.colorbar(im, ax=axes, label="vertical water velocity [m/s]", shrink=0.8)
    fig.text(0.5, 0.01, "arrows: top, water velocity (6 m/s per panel width); bottom, u_f - u_p at every other wet "
             "bead (15 m/s per panel width); grey: beads", ha="center", fontsize=8)
    fig.savefig(r.folder / "cloud_flow.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    r.images.append("cloud_flow.png")
    t = ts["t_s"]
    win = (t >= 0.32 - 1e-9) & (t <= 0.44 + 1e-9)
    r.figures["cloud upflow, mean over the cloud's wet cells at 0.32-0.44 s, lab frame [m/s]"] = \
        [float(ts["cloud_upflow_m_s"][win].min()), float(ts["cloud_upflow_m_s"][win].max())]
    r.figures["cloud upflow, fastest cell at 0.32-0.44 s, lab frame [m/s]"] = float(ts["cloud_upflow_max_m_s"][win].max())


if __name__ == "__main__":
    main_guard(main)
