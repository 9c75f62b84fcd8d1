"""The import graph of ``src/iptm``: subpackages grouped by floor, the arrows that point up a floor,
and the circles among modules.

A floor is a set of subpackages that may import each other's modules (without circles) and every
floor below; an import of a higher floor points up. Imports inside functions count like
top-level ones (they hide a dependency, they do not remove it); they are marked ``(lazy)``.

    .venv/bin/python tools/import_graph.py [src/iptm]
"""
from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

# bottom to top; a subpackage (or top-level module such as iptm.io) not listed is on floor 0
FLOORS: list[tuple[str, ...]] = [
    ("config", "io", "data"),          # composing and validating conf/, atomic file writes
    ("vehicle",),                      # vehicle parameters and models
    ("sim", "forecast"),               # the plant, the preview and the traffic forecast
    ("traffic", "control", "optimum"),  # SUMO corridor; the controllers; the DP and whole-trip NLP
    ("run",),                          # a run: its identity, its config, the closed loop it drives; a sweep's runs
    ("eco",),                          # eco-driving on the traffic simulation
    ("report", "catalyst_id"),         # result tables, checks, figures, pages; the catalyst-model identification
    ("pipeline",),                     # savings statistics, the regression reference, the workflow's helpers
]
FLOOR = {pkg: i for i, pkgs in enumerate(FLOORS) for pkg in pkgs}


def _module(path: Path, root: Path) -> str:
    parts = path.relative_to(root.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(root: Path) -> dict[str, dict[str, bool]]:
    """{module: {imported iptm module: whether only inside a function}}."""
    out: dict[str, dict[str, bool]] = {}
    for f in sorted(root.rglob("*.py")):
        mod = _module(f, root)
        pkg = mod if f.name == "__init__.py" else mod.rsplit(".", 1)[0]
        tree = ast.parse(f.read_text())
        top = {id(n) for n in tree.body}
        seen: dict[str, bool] = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                # "from iptm.x import y": y may be a module of iptm.x
                names = [f"{base}.{a.name}" if _is_module(root, f"{base}.{a.name}") else base
                         for a in node.names]
            else:
                continue
            for name in names:
                if name.startswith("iptm.") and name != mod:
                    seen[name] = seen.get(name, True) and id(node) not in top
        out[mod] = seen
    return out


def _is_module(root: Path, name: str) -> bool:
    rel = Path(*name.split(".")[1:])
    return (root / rel).with_suffix(".py").exists() or (root / rel / "__init__.py").exists()


def subpackage(mod: str) -> str:
    return mod.split(".")[1] if "." in mod else ""


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def main(root: Path) -> int:
    imp = imports(root)
    pkgs: dict[str, set[str]] = defaultdict(set)
    for mod, tgts in imp.items():
        for t in tgts:
            a, b = subpackage(mod), subpackage(t)
            if a != b and a and b:
                pkgs[a].add(b)
    print("floors (bottom to top) and the subpackages each imports:")
    for i, floor in enumerate(FLOORS):
        for p in floor:
            print(f"  {i} {p:12s} -> {', '.join(sorted(pkgs.get(p, ()))) or '-'}")
    up = [(mod, t, lazy) for mod, tgts in sorted(imp.items()) for t, lazy in sorted(tgts.items())
          if FLOOR.get(subpackage(t), 0) > FLOOR.get(subpackage(mod), 0)]
    print(f"arrows up a floor: {len(up)}")
    for mod, t, lazy in up:
        print(f"  {mod} -> {t}{' (lazy)' if lazy else ''}")
    mod_graph = {m: set(t) for m, t in imp.items()}
    rings = circles(mod_graph) + [[f"{p} (subpackage)" for p in c] for c in circles(pkgs)]
    print(f"circles: {len(rings)}")
    for c in rings:
        print("  " + " <-> ".join(c))
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "src/iptm")))
