"""The simulation package never imports the training code: the dependency runs one way only."""

from __future__ import annotations

import ast
from pathlib import Path

import warehouse_mj

TRAINING_PACKAGES = ("warehouse_mj_train", "training")


def imported_names(path: Path) -> list[str]:
    """Modules a file imports: import statements anywhere (lazy ones too) and importlib/__import__ by name."""
    names = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.append(node.module)
        elif isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant):
            func = node.func
            called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if called in ("import_module", "__import__") and isinstance(node.args[0].value, str):
                names.append(node.args[0].value)
    return names


def test_no_module_of_warehouse_mj_imports_the_training_code():
    root = Path(warehouse_mj.__file__).parent
    offenders = {
        str(path.relative_to(root)): name
        for path in sorted(root.rglob("*.py"))
        for name in imported_names(path)
        if name.split(".")[0] in TRAINING_PACKAGES
    }
    assert offenders == {}
    assert imported_names(root / "policies.py")  # the walk sees imports at all
