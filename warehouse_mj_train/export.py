"""ONNX export of a checkpoint's whole deterministic actor, for the torch-free deploy side.

rsl-rl's own ``as_onnx`` exporters copy only the normaliser and the MLP, and would silently drop
the scan encoder; ``export_onnx`` instead exports :meth:`warehouse_mj_train.models.ScanModel.export_module`:
circular conv encoder, proprio normaliser, MLP, mean and :func:`warehouse_mj_train.models.squash_actions`,
so the graph maps ``scan`` [batch, 3, 360] and ``proprio`` [batch, 4] straight to ``action``
[batch, 2] in the robot's action box. The batch axis is dynamic. Weights are embedded (no
``.onnx.data`` side file: the model is a few hundred KB), so the export is one file written
atomically. The model's ``metadata_props["warehouse_mj"]`` holds the checkpoint's metadata and a
``deploy`` block (``warehouse_mj.deploy.spec.DeploySpec``: the lidar's beam layout and ranges, the
scan stack depth, the speed limits and the action box, from the robot's MJCF at export time), which
is what ``warehouse_mj.deploy.PolicyRunner`` rebuilds the observation from on a robot.

``export_policy_module`` is the one export path: the PPO checkpoints' ``export_onnx`` and the DDPG
baseline's exporter (``warehouse_mj_train.off_policy``) both hand it a deployment module and its
metadata, so every ``policy.onnx`` has the same inputs, output, metadata and checks.

Importing this module costs nothing heavy: torch is imported by the exporters.
"""

from __future__ import annotations

import json
import logging
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from warehouse_mj.deploy.graph import ACTION_OUTPUT, META_KEY
from warehouse_mj.deploy.spec import DEPLOY_KEY, DeploySpec
from warehouse_mj.errors import UserError
from warehouse_mj.fileio import write_bytes_atomic
from warehouse_mj.observation import ObservationSpec

if TYPE_CHECKING:
    from warehouse_mj.robot import RobotSpec

OPSET = 18
_VERIFY_TOLERANCE = 1e-4  # onnxruntime vs torch on random inputs, in action units


def export_onnx(checkpoint_path: str | Path, onnx_path: str | Path, robot: RobotSpec | None = None) -> Path:
    """Export the checkpoint's deterministic, squashed actor to one self-contained ONNX file.

    ``robot`` (default: the robot's MJCF) gives the deploy block; a checkpoint whose observation
    does not fit that robot (scan beams, lidar range) is refused with a UserError. The graph is
    checked against the torch model on random inputs (two batch sizes) before the file is
    written; a mismatch is an exporter bug and raises RuntimeError. A stale ``<onnx_path>.data``
    from another exporter is left alone: the new file does not refer to it.
    """
    import torch

    from warehouse_mj_train.checkpoint import load_actor

    checkpoint_path = Path(checkpoint_path)
    actor, meta = load_actor(checkpoint_path)
    if not hasattr(actor, "export_module"):
        raise UserError(f"{checkpoint_path}: a {type(actor).__name__} actor has no ONNX export (ScanModel has)")
    module = actor.export_module(
        torch.tensor(meta["action_low"], dtype=torch.float32), torch.tensor(meta["action_high"], dtype=torch.float32)
    )
    return export_policy_module(module, meta, onnx_path, checkpoint_path, robot)


def export_policy_module(
    module: Any,
    meta: Mapping[str, Any],
    onnx_path: str | Path,
    source: str | Path,
    robot: RobotSpec | None = None,
) -> Path:
    """Export a deterministic actor module to one ONNX file: the one path every trainer's export takes.

    ``module`` is a deployment copy in eval mode on the CPU with ``forward(scan, *groups_1d) ->
    action`` already in the action box, ``get_dummy_inputs()`` and ``input_names`` (as
    ``ScanModelExport`` and the DDPG baseline's ``Sb3ActorExport``); ``meta`` is its policy
    metadata (``warehouse_mj_train.checkpoint.policy_metadata``), written into the file with the
    robot's deploy block; ``source`` is the file it was exported from (a checkpoint: errors name
    it, the metadata keeps its name).
    The observation is checked against the robot, the graph against the module, and the file is
    written atomically (see ``export_onnx``).
    """
    import torch
    from torch.export import Dim

    from warehouse_mj.robot import load_robot_spec

    onnx_path = Path(onnx_path)
    deploy = _deploy_spec(robot or load_robot_spec(), meta, source)
    dummy = module.get_dummy_inputs()
    batch = Dim("batch")
    # forward(scan, *groups_1d): the dynamic shapes mirror that (tensor, tuple-of-tensors) structure.
    dynamic_shapes = ({0: batch}, tuple({0: batch} for _ in dummy[1:]))
    onnx_logger = logging.getLogger("torch.onnx")
    level = onnx_logger.level
    onnx_logger.setLevel(logging.ERROR)  # "torchvision is not installed" and other chatter
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            program = torch.onnx.export(
                module,
                dummy,
                None,
                input_names=module.input_names,
                output_names=[ACTION_OUTPUT],
                dynamic_shapes=dynamic_shapes,
                opset_version=OPSET,
                dynamo=True,
                verbose=False,
            )
    finally:
        onnx_logger.setLevel(level)
    proto = program.model_proto
    info = {
        **meta,
        "source_checkpoint": Path(source).name,
        "inputs": module.input_names,
        "output": ACTION_OUTPUT,
        DEPLOY_KEY: deploy.to_dict(),
    }
    entry = proto.metadata_props.add()
    entry.key, entry.value = META_KEY, json.dumps(info, sort_keys=True)
    data = proto.SerializeToString()
    _verify(data, module, meta)
    write_bytes_atomic(onnx_path, data)
    return onnx_path


def _verify(data: bytes, module: Any, meta: Mapping[str, Any]) -> None:
    """Run the serialised graph in onnxruntime and compare with the torch module."""
    import onnxruntime as ort
    import torch

    session = ort.InferenceSession(data, providers=["CPUExecutionProvider"])
    generator = torch.Generator().manual_seed(0)
    for n in (1, 5):
        inputs = [torch.rand(n, *t.shape[1:], generator=generator) for t in module.get_dummy_inputs()]
        with torch.inference_mode():
            expected = module(*inputs).numpy()
        got = session.run([ACTION_OUTPUT], {k: v.numpy() for k, v in zip(module.input_names, inputs, strict=True)})[0]
        if got.shape != (n, meta["num_actions"]) or not np.allclose(got, expected, atol=_VERIFY_TOLERANCE, rtol=0):
            raise RuntimeError(f"ONNX export does not reproduce the torch actor (batch {n}); not writing it")


def _deploy_spec(robot: RobotSpec, meta: Mapping[str, Any], checkpoint_path: Path | str) -> DeploySpec:
    """The robot's deploy block, after checking that the checkpoint's observation is the one it makes."""
    shapes = {g: [int(d) for d in s] for g, s in meta["obs_shapes"].items()}
    scan_shape = shapes.get("scan", [])
    recorded = (meta.get("extra") or {}).get("observation")
    if recorded is None:  # checkpoints before it: the paper's observation, at the actor's own stack depth
        recorded = {"scan_stack": scan_shape[0]} if len(scan_shape) == 2 and scan_shape[0] > 0 else {}
    observation = ObservationSpec.from_dict(recorded, f"{checkpoint_path}: metadata")
    expected = {"scan": [observation.scan_stack, robot.lidar_beams], "proprio": [observation.proprio_dim]}
    if shapes != expected:
        raise UserError(
            f"{checkpoint_path}: the actor reads {shapes}; the deploy runner builds {expected} from the robot's "
            f"sensors for the observation {observation.to_dict()}"
        )
    range_max_m = meta["actor_cfg"].get("range_max_m", robot.lidar_range_max_m)
    if range_max_m != robot.lidar_range_max_m:
        raise UserError(
            f"{checkpoint_path}: the actor was built for a {range_max_m} m scan range, "
            f"the robot's lidar reaches {robot.lidar_range_max_m} m"
        )
    return DeploySpec.from_robot(robot, observation=observation)
