"""DEM settling benchmark beside LIGGGHTS, in the same job.

    python benchmarks/bench_settle.py [--cases settle-slab settle-box] [--end 1.0] [--no-peer]

For each case: dumpflow's particle-steps per second (stepping only, compile
excluded and reported apart), peak memory, and the settled bed (h99,
solid fraction); then LIGGGHTS 3.8 (Debian ``liggghts``) on the same case via
``../shared/peers/run_liggghts.sh`` with ``limitForce on`` (contacts that
never pull, as SPEC §1 and dumpflow) and, for reference, ``off`` (the
peers' README figures).  It prints figures and ratios; it asserts nothing.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from dumpflow._bytecode import compile_package

HERE = Path(__file__).resolve().parent
PEERS = HERE.parent.parent / "shared" / "peers"
DEPTH = {"settle-slab": 0.0055, "settle-box": 0.13}
COUNT = {"settle-slab": 660, "settle-box": 6100}


def peak_rss_mb(cmd, env=None):
    """Run cmd under /usr/bin/time -v; return (returncode, stdout+stderr, peak RSS [MB])."""
    with tempfile.NamedTemporaryFile(suffix=".time") as tf:
        timer = ["/usr/bin/time", "-v", "-o", tf.name] if Path("/usr/bin/time").exists() else []
        r = subprocess.run(timer + cmd, capture_output=True, text=True, env=env)
        rss = None
        if timer:
            m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", Path(tf.name).read_text())
            rss = int(m.group(1)) / 1024 if m else None
    return r.returncode, r.stdout + r.stderr, rss


def run_dumpflow(case, end, out, extra=()):
    cmd = [sys.executable, "-m", "dumpflow", "run", case, "--out", str(out), "--no-progress", "--force",
           "--set", f"time.end={end}", "--set", f"time.output_interval={end / 10}"]
    cmd += [a for kv in extra for a in ("--set", kv)]
    code, log, rss = peak_rss_mb(cmd)
    if code != 0:
        raise SystemExit(f"dumpflow failed on {case}:\n{log}")
    s = json.loads((out / "summary.json").read_text())
    return {"rate": s["particle_steps_per_s"], "h99": s["bed_height_m"], "phi": s["solid_fraction"],
            "rss_mb": rss, "compile_s": s["compile_time_s"], "wall_s": s["wall_time_s"], "dt": s["dem_dt_s"]}


def run_liggghts(case, end, limit_force, outdir):
    if shutil.which("liggghts") is None or not (PEERS / "run_liggghts.sh").exists():
        return None
    env = dict(os.environ, PEERS_OUT=str(outdir))
    name = f"{case}-{limit_force}"
    r = subprocess.run(["bash", str(PEERS / "run_liggghts.sh"), name, str(COUNT[case]), str(DEPTH[case]),
                        "1e-5", str(end), limit_force], capture_output=True, text=True, env=env)
    line = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else ""
    got = dict(re.findall(r"(\w+)=([^\s|]+)", line))
    if "particle_steps_per_s" not in got:
        print(f"  LIGGGHTS failed on {case}: {r.stderr[-500:]}", file=sys.stderr)
        return None
    return {"rate": float(got["particle_steps_per_s"]), "h99": float(got["h99"].rstrip("m")),
            "phi": float(got["phi_band"]), "rss_mb": int(got["maxRSS_kB"]) / 1024}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", nargs="+", default=["settle-slab", "settle-box"])
    ap.add_argument("--end", type=float, default=1.0, help="simulated time [s] (the peers ran 1.0)")
    ap.add_argument("--no-peer", action="store_true")
    args = ap.parse_args()
    compile_package()           # dumpflow as a user's install runs it (dumpflow._bytecode)
    work = Path(tempfile.mkdtemp(prefix="dumpflow-bench-"))
    print(f"# DEM settling benchmark, {os.cpu_count()} cores, dt = 1e-5 s, {args.end} s simulated")
    print(f"{'case':<12}{'code':<22}{'particle-steps/s':>17}{'ratio':>7}{'peak MB':>9}{'h99 [m]':>9}"
          f"{'phi':>7}{'dh [mm]':>9}{'dphi':>8}")
    for case in args.cases:
        ours = run_dumpflow(case, args.end, work / case)
        rows = [("dumpflow (2 threads)", ours)]
        if not args.no_peer:
            for lf in ("on", "off"):
                res = run_liggghts(case, args.end, lf, work / "peers")
                if res:
                    rows.append((f"LIGGGHTS limitForce {lf}", res))
        ref = rows[1][1] if len(rows) > 1 else None
        for label, r in rows:
            ratio = ours["rate"] / r["rate"] if r is not ours else 1.0
            dh = (ours["h99"] - r["h99"]) * 1e3 if r is not ours else 0.0
            dphi = ours["phi"] - r["phi"] if r is not ours else 0.0
            print(f"{case:<12}{label:<22}{r['rate']:>17.3e}{ratio:>7.2f}{r['rss_mb'] or float('nan'):>9.0f}"
                  f"{r['h99']:>9.4f}{r['phi']:>7.3f}{dh:>9.2f}{dphi:>8.3f}")
        print(f"{case:<12}dumpflow first-call compile/cache-load {ours['compile_s']:.2f} s, wall {ours['wall_s']:.1f} s")
        if ref is None and not args.no_peer:
            print(f"{case:<12}(LIGGGHTS not installed: apt-get install -y liggghts)")
    print("ratio = dumpflow rate / that code's rate; dh, dphi = dumpflow minus that code")


if __name__ == "__main__":
    main()
