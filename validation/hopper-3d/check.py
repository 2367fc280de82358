"""hopper-3d: the experiment in 3D (6,100 beads, 0.13 m deep tank) beside the
paper's 2D slice (660 beads), same physics and constants (issue 6).

Side by side: deposit width, height and profile; the gauge series; the
cloud's front depth and width against time; the upflow inside the cloud.
Criteria are the paper's (SPEC §5) for both: deposit width 0.32 m +- 15 %,
no bead lost, water volume within 1e-3; the report then states what 3D
changes and whether it moves the results toward the experiment's
description (the experiment's cloud fell slower and spread more than the
paper's 2D simulation; its mound was lower and flatter)."""
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common import Report, main_guard, read_series, run_case  # noqa: E402

HERE = Path(__file__).resolve().parent


def profile(run_dir: Path):
    import csv
    from dumpflow.diagnostics.deposit import deposit_profile
    rows = list(csv.DictReader((run_dir / "particles_final.csv").open()))
    P = np.array([[float(r["x_m"]), float(r["y_m"]), 0.5 * float(r["diameter_m"]), int(r["fixed"])] for r in rows])
    m = P[:, 3] == 0
    return deposit_profile(P[m, 0], P[m, 1], P[m, 2], 0.0, 0.005, (-0.45, 0.45))


def main() -> int:
    runs = {}
    for name, extra in (("2D", ["output.markers=0"]), ("3D", [])):
        case = "hopper" if name == "2D" else "hopper-3d"
        s, ts = run_case(case, HERE / f"out-{name}", extra + sys.argv[1:])
        runs[name] = (s, ts)
    r = Report("hopper-3d", HERE)
    r.reference = "the paper's 2D simulation and its description of the experiment (SPEC §5); SPEC §4 geometry"
    for name, (s, ts) in runs.items():
        r.check(f"[{name}] deposit span90 vs the paper's 0.32 m, relative error", abs(s["deposit"]["span90_m"] / 0.32 - 1), 0.15)
        r.info(f"[{name}] deposit width (>= 1 d) vs the paper's 0.32 m, relative error",
               abs(s["deposit"]["width_m"] / 0.32 - 1), 0.15)
        r.check(f"[{name}] water volume relative error", abs(s["water_volume_rel_error"]), 1e-3)
        r.check(f"[{name}] beads lost", s["n_particles_lost"], 0)
        t = ts["t_s"]
        for k in ("width_m", "span90_m", "height_m"):
            r.figures[f"{name}_deposit_{k}"] = s["deposit"][k]
        r.figures[f"{name}_gauge_A_max_m"] = s["gauges"]["A"]["max_level_m"]
        r.figures[f"{name}_gauge_A_t_of_max_s"] = s["gauges"]["A"]["t_of_max_s"]
        r.figures[f"{name}_cloud_reaches_floor_s"] = float(t[np.argmax(ts["cloud_front_y_m"] < 0.01)])
        r.figures[f"{name}_cloud_width_at_0.3s_m"] = float(np.interp(0.3, t, ts["cloud_width_m"]))
        r.figures[f"{name}_cloud_upflow_max_m_s"] = float(ts["cloud_upflow_max_m_s"].max())
        r.figures[f"{name}_wall_time_s"] = round(s["wall_time_s"], 1)
        r.figures[f"{name}_beads"] = s["n_particles"]
    (s2, t2), (s3, t3) = runs["2D"], runs["3D"]
    w2, w3 = s2["deposit"]["width_m"], s3["deposit"]["width_m"]
    h2, h3 = s2["deposit"]["height_m"], s3["deposit"]["height_m"]
    f2, f3 = r.figures["2D_cloud_reaches_floor_s"], r.figures["3D_cloud_reaches_floor_s"]
    r.note(f"3D vs 2D: deposit width {w3:.3f} vs {w2:.3f} m, height {h3:.3f} vs {h2:.3f} m; the cloud reaches the floor at "
           f"{f3:.2f} vs {f2:.2f} s; cloud width at 0.3 s {r.figures['3D_cloud_width_at_0.3s_m']:.3f} vs "
           f"{r.figures['2D_cloud_width_at_0.3s_m']:.3f} m; strongest upflow in the cloud "
           f"{r.figures['3D_cloud_upflow_max_m_s']:.2f} vs {r.figures['2D_cloud_upflow_max_m_s']:.2f} m/s.")
    slower = f3 > f2
    flatter = h3 < h2
    r.note(f"toward the experiment (which fell slower, spread more, and left a lower, flatter mound than the paper's 2D "
           f"run)? fell {'slower' if slower else 'faster'} in 3D, mound {'lower' if flatter else 'higher'} in 3D, "
           f"deposit {'wider' if w3 > w2 else 'narrower'} in 3D.")

    def draw_profile(ax):
        for name in ("2D", "3D"):
            x, h = profile(HERE / f"out-{name}")
            ax.step(x, h, where="mid", label=name)
        ax.axvspan(-0.16, 0.16, color="grey", alpha=0.15, label="paper: width 0.32 m")
    r.plot("deposit_profiles", draw_profile, "x [m]", "bed thickness [m]", "deposit at 1 s, 2D and 3D")

    def draw_gauges(ax):
        for name, (s, ts) in runs.items():
            ax.plot(ts["t_s"], ts["gauge_A_m"], label=f"{name}, gauge A (x = 0.30 m)")
            ax.plot(ts["t_s"], ts["gauge_C_m"], ls="--", label=f"{name}, centre")
    r.plot("gauges", draw_gauges, "t [s]", "water level [m]", "water level, 2D and 3D")

    def draw_cloud(ax):
        for name, (s, ts) in runs.items():
            ax.plot(ts["t_s"], ts["cloud_front_y_m"], label=f"{name}: front height")
            ax.plot(ts["t_s"], ts["cloud_width_m"], ls="--", label=f"{name}: width (90 % of beads)")
    r.plot("cloud", draw_cloud, "t [s]", "[m]", "the falling cloud")

    def draw_upflow(ax):
        for name, (s, ts) in runs.items():
            ax.plot(ts["t_s"], ts["cloud_upflow_max_m_s"], label=f"{name}: strongest upflow")
            ax.plot(ts["t_s"], ts["cloud_upflow_m_s"], ls="--", label=f"{name}: mean vertical water velocity")
    r.plot("upflow", draw_upflow, "t [s]", "v [m/s]", "water in the cloud's cells")
    return r.write()


if __name__ == "__main__":
    main_guard(main)
