"""``dumpflow new NAME --from CASE``: a case file to start from, every key with its value and,
above it, what it means (the schema's own description, so the comments cannot drift from
the code), less the sections the case cannot use; it loads as it is."""
from __future__ import annotations

import re

from .._version import __version__
from ..output.files import toml_text
from .unused import without_unused

_HEADER = re.compile(r"^\[\[?([^\]]+)\]\]?$")
_KEY = re.compile(r'^("?)([A-Za-z0-9_+\-]+)\1 = ')


def template(case, name: str, source: str) -> str:
    """The commented TOML of ``case`` renamed ``name`` (made from ``source``)."""
    data = without_unused(case.model_dump(mode="json"), case)
    data["name"] = name
    lines = [f"# {name}: a dumpflow case, made by 'dumpflow new' from {source} (dumpflow {__version__}).",
             "# Every key is written with its value (defaults filled in); the comment above a key says",
             "# what it is, with its unit. Delete what you do not change; 'dumpflow check FILE' shows",
             "# the derived numbers (time steps, memory, run time) before a run.", ""]
    node, counts = case, {}
    for line in toml_text(data).splitlines():
        m = _HEADER.match(line)
        if m:
            path = m.group(1)
            if line.startswith("[["):
                counts[path] = counts.get(path, -1) + 1
            node = _resolve(case, path, counts)
            lines.append("")
            doc = _first_line(type(node).__doc__) if node is not None else ""
            if doc:
                lines.append(f"# {doc}")
            lines.append(line)
            continue
        k = _KEY.match(line)
        if k and node is not None:
            desc = _description(node, k.group(2))
            if desc:
                lines.append(f"# {desc}")
        lines.append(line)
    return "\n".join(lines) + "\n"


def _resolve(case, path: str, counts: dict):
    """The object behind a TOML table header ``a.b`` (the n-th of an array of tables)."""
    node = case
    parts = path.split(".")
    for i, part in enumerate(parts):
        node = getattr(node, part, None) if not isinstance(node, dict) else node.get(part)
        if isinstance(node, (list, tuple)):
            node = node[counts.get(".".join(parts[:i + 1]), 0)] if node else None
        if node is None:
            return None
    return node


def _description(node, key: str) -> str:
    fields = getattr(type(node), "model_fields", {})
    f = fields.get(key)
    return (f.description or "") if f is not None else ""


def _first_line(doc: str | None) -> str:
    return " ".join((doc or "").strip().split("\n\n")[0].split())
