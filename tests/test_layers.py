"""The package's layers, written down once: a module imports only from its own layer or a lower
one, and no two modules import each other, directly or around a loop (issue 10).  Lazy imports
inside functions count too: a cycle through them is a cycle a reader has to untangle."""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src" / "dumpflow"

# low -> high: each layer may use the ones above it in this list
LAYERS = [
    ["_bytecode", "_numba", "_version", "errors", "progress", "runlog"],
    ["grid", "output"],
    ["particles", "fluid"],
    ["coupling"],
    ["models"],
    ["diagnostics"],
    ["plotting"],
    ["simulation"],
    ["case"],
    ["ensemble", "validate"],
    ["sweeps"],
    ["api", "cli", "__main__", ""],
]
LAYER = {name: i for i, names in enumerate(LAYERS) for name in names}


def modules():
    out = {}
    for f in ROOT.rglob("*.py"):
        parts = f.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = f
    return out


def imports(mods):
    """{module: {imported dumpflow module}} over every import statement, at any depth."""
    edges = {m: set() for m in mods}
    for m, f in mods.items():
        package = m.split(".") if f.name == "__init__.py" else m.split(".")[:-1]
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = package[:len(package) - node.level + 1] if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                names = [f"{target}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            for t in names:
                while t not in mods and "." in t:
                    t = t.rsplit(".", 1)[0]
                if t in mods and t != m:
                    edges[m].add(t)
    return edges


def layer_of(module):
    parts = module.split(".")
    return LAYER[parts[1] if len(parts) > 1 else ""]


def test_every_module_is_in_a_layer_and_imports_only_downwards():
    mods = modules()
    unplaced = sorted({m.split(".")[1] for m in mods if "." in m} - set(LAYER))
    assert not unplaced, f"place these in LAYERS: {unplaced}"
    bad = [(a, b) for a, bs in imports(mods).items() for b in bs
           if b != "dumpflow" and layer_of(b) > layer_of(a)]
    assert not bad, "imports from a higher layer: " + ", ".join(f"{a} -> {b}" for a, b in sorted(bad))


def test_no_import_cycles():
    edges = imports(modules())
    state, stack, cycles = {}, [], []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(edges[m]):
            if n == "dumpflow":              # the package root re-exports the API: not a dependency
                continue
            if state.get(n) == 1:
                cycles.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = 2
    for m in sorted(edges):
        if m not in state:
            visit(m)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)
