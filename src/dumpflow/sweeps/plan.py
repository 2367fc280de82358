"""What a sweep runs: the base case, the varied keys and their values, the seeds, the members.

A sweep is written on the command line (``--vary KEY=V1,V2 --seeds N``) or in a sweep file::

    case = "hopper"                       # a built-in case or a case file (relative to this file)
    set = ["time.end=0.5"]                # overrides every member shares (optional)
    combine = "product"                   # or "zip": the i-th values of every key together
    seeds = 5                             # members per combination: insertion seeds s0 .. s0 + 4
    [vary]
    "fluid.water.0.level" = [0.13, 0.17, 0.21]
    "particles.density" = { start = 2400.0, stop = 2600.0, num = 3 }   # or { start, stop, step }

Every member is checked (the whole case validated with its values) before any member runs, so
a key that does not exist or a value of the wrong type stops the sweep with one message and
nothing run.  A member's folder is named from its values (``level-0.13__seed-1``): the last part
of each key, or the whole dotted key where two keys end alike.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..case.loading import apply_overrides, parse_override, read_case_dict, validate_case
from ..errors import DumpflowError

COMBINE = ("product", "zip")
MAX_MEMBERS = 10_000            # a typo in a range (step 1e-6) should not plan a million runs
_SWEEP_KEYS = {"case", "set", "combine", "seeds", "vary"}


@dataclass(frozen=True)
class Member:
    """One run of the sweep: its values (varied key -> value), its seed (None: the case's own)
    and the folder name."""
    name: str
    values: dict
    seed: int | None

    def overrides(self) -> list[str]:
        out = [f"{k}={_toml_value(v)}" for k, v in self.values.items()]
        if self.seed is not None:
            out.append(f"particles.insertion.seed={self.seed}")
        return out


@dataclass
class Plan:
    case: str                                   # as given: a built-in name or a case file path
    base: dict                                  # the raw case table with the shared overrides applied
    fixed: list[str] = field(default_factory=list)
    vary: dict[str, list] = field(default_factory=dict)
    combine: str = "product"
    seeds: list[int] | None = None
    members: list[Member] = field(default_factory=list)

    @property
    def dims(self) -> dict[str, str]:
        """Varied key -> its short name (the dimension and folder-name word)."""
        return short_names(list(self.vary))

    def fingerprint(self) -> str:
        """SHA-256 of what decides the members' results: the base case, the members' overrides."""
        text = json.dumps({"base": self.base, "members": [(m.name, m.overrides()) for m in self.members]},
                          sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()

    def sweep_file(self) -> dict:
        """The plan as a sweep file: ``dumpflow sweep DIR/sweep.toml`` runs it again."""
        d = {"case": self.case, "combine": self.combine}
        if self.fixed:
            d["set"] = list(self.fixed)
        if self.seeds is not None:
            d["seeds"] = len(self.seeds)
        d["vary"] = {k: list(v) for k, v in self.vary.items()}
        return d

    def member_case(self, member: Member) -> dict:
        """The member's raw case table (the base with its values), ready to validate on any worker."""
        return apply_overrides(json.loads(json.dumps(self.base)), member.overrides())


def short_names(keys: list[str]) -> dict[str, str]:
    last = [k.split(".")[-1] for k in keys]
    return {k: (s if last.count(s) == 1 else k) for k, s in zip(keys, last)}


def parse_vary(items: list[str]) -> dict[str, list]:
    """``--vary KEY=V1,V2,...`` (repeatable) -> {key: [values]}; each value read as TOML."""
    vary: dict[str, list] = {}
    for item in items:
        if "=" not in item:
            raise DumpflowError(f"--vary '{item}': expected KEY=V1,V2,..., e.g. --vary fluid.water.0.level=0.13,0.17")
        key, raw = item.split("=", 1)
        key = key.strip()
        parts = [p for p in _split_top(raw) if p.strip()]
        if not parts:
            raise DumpflowError(f"--vary '{item}': no values; give at least one after '='")
        if key in vary:
            raise DumpflowError(f"--vary {key} is given twice; give all its values in one --vary")
        vary[key] = [parse_override(f"{key}={p}")[1] for p in parts]
    return vary


def _split_top(raw: str) -> list[str]:
    """Split at the commas that are not inside [...], {...} or quotes."""
    out, depth, cur, quote = [], 0, "", None
    for ch in raw:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append(cur)
            cur = ""
            continue
        cur += ch
    out.append(cur)
    return out


def read_sweep_file(path: Path) -> dict:
    """A sweep file's table, its case path made absolute (relative to the file)."""
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise DumpflowError(f"cannot read sweep file '{path}': {e.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise DumpflowError(f"sweep file '{path}' is not valid TOML: {e}") from None
    unknown = sorted(set(data) - _SWEEP_KEYS)
    if unknown:
        raise DumpflowError(f"sweep file '{path}': unknown key(s) {', '.join(unknown)} "
                            f"(a sweep file has {', '.join(sorted(_SWEEP_KEYS))})")
    if "case" not in data:
        raise DumpflowError(f"sweep file '{path}': 'case' is missing (a built-in case name or a case file)")
    case = str(data["case"])
    if case.endswith(".toml") and not Path(case).is_absolute():
        case = str((path.parent / case).resolve())
    data["case"] = case
    vary = data.get("vary", {})
    if not isinstance(vary, dict):
        raise DumpflowError(f"sweep file '{path}': [vary] must be a table of KEY = [values] or KEY = {{start, stop, num}}")
    data["vary"] = {k: expand_values(k, v) for k, v in vary.items()}
    return data


def expand_values(key: str, spec) -> list:
    """A list of values as it is, or a range ``{start, stop, num}`` (both ends included) or
    ``{start, stop, step}`` (stop included when a whole number of steps reaches it)."""
    if isinstance(spec, list):
        if not spec:
            raise DumpflowError(f"vary.{key}: the list of values is empty; give at least one")
        return spec
    if not isinstance(spec, dict):
        return [spec]
    keys = set(spec)
    if keys not in ({"start", "stop", "num"}, {"start", "stop", "step"}):
        raise DumpflowError(f"vary.{key}: a range is {{start, stop, num}} or {{start, stop, step}} (got "
                            f"{', '.join(sorted(keys))})")
    start, stop = spec["start"], spec["stop"]
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
               for v in spec.values()):
        raise DumpflowError(f"vary.{key}: start, stop and num/step must be finite numbers")
    if "num" in spec:
        num = spec["num"]
        if not isinstance(num, int) or num < 1 or num > MAX_MEMBERS:
            raise DumpflowError(f"vary.{key}.num: give a whole number from 1 to {MAX_MEMBERS} (got {num})")
        if num == 1:
            return [start]
        vals = [start + (stop - start) * i / (num - 1) for i in range(num)]
    else:
        step = spec["step"]
        if step == 0 or (stop - start) / step < 0:
            raise DumpflowError(f"vary.{key}.step: {step} never reaches stop = {stop} from start = {start}")
        n = int(math.floor((stop - start) / step + 1e-9)) + 1
        if n > MAX_MEMBERS:
            raise DumpflowError(f"vary.{key}: {n} values; at most {MAX_MEMBERS} (a larger step?)")
        vals = [start + i * step for i in range(n)]
    ints = all(isinstance(v, int) for v in spec.values() if v is not spec.get("num"))
    return [int(round(v)) if ints else round(v, 12) for v in vals]


def make_plan(case: str | None, fixed: list[str], vary: dict[str, list], seeds: int | None,
              combine: str = "product") -> Plan:
    """Every member, each case validated, before anything runs."""
    if combine not in COMBINE:
        raise DumpflowError(f"combine = {combine!r}: give one of {', '.join(COMBINE)}")
    base, source = read_case_dict(case)
    base = apply_overrides(base, fixed)
    base_case = validate_case(json.loads(json.dumps(base)), source)
    for k, v in vary.items():
        if not v:
            raise DumpflowError(f"--vary {k}: the list of values is empty; give at least one")
        if k in ("particles.insertion.seed",) and seeds is not None:
            raise DumpflowError(f"--vary {k} and --seeds both set the seed: give one of them")
    if seeds is not None:
        if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
            raise DumpflowError(f"seeds = {seeds!r}: give a whole number of members, at least 1")
        if base_case.particles is None:
            raise DumpflowError(f"--seeds: case {base_case.name!r} has no particles, so there is no seed to vary")
    keys = list(vary)
    if combine == "zip" and len({len(v) for v in vary.values()}) > 1:
        lens = ", ".join(f"{k}: {len(v)}" for k, v in vary.items())
        raise DumpflowError(f"combine = 'zip' needs as many values for every key ({lens})")
    combos = (list(itertools.product(*vary.values())) if combine == "product" else list(zip(*vary.values()))) \
        if keys else [()]
    seed_list = None
    if seeds is not None:
        s0 = int(base_case.particles.insertion.seed)
        seed_list = list(range(s0, s0 + seeds))
    n = len(combos) * (len(seed_list) if seed_list else 1)
    if n > MAX_MEMBERS:
        raise DumpflowError(f"the sweep has {n:,} members; at most {MAX_MEMBERS:,}")
    plan = Plan(case=str(case) if case is not None else base_case.name, base=base, fixed=list(fixed),
                vary=vary, combine=combine, seeds=seed_list)
    short = plan.dims
    names = set()
    for combo in combos:
        values = dict(zip(keys, combo))
        for seed in (seed_list or [None]):
            words = [f"{short[k]}-{_word(v)}" for k, v in values.items()]
            if seed is not None:
                words.append(f"seed-{seed}")
            name = "__".join(words) or "run"
            if name in names:
                raise DumpflowError(f"two members would share the folder {name!r}: give distinct values")
            names.add(name)
            plan.members.append(Member(name, values, seed))
    for m in plan.members:                       # the whole case of every member, before any runs
        try:
            validate_case(plan.member_case(m), f"{source}, member {m.name}")
        except DumpflowError as e:
            raise DumpflowError(f"sweep member {m.name}: {e}") from None
    return plan


def _word(v) -> str:
    """A value as a folder-name word: 0.13, 2500, di-felice, [1, 2] -> 1_2."""
    if isinstance(v, float):
        text = f"{v:.10g}"
    elif isinstance(v, (list, tuple)):
        text = "_".join(_word(x) for x in v)
    else:
        text = str(v)
    return re.sub(r"[^A-Za-z0-9.+-]+", "_", text).strip("_") or "_"


def _toml_value(v) -> str:
    import tomli_w
    return tomli_w.dumps({"v": v}).split("=", 1)[1].strip()
