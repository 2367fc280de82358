"""Where a run's compiled time goes, kernel by kernel, from ``perf`` (Linux; Debian ``linux-perf``).

    python benchmarks/profile_kernels.py [CASE] [--set KEY=VALUE ...] [--top 25]

``perf`` reads the symbols of compiled code from ``/tmp/perf-PID.map``, which Numba does not
write. This writes it: the case runs in a child process whose kernels are compiled afresh
(into a temporary cache folder, a minute or two: code loaded from Numba's cache carries no list
of its functions), and at the end the child lists every function of every dumpflow kernel's
compiled library with its address. A loop that ``prange`` parallelises is a function of its own,
named after the kernel whose source holds it (``parfor N``: its N-th, in the order Numba lists
them). The table gives each one's share of the samples taken in compiled code (the compile
itself is Python and LLVM, apart).
Run it long enough that the compiled code outweighs the compile (settle-slab's 1 s: 14 % of
the samples, ~18,000; the hopper's 0.3 s: 1.3 %, too few to read). It prints figures; it asserts nothing. Measured with it (2026-12-21): settle-slab's first
second, the contact forces 76 % (their two loops 44 and 32 %), the integration 18 %.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import Counter
from pathlib import Path

CHILD = r"""
import os, sys
import dumpflow
from numba.core.registry import CPUDispatcher
from dumpflow.errors import DumpflowError
try:
    summary = dumpflow.run(sys.argv[1], out=None, overrides=sys.argv[2:])
except DumpflowError as e:
    sys.exit(f"profile_kernels: {e}")
kernels = {}
for name, module in list(sys.modules.items()):
    if name.startswith("dumpflow"):
        for attr in dir(module):
            obj = getattr(module, attr)
            if isinstance(obj, CPUDispatcher) and obj.__module__ == name:
                kernels[f"{name.removeprefix('dumpflow.')}.{attr}"] = obj
# each loop that prange parallelises, named after the kernel whose own library compiled it first
loops, owner = {}, {}
for label, obj in sorted(kernels.items()):
    for cres in obj.overloads.values():
        for fn in cres.library._final_module.functions:
            m = fn.name.find("__numba_parfor_gufunc_")
            if m >= 0 and not fn.is_declaration:
                tag = fn.name[m:m + 36]
                owner.setdefault(tag, label)
                loops.setdefault(label, [])
                if tag not in loops[label]:
                    loops[label].append(tag)
def demangle(symbol):
    # '_ZN8dumpflow9particles9neighbors10lists_holdB...' -> 'particles.neighbors.lists_hold'

    i, parts = symbol.find("_ZN"), []
    if i < 0:
        return symbol[:60]
    i += 3
    while i < len(symbol) and symbol[i].isdigit():
        j = i
        while symbol[j].isdigit():
            j += 1
        n = int(symbol[i:j])
        parts.append(symbol[j:j + n])
        i = j + n
    name = ".".join(parts)
    prefix = symbol[:symbol.find('_ZN')]            # 'cpython.' for a kernel's Python wrapper
    return (prefix + name.removeprefix('dumpflow.')) or symbol[:60]


rows = set()
for label, obj in kernels.items():
    for cres in obj.overloads.values():
        lib = cres.library
        for fn in lib._final_module.functions:
            if fn.is_declaration:
                continue
            try:
                address = lib.get_pointer_to_function(fn.name)
            except Exception:
                continue
            if not address:
                continue
            m = fn.name.find("__numba_parfor_gufunc_")
            if m >= 0:
                tag = fn.name[m:m + 36]
                k = owner.get(tag)
                name = f"{k} parfor {loops[k].index(tag) + 1}" if k else tag
            else:
                name = demangle(fn.name)
            rows.add((address, name))
rows = sorted(rows)
path = f"/tmp/perf-{os.getpid()}.map"
open(os.environ["PROFILE_KERNELS_MAP"], "w").write(path)      # for the parent to remove once read
with open(path, "w") as f:
    for k, (address, name) in enumerate(rows):
        size = min((rows[k + 1][0] - address) if k + 1 < len(rows) else 4096, 1 << 20)
        f.write(f"{address:x} {size:x} {name.replace(' ', '_')}\n")
print("run", summary.get("wall_time_s"), "s;", len(rows), "compiled functions mapped", file=sys.stderr)
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", nargs="?", default="settle-slab")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a case override")
    ap.add_argument("--top", type=int, default=25, help="rows of the table")
    args = ap.parse_args()
    if shutil.which("perf") is None:
        raise SystemExit("profile_kernels: perf is not installed (Debian: apt-get install linux-perf)")
    work = Path(tempfile.mkdtemp(prefix="dumpflow-profile-"))
    data = work / "perf.data"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(work / "numba"), PROFILE_KERNELS_MAP=str(work / "map"))
    child = subprocess.run(["perf", "record", "-q", "-F", "2000", "-o", str(data), sys.executable, "-c", CHILD,
                            args.case, *args.set], env=env)
    if child.returncode != 0:
        raise SystemExit(f"profile_kernels: the run or perf failed (exit {child.returncode})")
    report = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--sort", "dso,sym", "--stdio"],
                            capture_output=True, text=True).stdout
    shares: Counter = Counter()
    for line in report.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+\[JIT\] tid \d+\s+\[\.\]\s+(\S+)", line)
        if m:
            name = m.group(2).replace("_parfor_", " parfor ")
            shares[name if not name.startswith("0x") else "(not mapped)"] += float(m.group(1))
    total = sum(shares.values())
    if not total:
        raise SystemExit("profile_kernels: no sample fell in compiled code")
    print(f"# {args.case}: where the time in compiled code goes ({total:.1f} % of all samples; the rest is "
          f"start-up, the compile and Python)")
    print("| kernel (or its parallel loop) | share of compiled time |\n|---|---|")
    for name, v in shares.most_common(args.top):
        print(f"| {name} | {100 * v / total:.1f} % |")
    Path((work / "map").read_text()).unlink(missing_ok=True)
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
