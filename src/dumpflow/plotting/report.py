"""``DIR/report.html``: one run on one page, for a reader without the code.

The case (resolved, collapsible), the results with their units, the comparison with a
reference where the run has one, every figure, the animation, the warnings the run
printed, and the run time and machine.  One self-contained file: the images and the
animation are embedded (base64 data URIs), there is no script from elsewhere, so it
opens offline and can be mailed as it is.  ``dumpflow report DIR`` writes it again from
the run's files; a run writes it at the end, once its figures are drawn.

The page's one script checks that every image decoded and writes the count into the
``data-images-ok`` attribute of ``<body>``: a headless browser's DOM says whether the
page is whole (tests/test_report.py).
"""
from __future__ import annotations

import base64
import html
import json
import platform
from pathlib import Path

from ..errors import DumpflowError
from ..output.files import write_atomic
from ..output.history import result_rows

_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
h1 { font-size: 1.5em; } h2 { font-size: 1.15em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.9em; } td, th { padding: 2px 10px; text-align: left; }
tr:nth-child(even) { background: #f4f4f4; } td.num { font-family: ui-monospace, monospace; }
figure { margin: 1em 0; } figcaption { font-size: 0.85em; color: #555; }
img, video { max-width: 100%; } pre { background: #f6f6f6; padding: 1em; overflow-x: auto; font-size: 0.8em; }
.warn { color: #8a4b00; } .bad { color: #a00; }
"""

_CHECK = """
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; i++) { if (imgs[i].complete && imgs[i].naturalWidth > 0) { ok++; } }
  document.body.setAttribute('data-images-ok', ok + '/' + imgs.length);
});
"""

_CAPTIONS = {"snapshot": "water fraction, markers, beads and walls", "vectors": "water velocity",
             "contact_forces": "contact force network", "gauges": "water level at the gauges",
             "deposit": "the deposit at the end", "cloud": "the cloud, the surge and where the beads are",
             "mound": "the mound at the end", "front": "the surge front against Martin & Moyce (1952)",
             "sloshing": "the sloshing period against linear theory"}


def _data_uri(path: Path, mime: str) -> str:
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _comparisons(s: dict) -> list[tuple[str, str, str, str]]:
    """(what, this run, reference, difference) for the references a summary carries."""
    out = []
    sl = s.get("sloshing") or {}
    if "period_s" in sl:
        out.append(("sloshing period", f"{sl['period_s']:.4f} s", f"{sl['linear_theory_period_s']:.4f} s "
                    "(linear theory)", f"{100 * sl['period_error_rel']:+.2f} %"))
    return out


def write_report(folder) -> Path:
    """``folder/report.html`` from the run's files (summary.json, case.toml, figures/, run.log)."""
    folder = Path(folder)
    try:
        s = json.loads((folder / "summary.json").read_text())
        case_toml = (folder / "case.toml").read_text()
    except FileNotFoundError as e:
        raise DumpflowError(f"report: '{folder}' is not a finished dumpflow run (no {Path(e.filename).name})") \
            from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise DumpflowError(f"report: '{folder}/summary.json' cannot be read ({e})") from None
    esc = html.escape
    status = s.get("status", "?")
    parts = [f"<h1>dumpflow run: {esc(str(s.get('case', '')))}</h1>",
             f"<p>status <b class=\"{'' if status == 'completed' else 'bad'}\">{esc(status)}</b>"
             + (f": {esc(s['message'])}" if s.get("message") else "")
             + f"; {s.get('sim_time_s', 0):.4g} s simulated in {s.get('wall_time_s', 0):.1f} s of run time.</p>"]
    parts.append("<h2>Results</h2><table><tr><th>quantity</th><th>value</th></tr>"
                 + "".join(f"<tr><td>{esc(n)}</td><td class=\"num\">{esc(v)}</td></tr>" for n, v in result_rows(s))
                 + "</table>")
    comp = _comparisons(s)
    if comp:
        parts.append("<h2>Against the reference</h2><table><tr><th>what</th><th>this run</th><th>reference</th>"
                     "<th>difference</th></tr>" + "".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in row)
                                                          + "</tr>" for row in comp) + "</table>")
    figs = sorted((folder / "figures").glob("*.png")) if (folder / "figures").is_dir() else []
    if figs:
        parts.append("<h2>Figures</h2>")
        for f in figs:
            kind = f.stem.rsplit("_", 1)[0] if f.stem[-1].isdigit() else f.stem
            caption = _CAPTIONS.get(kind, kind.replace("_", " "))
            parts.append(f"<figure><img src=\"{_data_uri(f, 'image/png')}\" alt=\"{esc(f.name)}\">"
                         f"<figcaption>figures/{esc(f.name)}: {esc(caption)}</figcaption></figure>")
    for name, mime in (("animation.mp4", "video/mp4"), ("animation.gif", "image/gif")):
        anim = folder / "figures" / name
        if anim.exists():
            parts.append("<h2>Animation</h2>")
            if mime == "video/mp4":
                parts.append(f"<video controls loop muted src=\"{_data_uri(anim, mime)}\"></video>")
            else:
                parts.append(f"<img src=\"{_data_uri(anim, mime)}\" alt=\"animation\">")
    log = (folder / "run.log").read_text(errors="replace").splitlines() if (folder / "run.log").exists() else []
    notes = [ln for ln in log if "warning" in ln or "note:" in ln or "dumpflow:" in ln]
    parts.append("<h2>Warnings</h2>" + ("<ul>" + "".join(f"<li class=\"warn\">{esc(n)}</li>" for n in notes)
                                        + "</ul>" if notes else "<p>none printed</p>"))
    parts.append("<h2>The case</h2><details><summary>case.toml (resolved: every default filled in)</summary>"
                 f"<pre>{esc(case_toml)}</pre></details>")
    machine = (f"{platform.node()}: {platform.system()} {platform.release()}, {platform.machine()}, "
               f"Python {platform.python_version()}, dumpflow {s.get('version', '?')}")
    parts.append(f"<h2>Run</h2><p>{esc(machine)}; run time {s.get('wall_time_s', 0):.2f} s "
                 f"(the Numba kernels loaded in {s.get('compile_time_s', 0):.2f} s).</p>")
    page = ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>dumpflow: {esc(str(s.get('case', '')))}</title><style>{_STYLE}</style>"
            f"<script>{_CHECK}</script></head><body>" + "\n".join(parts) + "</body></html>\n")
    return write_atomic(folder / "report.html", page)
