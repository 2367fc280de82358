"""Shared plumbing of the validation checks: run a case, read its series,
write the report (``report.json`` and ``report.md`` beside the check) with
every criterion, its measured value, its tolerance, pass/fail, the git hash
and the date.  A check exits 0 when all its criteria pass, 1 otherwise."""
from __future__ import annotations

import csv
import datetime as _dt
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def run_case(name: str, out: Path, overrides: list[str] | None = None) -> tuple[dict, dict]:
    import dumpflow
    summary = dumpflow.run(name, out=out, overrides=overrides or [], progress=None, force=True)
    return summary, read_series(out / "timeseries.csv")


def read_series(path: Path) -> dict:
    rows = list(csv.DictReader(Path(path).open()))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def read_table(path: Path) -> list[dict]:
    """Rows of a reference CSV whose comment lines start with '#'."""
    lines = [ln for ln in Path(path).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return list(csv.DictReader(lines))


def git_hash() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              cwd=HERE).stdout.strip() or "unknown"
    except OSError:
        return "unknown"


class Report:
    def __init__(self, case: str, folder: Path):
        self.case, self.folder = case, Path(folder)
        self.criteria: list[dict] = []
        self.notes: list[str] = []
        self.figures: dict = {}
        self.images: list[str] = []
        self.reference = ""            # what the case is compared with, and where that comes from

    def plot(self, name: str, draw, xlabel: str, ylabel: str, title: str) -> None:
        """A comparison figure beside the report (``draw(ax)`` puts the curves on it)."""
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 3.6))
        draw(ax)
        ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        fig.savefig(self.folder / f"{name}.png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        self.images.append(f"{name}.png")

    def check(self, name: str, value: float, limit: float, unit: str = "", kind: str = "<=") -> bool:
        ok = bool(value <= limit) if kind == "<=" else bool(value >= limit)
        self.criteria.append({"criterion": name, "value": float(value), "limit": float(limit), "kind": kind,
                              "unit": unit, "pass": ok})
        return ok

    def info(self, name: str, value: float, limit: float, unit: str = "", kind: str = "<=") -> bool:
        """A criterion measured and reported (a named option's, a known miss) that does not decide
        the check's pass."""
        ok = self.check(name, value, limit, unit, kind)
        self.criteria[-1]["counts"] = False
        return ok

    def note(self, text: str) -> None:
        self.notes.append(text)

    def write(self) -> int:
        passed = all(c["pass"] for c in self.criteria if c.get("counts", True))
        rep = {"case": self.case, "reference": self.reference, "git": git_hash(),
               "date": _dt.datetime.now().isoformat(timespec="seconds"),
               "pass": passed, "criteria": self.criteria, "figures": self.figures, "notes": self.notes,
               "images": [str(self.folder / i) for i in self.images]}
        (self.folder / "report.json").write_text(json.dumps(rep, indent=2) + "\n")
        lines = [f"# {self.case}: {'PASS' if passed else 'FAIL'}", "",
                 f"git {rep['git']}, {rep['date']}", "", f"reference: {self.reference}", "",
                 "| criterion | value | limit | result |", "|---|---|---|---|"]
        for c in self.criteria:
            lines.append(f"| {c['criterion']} | {c['value']:.4g} {c['unit']} | {c['kind']} {c['limit']:.4g} {c['unit']} | "
                         f"{'pass' if c['pass'] else 'FAIL'}{'' if c.get('counts', True) else ' (reported, not counted)'} |")
        if self.figures:
            lines += ["", "## figures", ""] + [f"- {k}: {v}" for k, v in self.figures.items()]
        for img in self.images:
            lines += ["", f"![{img}]({img})"]
        if self.notes:
            lines += ["", "## notes", ""] + [f"- {n}" for n in self.notes]
        (self.folder / "report.md").write_text("\n".join(lines) + "\n")
        print("\n".join(lines))
        return 0 if passed else 1


def main_guard(fn):
    sys.exit(fn())
