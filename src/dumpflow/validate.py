"""``dumpflow validate``: every validation check, one report.

The checks live beside their reference data in the source tree's
``validation/<case>/check.py`` (each writes report.json); this runs them in
turn (each in its own process, so one failing check does not stop the
others) and writes ``REPORT.md`` and ``report.json`` with, per case, the
criteria (quantity, measured value, tolerance, pass/fail), plus the git
revision, the date and the machine.
"""
from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

from .errors import DumpflowError
from .output.files import write_atomic, write_json


def validation_root(checks: Path | None = None) -> Path:
    """The checks shipped beside this dumpflow's source (``validation/`` of its checkout), or the
    folder given explicitly; never the current folder's by chance (whoever wrote it)."""
    base = Path(checks) if checks is not None else Path(__file__).resolve().parents[2] / "validation"
    if (base / "common.py").exists():
        return base
    if checks is not None:
        raise DumpflowError(f"validate --checks {checks}: no validation checks there (no common.py)")
    raise DumpflowError("no validation checks found: they live in the validation/ folder of dumpflow's source "
                        "checkout; install it from a clone (pip install -e .) or give --checks DIR")


def run_validation(report_dir: Path | None = None, cases: list[str] | None = None, checks: Path | None = None) -> int:
    root = validation_root(checks)
    found = sorted(p.parent.name for p in root.glob("*/check.py"))
    if cases:
        unknown = sorted(set(cases) - set(found))
        if unknown:
            raise DumpflowError(f"validate: unknown case(s) {unknown}; the checks are {found}")
        found = [c for c in found if c in cases]
    results = []
    for name in found:
        t0 = time.perf_counter()
        print(f"[dumpflow] validate {name} ...", file=sys.stderr, flush=True)
        r = subprocess.run([sys.executable, str(root / name / "check.py")], capture_output=True, text=True,
                           cwd=root.parent, env=dict(os.environ, PYTHONUNBUFFERED="1"))
        rep_path = root / name / "report.json"
        rep = json.loads(rep_path.read_text()) if rep_path.exists() and r.returncode in (0, 1) else None
        results.append({"case": name, "pass": bool(rep and rep["pass"]), "wall_s": time.perf_counter() - t0,
                        "reference": rep.get("reference", "") if rep else "",
                        "images": rep.get("images", []) if rep else [],
                        "criteria": rep["criteria"] if rep else [], "notes": rep.get("notes", []) if rep else [],
                        "error": None if rep else (r.stderr.strip().splitlines() or ["failed"])[-1]})
    try:
        git = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                             cwd=root).stdout.strip() or "unknown"
    except OSError:
        git = "unknown"
    meta = {"git": git, "date": _dt.datetime.now().isoformat(timespec="seconds"),
            "machine": f"{platform.node()} {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"}
    out = Path(report_dir) if report_dir else root
    write_json(out / "report.json", {**meta, "cases": results})
    lines = ["# dumpflow validation report", "", f"git {meta['git']}, {meta['date']}, {meta['machine']}", "",
             "| case | result | wall [s] |", "|---|---|---|"]
    lines += [f"| {r['case']} | {'PASS' if r['pass'] else 'FAIL'} | {r['wall_s']:.0f} |" for r in results]
    for r in results:
        lines += ["", f"## {r['case']}: {'PASS' if r['pass'] else 'FAIL'}", ""]
        if r["error"]:
            lines.append(f"the check did not run to the end: {r['error']}")
            continue
        lines += [f"reference: {r['reference']}", "", "| criterion | value | limit | result |", "|---|---|---|---|"]
        lines += [f"| {c['criterion']} | {c['value']:.4g} {c['unit']} | {c['kind']} {c['limit']:.4g} {c['unit']} | "
                  f"{'pass' if c['pass'] else 'FAIL'}{'' if c.get('counts', True) else ' (reported)'} |"
                  for c in r["criteria"]]
        lines += [f"- {n}" for n in r["notes"][:6]]
        lines += [f"\n![{r['case']}]({os.path.relpath(img, out)})" for img in r["images"]]
    write_atomic(out / "REPORT.md", "\n".join(lines) + "\n")
    print(f"validation: {sum(r['pass'] for r in results)} of {len(results)} cases pass; report in {out / 'REPORT.md'}")
    return 0 if all(r["pass"] for r in results) else 1
