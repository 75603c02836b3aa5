"""ONNX export of a checkpoint's whole deterministic actor, and the ONNX file as an evaluation ``Policy``.

rsl-rl's own ``as_onnx`` exporters copy only the normaliser and the MLP, and would silently drop
the scan encoder; ``export_onnx`` instead exports :meth:`training.models.ScanModel.export_module`:
circular conv encoder, proprio normaliser, MLP, mean and :func:`training.models.squash_actions`,
so the graph maps ``scan`` [batch, 3, 360] and ``proprio`` [batch, 4] straight to ``action``
[batch, 2] in the robot's action box. The batch axis is dynamic. Weights are embedded (no
``.onnx.data`` side file: the model is a few hundred KB), so the export is one file written
atomically, and the checkpoint's metadata travels in the model's ``metadata_props``.

Importing this module costs nothing heavy: torch is imported by ``export_onnx`` and onnxruntime
by ``OnnxPolicy``, so evaluating an ONNX policy never loads torch.
"""

from __future__ import annotations

import json
import logging
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from warehouse_mj.errors import UserError
from warehouse_mj.fileio import write_bytes_atomic

META_KEY = "warehouse_mj"  # the metadata_props entry: JSON of the checkpoint's metadata
OPSET = 18
_VERIFY_TOLERANCE = 1e-4  # onnxruntime vs torch on random inputs, in action units


def _one_line(text: object, limit: int = 200) -> str:
    """Collapse an exception message to one short line."""
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."


def export_onnx(checkpoint_path: str | Path, onnx_path: str | Path) -> Path:
    """Export the checkpoint's deterministic, squashed actor to one self-contained ONNX file.

    The graph is checked against the torch model on random inputs (two batch sizes) before the
    file is written; a mismatch is an exporter bug and raises RuntimeError. A stale
    ``<onnx_path>.data`` from another exporter is left alone: the new file does not refer to it.
    """
    import torch
    from torch.export import Dim

    from training.checkpoint import load_actor

    checkpoint_path, onnx_path = Path(checkpoint_path), Path(onnx_path)
    actor, meta = load_actor(checkpoint_path)
    if not hasattr(actor, "export_module"):
        raise UserError(f"{checkpoint_path}: a {type(actor).__name__} actor has no ONNX export (ScanModel has)")
    module = actor.export_module(
        torch.tensor(meta["action_low"], dtype=torch.float32), torch.tensor(meta["action_high"], dtype=torch.float32)
    )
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
                output_names=["action"],
                dynamic_shapes=dynamic_shapes,
                opset_version=OPSET,
                dynamo=True,
                verbose=False,
            )
    finally:
        onnx_logger.setLevel(level)
    proto = program.model_proto
    info = {**meta, "source_checkpoint": checkpoint_path.name, "inputs": module.input_names, "output": "action"}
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
        got = session.run(["action"], {k: v.numpy() for k, v in zip(module.input_names, inputs, strict=True)})[0]
        if got.shape != (n, meta["num_actions"]) or not np.allclose(got, expected, atol=_VERIFY_TOLERANCE, rtol=0):
            raise RuntimeError(f"ONNX export does not reproduce the torch actor (batch {n}); not writing it")


class OnnxPolicy:
    """An exported policy (``export_onnx``) as an evaluation ``Policy``, on onnxruntime's CPU provider.

    One intra-op thread by default: evaluation runs one policy per worker process, and a small
    graph at N <= 64 gains little from threads that the other workers need.
    """

    def __init__(self, path: str | Path, num_envs: int, threads: int = 1) -> None:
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
            raise UserError(f"{path} is not a loadable ONNX model: {_one_line(exc)}") from None
        props = self.session.get_modelmeta().custom_metadata_map
        try:
            self.meta: dict[str, Any] = json.loads(props[META_KEY])
        except (KeyError, ValueError):
            raise UserError(
                f"{path} is not a warehouse-mj policy export (no '{META_KEY}' metadata); "
                "export checkpoints with training.export.export_onnx"
            ) from None
        self.name = path.stem
        self.num_envs = int(num_envs)
        self.inputs = {i.name: tuple(i.shape[1:]) for i in self.session.get_inputs()}
        outputs = [o.name for o in self.session.get_outputs()]
        if "action" not in outputs:
            raise UserError(f"{path}: the ONNX graph has no 'action' output (outputs: {outputs})")

    def reset(self, done: np.ndarray) -> None:
        """Nothing to reset: exported actors are feed-forward."""

    def act(self, obs: Mapping[str, np.ndarray]) -> np.ndarray:
        """(N, 2) float64 commands [v, w] for the observations of the N environments."""
        feeds = {}
        for name, shape in self.inputs.items():
            if name not in obs:
                raise UserError(f"policy {self.name} reads observation {name!r}, which the environment lacks")
            array = np.ascontiguousarray(obs[name], dtype=np.float32)
            if array.shape[1:] != shape:
                raise UserError(
                    f"policy {self.name} expects {name} of shape {shape} per environment, "
                    f"the environment gives {array.shape[1:]}"
                )
            feeds[name] = array
        return self.session.run(["action"], feeds)[0].astype(np.float64)
