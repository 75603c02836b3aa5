from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import onnx
import pytest

from warehouse_mj.observation import ObservationSpec

REPO = Path(__file__).parents[2]
BLOCKER = '''
import sys


class _Unimportable:
    """Makes the named top-level packages fail to import, as if they were not installed."""

    blocked = {names!r}

    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in self.blocked:
            raise ModuleNotFoundError(f"No module named {{name!r}} (blocked by this test)", name=name)
        return None


sys.meta_path.insert(0, _Unimportable())
'''


@pytest.fixture
def without(tmp_path) -> Callable[..., dict[str, str]]:
    """``without("torch", ...)``: an environment for subprocesses in which those packages cannot be imported.

    A sitecustomize.py on PYTHONPATH puts an import hook first on sys.meta_path, in the process and
    in every worker process it starts; the worktree's code comes next on the path.
    """

    def environment(*packages: str) -> dict[str, str]:
        site = tmp_path / "blocking_site"
        site.mkdir(exist_ok=True)
        (site / "sitecustomize.py").write_text(BLOCKER.format(names=set(packages)))
        path = [str(site), str(REPO), *filter(None, [os.environ.get("PYTHONPATH")])]
        return {**os.environ, "PYTHONPATH": os.pathsep.join(path)}

    return environment


@pytest.fixture(scope="session")
def exported(robot, tmp_path_factory) -> dict:
    """A small trained-looking actor: its checkpoint and ONNX export (non-trivial weights and normaliser)."""
    return _export(robot, tmp_path_factory.mktemp("deploy_policy"), ObservationSpec())


@pytest.fixture(scope="session")
def exported_wide(robot, tmp_path_factory) -> dict:
    """The same for the method issue's observation: scans 0.3 s apart and the last command in the proprioception."""
    spec = ObservationSpec(scan_spacing_steps=3, last_command=True)
    return _export(robot, tmp_path_factory.mktemp("deploy_policy_wide"), spec)


@pytest.fixture(scope="session")
def exported_drive(robot, tmp_path_factory) -> dict:
    """The transfer issue's observation: the wide one with two periods of drive history."""
    spec = ObservationSpec(scan_spacing_steps=3, last_command=True, drive_history_steps=2)
    return _export(robot, tmp_path_factory.mktemp("deploy_policy_drive"), spec)


def _export(robot, folder: Path, spec: ObservationSpec) -> dict:
    import torch
    from tensordict import TensorDict

    from warehouse_mj_train.checkpoint import save_policy_checkpoint
    from warehouse_mj_train.export import export_onnx
    from warehouse_mj_train.models import ScanModel, default_actor_cfg

    beams = robot.lidar_beams
    groups = {"actor": ["scan", "proprio"]}
    rng = np.random.default_rng(0)

    def obs(n: int) -> TensorDict:
        scan = torch.from_numpy(rng.random((n, spec.scan_stack, beams), dtype=np.float32))
        scale = ([0.3, 0.5, 2.0, 1.5] + [0.5] * spec.proprio_dim)[: spec.proprio_dim]
        proprio = torch.from_numpy((rng.normal(size=(n, spec.proprio_dim)) * scale).astype(np.float32))
        return TensorDict({"scan": scan, "proprio": proprio}, batch_size=[n])

    torch.manual_seed(3)
    cfg = {**default_actor_cfg(), "hidden_dims": [32], "encoder_channels": [4, 8], "encoder_features": 16}
    actor = ScanModel(obs(2), groups, "actor", 2, **{k: v for k, v in cfg.items() if k != "class_name"})
    with torch.no_grad():
        actor.mlp[-1].weight.mul_(10.0)  # commands spread over the box, some near its edges
    actor.train()
    actor.update_normalization(obs(128))
    actor.eval()
    low = [0.0, -robot.max_angular_speed_radps]
    high = [robot.max_linear_speed_mps, robot.max_angular_speed_radps]
    shapes = {"scan": (spec.scan_stack, beams), "proprio": (spec.proprio_dim,)}
    extra = {"observation": spec.to_dict()} if spec != ObservationSpec() else None  # as before the spec existed
    checkpoint = save_policy_checkpoint(folder / "small_policy.pt", actor, cfg, low, high, shapes, extra)
    onnx_path = export_onnx(checkpoint, folder / "small_policy.onnx")
    return {"checkpoint": checkpoint, "onnx": onnx_path, "folder": folder}


@pytest.fixture(scope="session")
def pre_deploy_export(exported) -> Path:
    """The same export without the deploy block, as files written before it existed are."""
    model = onnx.load(str(exported["onnx"]))
    info = json.loads(model.metadata_props[0].value)
    del info["deploy"]
    model.metadata_props[0].value = json.dumps(info)
    path = exported["folder"] / "pre_deploy.onnx"
    path.write_bytes(model.SerializeToString())
    return path
