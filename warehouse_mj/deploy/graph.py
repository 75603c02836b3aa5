"""An exported policy file: its ONNX graph on onnxruntime and the deploy metadata beside it.

``warehouse_mj_train.export.export_onnx`` writes one self-contained file whose graph maps the
observation groups (``scan`` [batch, 3, 360], ``proprio`` [batch, 4]) to ``action`` [batch, 2] in
the robot's action box, and whose ``metadata_props["warehouse_mj"]`` is JSON of the checkpoint's
metadata plus a ``deploy`` block (``DeploySpec``): what a runner needs to rebuild the observation
from sensor readings. This module reads such a file; it needs onnxruntime (imported when a file
is opened) and neither torch nor MuJoCo.

Exports written before the ``deploy`` block existed still load: their robot parameters are read
from the robot's MJCF (``warehouse_mj.robot.load_robot_spec``, which needs MuJoCo); without MuJoCo
they are refused with a one-line UserError asking for a re-export.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from warehouse_mj.deploy.spec import DEPLOY_KEY, DeploySpec
from warehouse_mj.errors import UserError, one_line
from warehouse_mj.observation import SCAN_STACK

META_KEY = "warehouse_mj"  # the metadata_props entry: JSON of the checkpoint's metadata and the deploy block
ACTION_OUTPUT = "action"


class OnnxGraph:
    """An exported policy's graph: ``run(observation) -> actions``, on onnxruntime's CPU provider.

    One intra-op thread by default: evaluation runs one policy per worker process, and a small
    graph at N <= 64 gains little from threads that the other workers need. Every way a file can
    be unusable is a one-line UserError.
    """

    def __init__(self, path: str | Path, threads: int = 1) -> None:
        import onnxruntime as ort

        path = Path(path)
        if not path.is_file():
            raise UserError(f"no ONNX policy at {path}")
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        options.log_severity_level = 3  # errors only: bad files are reported as UserError below
        try:
            self.session = ort.InferenceSession(str(path), sess_options=options, providers=["CPUExecutionProvider"])
        except Exception as exc:
            raise UserError(f"{path} is not a loadable ONNX model: {one_line(exc)}") from None
        props = self.session.get_modelmeta().custom_metadata_map
        try:
            meta = json.loads(props[META_KEY])
        except (KeyError, ValueError):
            meta = None
        if not isinstance(meta, dict):
            raise UserError(
                f"{path} is not a warehouse-mj policy export (no '{META_KEY}' metadata); "
                "export checkpoints with warehouse_mj_train.export.export_onnx"
            )
        self.path = path
        self.meta: dict[str, Any] = meta
        self.inputs: dict[str, tuple[int, ...]] = {i.name: tuple(i.shape[1:]) for i in self.session.get_inputs()}
        outputs = [o.name for o in self.session.get_outputs()]
        if ACTION_OUTPUT not in outputs:
            raise UserError(f"{path}: the ONNX graph has no '{ACTION_OUTPUT}' output (outputs: {outputs})")
        self.spec = self._deploy_spec()

    def _deploy_spec(self) -> DeploySpec:
        """The recorded deploy block, or (older exports) the robot's MJCF read now."""
        if DEPLOY_KEY in self.meta:
            return DeploySpec.from_dict(self.meta[DEPLOY_KEY], str(self.path))
        try:
            from warehouse_mj.robot import load_robot_spec

            robot = load_robot_spec()
        except ImportError as exc:
            raise UserError(
                f"{self.path} predates the deploy metadata, so its robot parameters come from the robot's MJCF, "
                f"which needs MuJoCo ({one_line(exc, 80)}); re-export it with warehouse_mj_train.export.export_onnx"
            ) from None
        scan_shape = self.inputs.get("scan", ())
        return DeploySpec.from_robot(robot, stack=int(scan_shape[0]) if scan_shape else SCAN_STACK)

    def run(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        """(N, 2) float64 actions for an observation {group: (N, ...)} as the environment gives it."""
        feeds = {}
        for name, shape in self.inputs.items():
            if name not in obs:
                raise UserError(f"policy {self.path.stem} reads observation {name!r}, which the environment lacks")
            array = np.ascontiguousarray(obs[name], dtype=np.float32)
            if array.shape[1:] != shape:
                raise UserError(
                    f"policy {self.path.stem} expects {name} of shape {shape} per environment, "
                    f"the environment gives {array.shape[1:]}"
                )
            feeds[name] = array
        return self.session.run([ACTION_OUTPUT], feeds)[0].astype(np.float64)
