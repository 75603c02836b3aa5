"""The project's import drawing: which module imports which, cycles, and two-way package dependencies.

Reads the source (no module is imported): every ``import`` and ``from ... import`` of a project
module, at module level or inside a function (a lazy import is still a dependency); imports under
``if TYPE_CHECKING:`` serve annotations only, never run, and are left out. Nodes are
modules; for the package view, a module belongs to its subpackage (``warehouse_mj.env``,
``warehouse_mj.render``, ...) or, for a top-level module, is its own node (``warehouse_mj.nearmiss``).
Package ``__init__`` modules count as their package.

Prints JSON: the module edges' count, the module-level import cycles (imports at module level
only, the ones that can break an import), the package-level two-way dependencies (any import),
whether ``warehouse_mj`` imports the training package, and which of its modules import a
training library (``TRAINING_LIBRARIES``: torch, rsl-rl, tensordict, Stable-Baselines3; none
may). ``--dot FILE`` writes the package drawing for Graphviz.

    .venv/bin/python tools/import_graph.py [--dot imports.dot]
"""

from __future__ import annotations

import argparse
import ast
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("warehouse_mj", "warehouse_mj_train")
TRAINING_PACKAGE = "warehouse_mj_train"
# Third-party libraries only the training package may import: the simulation package stays free of them.
TRAINING_LIBRARIES = ("torch", "rsl_rl", "tensordict", "stable_baselines3")


def module_name(path: Path) -> str:
    """Dotted module name of a source file under ROOT (``pkg/__init__.py`` is ``pkg``)."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def project_modules() -> dict[str, Path]:
    """Every module of the project's packages, by name."""
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            found[module_name(path)] = path
    return found


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The project module an imported name lives in (``a.b.c`` may be module ``a.b`` plus attribute ``c``)."""
    while name:
        if name in modules:
            return name
        name = name.rpartition(".")[0]
    return None


def imports_of(name: str, path: Path, modules: dict[str, Path]) -> list[tuple[str, bool]]:
    """(imported project module, at module level?) for every import in a module."""
    tree = ast.parse(path.read_text(), str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    top_level = {id(node) for node in tree.body}
    found = []
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)]
                base = ".".join([*anchor, base]) if base else ".".join(anchor)
            # ``from pkg import sub`` imports module pkg.sub; ``from mod import name`` imports mod
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base for alias in node.names]
        else:
            continue
        if _under_type_checking(tree, node):
            continue  # annotations only: never executed, no dependency at run time
        for target in targets:
            resolved = _resolve(target, modules)
            if resolved and resolved != name:
                found.append((resolved, id(node) in top_level))
    return found


def library_imports(path: Path, libraries: tuple[str, ...]) -> list[str]:
    """The ``libraries`` (top-level names) a module imports anywhere, lazily too, outside TYPE_CHECKING."""
    tree = ast.parse(path.read_text(), str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            names = [node.module]
        else:
            continue
        if _under_type_checking(tree, node):
            continue
        found.update(n.split(".")[0] for n in names if n.split(".")[0] in libraries)
    return sorted(found)


def _under_type_checking(tree: ast.Module, node: ast.AST) -> bool:
    """Whether ``node`` sits in a top-level ``if TYPE_CHECKING:`` block (never executed)."""
    return any(
        isinstance(statement, ast.If)
        and "TYPE_CHECKING" in ast.unparse(statement.test)
        and any(child is node for child in ast.walk(statement))
        for statement in tree.body
    )


def package_of(module: str) -> str:
    """The node a module belongs to in the package drawing."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else parts[0]


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one node (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]
    sys.setrecursionlimit(10000)

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def analyse() -> dict:
    """The drawing's facts (see the module docstring)."""
    modules = project_modules()
    eager: dict[str, set[str]] = {m: set() for m in modules}
    packages: dict[str, set[str]] = {}
    training_importers = []
    library_importers = {}
    count = 0
    for name, path in modules.items():
        if name.split(".")[0] == "warehouse_mj" and (libraries := library_imports(path, TRAINING_LIBRARIES)):
            library_importers[name] = libraries
        for target, at_module_level in imports_of(name, path, modules):
            count += 1
            if at_module_level:
                eager[name].add(target)
            source_pkg, target_pkg = package_of(name), package_of(target)
            if source_pkg != target_pkg:
                packages.setdefault(source_pkg, set()).add(target_pkg)
            if name.split(".")[0] == "warehouse_mj" and target.split(".")[0] == TRAINING_PACKAGE:
                training_importers.append(name)
    # A package's __init__ importing its own submodules is how packages work, not a cycle.
    eager_cycles = cycles(eager)
    two_way = sorted(
        sorted((a, b)) for a, targets in packages.items() for b in targets if a < b and a in packages.get(b, set())
    )
    return {
        "modules": len(modules),
        "imports": count,
        "module_level_cycles": eager_cycles,
        "package_two_way_dependencies": two_way,
        "package_cycles": cycles(packages),
        "warehouse_mj_imports_training": sorted(set(training_importers)),
        "warehouse_mj_imports_training_libraries": library_importers,
        "package_edges": {k: sorted(v) for k, v in sorted(packages.items())},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dot", type=Path, help="write the package drawing as Graphviz dot")
    args = parser.parse_args()
    facts = analyse()
    if args.dot:
        lines = ["digraph imports {", "  rankdir=LR;"]
        for source, targets in facts["package_edges"].items():
            lines += [f'  "{source}" -> "{target}";' for target in targets]
        args.dot.write_text("\n".join([*lines, "}"]) + "\n")
    print(json.dumps({k: v for k, v in facts.items() if k != "package_edges"}, indent=1))


if __name__ == "__main__":
    main()
