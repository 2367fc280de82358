"""Keys of earlier dumpflow versions, refused with the name that replaced them.

Every section that picks a variant does it with one key, ``type`` (as walls, water regions and
insertion always did); the words each section used before (``law``, ``scheme``, ``solver``,
``method``, ``model``) are refused rather than silently ignored, and so is a key that was
renamed.  A case written for an earlier version therefore fails with one message per key that
says what to write instead.
"""
from __future__ import annotations

from ..errors import DumpflowError

# section -> the key that picked its variant before ``type``
OLD_VARIANT_KEYS = {
    "dem.contact": "law", "dem.rolling": "law", "coupling.drag": "law",
    "fluid.advection": "scheme", "fluid.pressure": "solver", "fluid.free_surface": "method",
    "fluid.turbulence": "model",
}
# old dotted key -> new dotted key
RENAMED_KEYS = {"coupling.alpha_min": "coupling.void_fraction_min"}


def refuse_old_keys(data: dict, source: str) -> None:
    """One message naming every old key of the raw case table and what replaces it."""
    lines = []
    for section, old in OLD_VARIANT_KEYS.items():
        table = _get(data, section)
        if isinstance(table, dict) and old in table:
            lines.append(f"  {section}.{old}: the key that picks a variant is 'type' in every section now: "
                         f"write {section}.type = {table[old]!r}")
    for old, new in RENAMED_KEYS.items():
        parent, key = old.rsplit(".", 1)
        table = _get(data, parent)
        if isinstance(table, dict) and key in table:
            lines.append(f"  {old}: renamed {new} (one name per concept: the void fraction)")
    if lines:
        raise DumpflowError(f"invalid case ({source}): keys of an earlier dumpflow version\n" + "\n".join(lines))


def _get(data: dict, dotted: str):
    node = data
    for part in dotted.split("."):
        if not isinstance(node, dict):
            return None
        node = node.get(part)
    return node
