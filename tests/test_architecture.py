"""The import drawing (tools/import_graph.py): no cycles, no two-way package dependency, no training import."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

TOOLS = Path(__file__).resolve().parent.parent / "tools"


def _graph():
    spec = importlib.util.spec_from_file_location("import_graph", TOOLS / "import_graph.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_import_drawing_has_no_cycle_and_no_two_way_dependency():
    facts = _graph().analyse()
    assert facts["modules"] > 50  # the whole package was read
    assert facts["module_level_cycles"] == []
    assert facts["package_cycles"] == []
    assert facts["package_two_way_dependencies"] == []


def test_the_simulation_package_never_imports_the_training_code():
    facts = _graph().analyse()
    assert facts["warehouse_mj_imports_training"] == []
    assert facts["warehouse_mj_imports_training_libraries"] == {}  # no torch, rsl-rl, tensordict, SB3


def test_the_drawing_sees_training_library_imports(tmp_path):
    module = tmp_path / "lazy.py"
    module.write_text("def f():\n    from stable_baselines3 import DDPG\n    import torch.nn\n")
    assert _graph().library_imports(module, ("torch", "stable_baselines3")) == ["stable_baselines3", "torch"]


def test_the_drawing_sees_lazy_imports(tmp_path):
    """A function-level import is a dependency too: the tool must not miss it."""
    graph = _graph()
    modules = graph.project_modules()
    found = graph.imports_of("warehouse_mj.cli.eval", modules["warehouse_mj.cli.eval"], modules)
    assert ("warehouse_mj.evaluation.runner", False) in found


def test_importing_the_package_registers_the_gym_env_cheaply():
    code = (
        "import sys, warehouse_mj, gymnasium\n"
        "assert 'WarehouseNav-v0' in gymnasium.registry\n"
        "heavy = [m for m in ('mujoco', 'numba', 'torch', 'warehouse_mj.env.batched') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
