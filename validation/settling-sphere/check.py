"""settling-sphere: one 5 mm glass bead settling in still water (3D, coupled).

Criterion (issue 4): the terminal velocity within 2 % of the drag law's,
0.473 m/s with Schiller-Naumann (analytic_terminal_velocity.csv, w_SN of
glass_5mm).  Notes: that file caps C_D at 0.44 above Re = 1000 and uses water
at 20 C (998.2 kg/m^3, 1.002e-3 Pa s); SPEC §2 caps at 0.43 and the case uses
1000 kg/m^3, 1.0e-3 Pa s: +1.2 % on the velocity from the cap alone.  The
other laws of the file (Brown & Lawler 0.498, Ferguson & Church 0.484 m/s)
set the 5 % physics floor."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from common import Report, main_guard, read_table, run_case  # noqa: E402

HERE = Path(__file__).resolve().parent


def main() -> int:
    row = next(r for r in read_table(HERE / "analytic_terminal_velocity.csv") if r["case"] == "glass_5mm")
    ref = float(row["w_SN_m_s"])
    s, ts = run_case("settling-sphere", HERE / "out", sys.argv[1:])
    r = Report("settling-sphere", HERE)
    r.reference = "Schiller-Naumann terminal velocity (analytic_terminal_velocity.csv), Brown & Lawler, Ferguson & Church beside it"
    r.check("terminal velocity vs Schiller-Naumann, relative error", abs(s["terminal_velocity_m_s"] / ref - 1), 0.02)
    r.check("speed spread over the last tenth of the run", s["terminal_velocity_spread_rel"], 0.01)
    r.check("water volume relative error", abs(s["water_volume_rel_error"]), 1e-6)
    r.figures.update({"terminal_velocity_m_s": s["terminal_velocity_m_s"], "reference_m_s": ref,
                      "brown_lawler_m_s": float(row["w_BL_m_s"]), "ferguson_church_m_s": float(row["w_FC_m_s"]),
                      "void_fraction_min": s["void_fraction_min"], "fluid_max_speed_m_s": s["fluid_max_speed_m_s"],
                      "wall_time_s": round(s["wall_time_s"], 2)})
    def draw(ax):
        ax.plot(ts["t_s"], ts["max_speed_m_s"], label="dumpflow")
        ax.axhline(ref, color="k", ls="--", label=f"Schiller-Naumann {ref} m/s")
        ax.axhline(float(row["w_BL_m_s"]), color="grey", ls=":", label="Brown & Lawler")
    r.plot("velocity", draw, "t [s]", "settling speed [m/s]", "one 5 mm glass bead in water")
    return r.write()


if __name__ == "__main__":
    main_guard(main)
