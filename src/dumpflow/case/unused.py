"""Keys a case gives that it cannot use: named in a warning, never silently ignored.

A key the schema does not know is an error (``extra = "forbid"``); this is for known keys in
a section the case has no use for: [dem] or [settle] without particles, [coupling] without
both particles and water, [deposit] without the deposit metric, settle.* with settling off,
output.markers without a fluid, the 2D slab keys in 3D.
"""
from __future__ import annotations


def unused_keys(raw: dict, case) -> list[str]:
    """The dotted keys of ``raw`` (the case file with its overrides) that ``case`` does not use."""
    out = []
    has_p, has_f = case.particles is not None, case.fluid is not None

    def given(section):
        v = raw.get(section)
        return sorted(v) if isinstance(v, dict) else ([] if v is None else [""])

    rules = [("dem", not has_p, "the case has no particles"),
             ("settle", not has_p, "the case has no particles"),
             ("coupling", not (has_p and has_f), "the case does not couple particles and water"),
             ("deposit", "deposit" not in case.metrics, "metrics does not include 'deposit'")]
    for section, unused, why in rules:
        if unused:
            out += [f"{section}.{k} ({why})" if k else f"{section} ({why})" for k in given(section)]
    if has_p and not case.settle.enabled:
        out += [f"settle.{k} (settle.enabled is false)" for k in given("settle") if k != "enabled"]
    if not has_f and isinstance(raw.get("output"), dict) and raw["output"].get("markers"):
        out.append("output.markers (the case has no fluid to carry them)")
    if not has_p and raw.get("fixed_particles"):
        out.append("fixed_particles (the case has no mobile particles)")
    if case.dimension == 2:
        for key in ("gauges", "points"):
            for i, g in enumerate(raw.get(key) or []):
                if isinstance(g, dict) and g.get("z") is not None:
                    out.append(f"{key}.{i}.z (a 2D case has no z)")
    return out


def without_unused(resolved: dict, case) -> dict:
    """The resolved case (every default filled in) less the keys the case cannot use, so that it
    loads again without a warning (``dumpflow check`` and ``dumpflow new`` print it)."""
    import copy
    out = copy.deepcopy(resolved)
    for item in unused_keys(out, case):
        path = item.split(" (", 1)[0].split(".")
        node = out
        for part in path[:-1]:
            node = node[int(part)] if isinstance(node, list) else node.get(part, {})
        if isinstance(node, dict):
            node.pop(path[-1], None)
        for section in ("dem", "settle", "coupling", "deposit"):
            if out.get(section) == {}:
                out.pop(section)
    return out
