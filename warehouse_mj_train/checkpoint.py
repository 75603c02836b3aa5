"""Policy checkpoints: rsl-rl's file format plus what it takes to use the actor without the training config.

A checkpoint is ``torch.save`` of the dict rsl-rl's ``OnPolicyRunner.save`` writes::

    {"actor_state_dict": ..., "critic_state_dict": ... (optional here), "iter": int,
     "infos": {"warehouse_mj": META}, ...further rsl-rl state such as "optimizer_state_dict"}

so ``OnPolicyRunner.load`` reads our files and ours read a runner's file saved with
``runner.save(path, infos={"warehouse_mj": policy_metadata(...)})``. ``META`` (plain data only, so
that it loads with ``weights_only=True``) holds::

    format: "warehouse-mj-policy", version: 1
    actor_cfg:    the actor's model config: {"class_name": "warehouse_mj_train.models:ScanModel", **kwargs}
    obs_groups:   the groups the actor reads, in order, e.g. ["scan", "proprio"]
    obs_shapes:   per-environment shapes of those groups, e.g. {"scan": [3, 360], "proprio": [4]}
    num_actions:  2
    action_low, action_high: the action box the actor's mean is squashed into (squash_actions)
    created_with: {"torch": ..., "rsl_rl": ...}
    extra:        free plain-data notes of the caller (training config, seed, iteration, ...)

Loading never unpickles code: ``torch.load(weights_only=True)``, and the model class named in the
file must be an rsl-rl ``MLPModel`` subclass from ``warehouse_mj_train`` or ``rsl_rl``. Every way a
file can be unusable is a one-line ``UserError``.

Files written before the training code was renamed name their classes ``training.models:...``:
``LEGACY_MODULES`` maps that package to ``warehouse_mj_train`` when a file is read (never importing
a package called ``training``), and a ScanModel config of those days, which left ``range_max_m``
to the model's default (the robot's lidar range, then copied into the code), gets the robot's
lidar range from its MJCF.
"""

from __future__ import annotations

import io
import math
import re
import zipfile
from collections.abc import Mapping, Sequence
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import torch
from torch import nn

from warehouse_mj.errors import UserError, one_line
from warehouse_mj.fileio import write_bytes_atomic
from warehouse_mj.robot import load_robot_spec
from warehouse_mj_train.models import ScanModel, squash_actions

if TYPE_CHECKING:
    from warehouse_mj.interface import NavState

META_KEY = "warehouse_mj"
FORMAT = "warehouse-mj-policy"
FORMAT_VERSION = 1
_META_KEYS = ("format", "version", "actor_cfg", "obs_groups", "obs_shapes", "num_actions", "action_low", "action_high")
# Packages a checkpoint may name model classes from: importing any other module named by a file
# would run code the file's author chose.
_MODEL_PACKAGES = ("warehouse_mj_train", "rsl_rl")
# Package names of classes in files written before a rename -> today's name (see the module's docstring).
LEGACY_MODULES = {"training": "warehouse_mj_train"}
_SCAN_MODEL = f"{ScanModel.__module__}:{ScanModel.__qualname__}"


def current_class_name(name: str) -> str:
    """``name`` ("module:Qualname" or "module.Qualname") with a legacy top-level package renamed."""
    top, sep, rest = name.partition(".")
    if ":" in top:  # "package:Class": the package itself is the module
        top, sep, rest = name.partition(":")
    return f"{LEGACY_MODULES[top]}{sep}{rest}" if top in LEGACY_MODULES and sep else name


def _upgrade_legacy(meta: dict[str, Any]) -> None:
    """Bring a file's actor config to today's names, in place (see the module's docstring)."""
    cfg = meta["actor_cfg"]
    if isinstance(cfg.get("class_name"), str):
        cfg["class_name"] = current_class_name(cfg["class_name"])
    dist = cfg.get("distribution_cfg")
    if isinstance(dist, dict) and isinstance(dist.get("class_name"), str):
        dist["class_name"] = current_class_name(dist["class_name"])
    if cfg.get("class_name") == _SCAN_MODEL and "range_max_m" not in cfg:
        cfg["range_max_m"] = load_robot_spec().lidar_range_max_m


def _is_plain(value: object) -> bool:
    """Whether ``value`` is data that ``torch.load(weights_only=True)`` restores (and YAML can hold)."""
    # Exact types: subclasses such as numpy.float64 or torch's TorchVersion (a str) pickle as globals.
    if value is None or type(value) in (bool, int, float, str):
        return True
    if type(value) in (list, tuple):
        return all(_is_plain(v) for v in value)  # type: ignore[union-attr]
    if type(value) is dict:
        return all(type(k) is str and _is_plain(v) for k, v in value.items())  # type: ignore[union-attr]
    return False


def _package_version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "unknown"


def _class_name(cls_or_name: object) -> str:
    """A config's class_name as a "module:Qualname" string (configs may hold the class itself)."""
    if isinstance(cls_or_name, str):
        return current_class_name(cls_or_name)
    if isinstance(cls_or_name, type):
        return f"{cls_or_name.__module__}:{cls_or_name.__qualname__}"
    raise TypeError(f"class_name must be a string or a class, got {cls_or_name!r}")


def policy_metadata(
    model_cfg: Mapping[str, Any],
    action_low: Sequence[float] | np.ndarray,
    action_high: Sequence[float] | np.ndarray,
    obs_shapes: Mapping[str, Sequence[int]],
    obs_groups: Sequence[str] | None = None,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The ``infos["warehouse_mj"]`` entry for a checkpoint (also for ``OnPolicyRunner.save(infos=...)``).

    ``model_cfg`` is the actor's config as given to the runner (``train_cfg["actor"]``, with its
    class_name); ``action_low``/``action_high`` the action box (``env.action_low``, ``env.action_high``);
    ``obs_shapes`` the per-environment shape of each observation group, without the batch axis;
    ``obs_groups`` the groups the actor reads, in the runner's order (default: all of ``obs_shapes``);
    ``extra`` plain-data notes kept with the policy (training config, seed, ...).
    """
    cfg = dict(model_cfg)
    if "class_name" not in cfg:
        raise ValueError(f"model_cfg needs a class_name, e.g. {_SCAN_MODEL!r}")
    cfg["class_name"] = _class_name(cfg["class_name"])
    dist = cfg.get("distribution_cfg")
    if isinstance(dist, Mapping) and "class_name" in dist:
        cfg["distribution_cfg"] = {**dist, "class_name": _class_name(dist["class_name"])}
    low = [float(v) for v in np.asarray(action_low, dtype=np.float64).reshape(-1)]
    high = [float(v) for v in np.asarray(action_high, dtype=np.float64).reshape(-1)]
    if len(low) != len(high) or not low or not all(lo < hi for lo, hi in zip(low, high, strict=True)):
        raise ValueError(f"action box needs low < high per action, got low={low} high={high}")
    if not all(math.isfinite(v) for v in low + high):
        raise ValueError("the action box must be finite: the actor's mean is squashed into it")
    shapes = {str(k): [int(d) for d in v] for k, v in obs_shapes.items()}
    groups = [str(g) for g in (obs_groups if obs_groups is not None else shapes)]
    missing = [g for g in groups if g not in shapes]
    if missing:
        raise ValueError(f"obs_shapes lacks the actor's groups {missing}")
    extra = dict(extra or {})
    for name, value in (("model_cfg", cfg), ("extra", extra)):
        if not _is_plain(value):
            raise TypeError(f"{name} must be plain data (str/int/float/bool/None, lists, dicts) to load safely")
    return {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "actor_cfg": cfg,
        "obs_groups": groups,
        "obs_shapes": {g: shapes[g] for g in groups},
        "num_actions": len(low),
        "action_low": low,
        "action_high": high,
        "created_with": {"torch": str(torch.__version__), "rsl_rl": _package_version("rsl-rl-lib")},
        "extra": extra,
    }


def save_policy_checkpoint(
    path: str | Path,
    actor: nn.Module,
    model_cfg: Mapping[str, Any],
    action_low: Sequence[float] | np.ndarray,
    action_high: Sequence[float] | np.ndarray,
    obs_shapes: Mapping[str, Sequence[int]],
    extra: Mapping[str, Any] | None = None,
    *,
    critic: nn.Module | None = None,
    iteration: int = 0,
    obs_groups: Sequence[str] | None = None,
    training_state: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``actor`` (e.g. ``runner.alg.get_policy()``) as a self-describing checkpoint, atomically; return the path.

    The file is serialised in memory and written through a temporary file and a rename, so an
    interrupted run leaves the previous checkpoint intact. Before writing, the actor is rebuilt
    from the metadata and the state dict loaded into it: a config that does not describe the
    actor fails here (ValueError), not later in evaluation. ``model_cfg`` ... ``extra`` and
    ``obs_groups`` are as in :func:`policy_metadata` (``obs_groups`` defaults to the actor's own
    record of its groups). ``critic``, ``iteration`` (rsl-rl's ``iter``) and ``training_state``
    (further top-level rsl-rl entries such as ``{"optimizer_state_dict": ...}``) make the file
    resumable by ``OnPolicyRunner.load``; a policy needs none of them.
    """
    path = Path(path)
    if obs_groups is None:
        obs_groups = getattr(actor, "input_groups", None) or getattr(actor, "obs_groups", None)
    meta = policy_metadata(model_cfg, action_low, action_high, obs_shapes, obs_groups, extra)
    state = {k: v.detach().cpu() for k, v in actor.state_dict().items()}
    try:
        _load_state(build_actor(meta), state, path)
    except UserError as exc:
        raise ValueError(f"refusing to save {path}: {exc}") from exc
    saved: dict[str, Any] = dict(training_state or {})
    saved["actor_state_dict"] = state
    if critic is not None:
        saved["critic_state_dict"] = {k: v.detach().cpu() for k, v in critic.state_dict().items()}
    saved["iter"] = int(iteration)
    saved["infos"] = {META_KEY: meta}
    buffer = io.BytesIO()
    torch.save(saved, buffer)
    try:  # what load_actor will do: catch anything that only a full unpickle could restore
        torch.load(io.BytesIO(buffer.getvalue()), map_location="cpu", weights_only=True)
    except Exception as exc:
        raise ValueError(f"refusing to save {path}: it would not load with weights_only=True: {one_line(exc)}") from exc
    write_bytes_atomic(path, buffer.getvalue())
    return path


def read_checkpoint(path: str | Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """The checkpoint dict and its validated ``warehouse_mj`` metadata; UserError if unusable."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"no checkpoint at {path}")
    try:
        loaded = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:
        # weights_only refusals, truncated zips, text files (a KeyError!), ...: all "not loadable".
        if "Weights only load failed" in str(exc):
            found = re.search(r"Unsupported global: GLOBAL (\S+)", str(exc))
            what = f" such as {found.group(1)}" if found else ""
            reason = f"it holds Python objects{what}, beyond tensors and plain data; not unpickled, for safety"
        elif not zipfile.is_zipfile(path):
            reason = "it is not a complete file written by torch.save"
        else:
            reason = f"{type(exc).__name__}: {one_line(exc, 120)}"
        raise UserError(f"{path} is not a loadable PyTorch checkpoint ({reason})") from None
    if not isinstance(loaded, dict):
        raise UserError(f"{path} is not a warehouse-mj checkpoint: it holds a {type(loaded).__name__}, not a dict")
    infos = loaded.get("infos")
    meta = infos.get(META_KEY) if isinstance(infos, dict) else None
    if not isinstance(meta, dict):
        raise UserError(
            f"{path} is not a warehouse-mj policy checkpoint: no infos['{META_KEY}'] metadata "
            "(save with warehouse_mj_train.checkpoint.save_policy_checkpoint or runner.save(infos=...))"
        )
    missing = [k for k in _META_KEYS if k not in meta]
    if meta.get("format") != FORMAT:
        raise UserError(f"{path}: unknown checkpoint format {meta.get('format')!r}, expected {FORMAT!r}")
    if missing:
        raise UserError(f"{path}: checkpoint metadata lacks {', '.join(missing)}")
    if not isinstance(meta["version"], int) or meta["version"] > FORMAT_VERSION:
        raise UserError(
            f"{path}: checkpoint format version {meta['version']!r} is newer than this code reads ({FORMAT_VERSION})"
        )
    _check_meta(meta, path)
    _upgrade_legacy(meta)
    if not isinstance(loaded.get("actor_state_dict"), dict):
        raise UserError(f"{path}: checkpoint has no actor_state_dict")
    return loaded, meta


def _check_meta(meta: Mapping[str, Any], path: Path) -> None:
    """The metadata's types, so that later code can trust them; UserError naming the first bad field."""

    def numbers(value: object) -> bool:
        return isinstance(value, list) and all(isinstance(v, int | float) and math.isfinite(v) for v in value)

    groups, shapes, n = meta["obs_groups"], meta["obs_shapes"], meta["num_actions"]
    problem = None
    if not isinstance(meta["actor_cfg"], dict):
        problem = "actor_cfg is not a dict"
    elif not (isinstance(groups, list) and groups and all(isinstance(g, str) for g in groups)):
        problem = "obs_groups is not a list of group names"
    elif not (isinstance(shapes, dict) and all(g in shapes and numbers(shapes[g]) for g in groups)):
        problem = "obs_shapes does not give a shape for every group"
    elif not (isinstance(n, int) and n > 0):
        problem = f"num_actions is {n!r}"
    elif not (numbers(meta["action_low"]) and numbers(meta["action_high"])):
        problem = "the action box is not two lists of finite numbers"
    elif not (len(meta["action_low"]) == len(meta["action_high"]) == n):
        problem = f"the action box does not have {n} entries"
    if problem:
        raise UserError(f"{path}: bad checkpoint metadata: {problem}")


def _resolve_class(name: object, base: type, what: str) -> type:
    """The class a config names, if it is a ``base`` subclass from an allowed package; else UserError."""
    from rsl_rl.utils import resolve_callable

    if not isinstance(name, str) or not name:
        raise UserError(f"{what} class_name must be a non-empty string, got {name!r}")
    name = current_class_name(name)
    if ":" in name or "." in name:
        module = name.split(":")[0] if ":" in name else name.rsplit(".", 1)[0]
        if module.split(".")[0] not in _MODEL_PACKAGES:
            raise UserError(f"{what} class {name!r} is not from {' or '.join(_MODEL_PACKAGES)}: refusing to import it")
    try:
        cls = resolve_callable(name)
    except Exception as exc:
        raise UserError(f"unknown {what} class {name!r}: {one_line(exc)}") from None
    if not (isinstance(cls, type) and issubclass(cls, base)):
        raise UserError(f"{what} class {name!r} is not a {base.__name__}")
    return cls


def build_actor(meta: Mapping[str, Any]) -> nn.Module:
    """A fresh (untrained) actor as the metadata describes it, in eval mode on the CPU."""
    from rsl_rl.models import MLPModel
    from rsl_rl.modules.distribution import Distribution
    from tensordict import TensorDict

    cfg = dict(meta["actor_cfg"])
    cls = _resolve_class(cfg.pop("class_name", None), MLPModel, "model")
    dist = cfg.get("distribution_cfg")
    if isinstance(dist, Mapping):
        _resolve_class(dist.get("class_name"), Distribution, "distribution")
    try:
        groups = list(meta["obs_groups"])
        obs = TensorDict(
            {g: torch.zeros(1, *[int(d) for d in meta["obs_shapes"][g]]) for g in groups},
            batch_size=[1],
        )
        actor = cls(obs, {"actor": groups}, "actor", int(meta["num_actions"]), **cfg)
    except Exception as exc:
        raise UserError(f"cannot build the checkpoint's {cls.__name__} from its config: {one_line(exc)}") from None
    return actor.eval()


def _load_state(actor: nn.Module, state: Mapping[str, Any], path: Path) -> None:
    """Load ``state`` into ``actor``, or one UserError naming what does not match."""
    expected = actor.state_dict()
    missing = [k for k in expected if k not in state]
    unexpected = [k for k in state if k not in expected]
    wrong = [
        f"{k} {tuple(getattr(state[k], 'shape', ()))} in the file, {tuple(v.shape)} by the config"
        for k, v in expected.items()
        if k in state and (not isinstance(state[k], torch.Tensor) or state[k].shape != v.shape)
    ]
    if missing or unexpected or wrong:
        parts = []
        for label, items in (("missing", missing), ("unexpected", unexpected), ("shape mismatch", wrong)):
            if items:
                parts.append(f"{label}: {', '.join(items[:3])}" + (f" (+{len(items) - 3})" if len(items) > 3 else ""))
        raise UserError(f"{path}: actor weights do not fit its model config ({'; '.join(parts)})")
    actor.load_state_dict(dict(state), strict=True)


def load_actor(path: str | Path) -> tuple[nn.Module, dict[str, Any]]:
    """The trained actor (eval mode, CPU) and its metadata from a checkpoint; UserError if unusable."""
    path = Path(path)
    loaded, meta = read_checkpoint(path)
    actor = build_actor(meta)
    _load_state(actor, loaded["actor_state_dict"], path)
    return actor, meta


class TorchPolicy:
    """A checkpoint's actor as an evaluation ``Policy``: deterministic, squashed to the action box, CPU.

    Acts with the distribution's mean (no sampling: evaluation compares policies, not their noise),
    squashed by :func:`warehouse_mj_train.models.squash_actions` into the box recorded in the checkpoint,
    exactly as the training wrapper squashes samples and the ONNX export squashes the mean.
    Registered in pyproject.toml as the ``pt`` entry point of ``warehouse_mj.policy_loaders``:
    ``warehouse_mj.policies.load_policy`` opens ``.pt`` files through it without importing this package.
    """

    def __init__(self, path: str | Path, num_envs: int, threads: int = 1) -> None:
        """``threads``: torch's intra-op threads for this process, one by default as the ONNX policy's.

        Evaluation runs one policy per worker process beside one-thread MuJoCo batches; torch's
        default (a thread per core in every worker) oversubscribed two cores so that a ``.pt``
        policy evaluated about 6 times slower than its ONNX export (200 tuning episodes: 170 s
        against 25 s).
        """
        path = Path(path)
        torch.set_num_threads(threads)
        self.actor, self.meta = load_actor(path)
        self.name = path.stem
        self.num_envs = int(num_envs)
        self.obs_groups: list[str] = list(self.meta["obs_groups"])
        self.obs_shapes = {g: tuple(int(d) for d in s) for g, s in self.meta["obs_shapes"].items()}
        self.action_low = torch.tensor(self.meta["action_low"], dtype=torch.float32)
        self.action_high = torch.tensor(self.meta["action_high"], dtype=torch.float32)
        self.recurrent = bool(getattr(self.actor, "is_recurrent", False))
        # the observation the environment must give it (warehouse_mj.policies.env_config_for); empty: the paper's
        self.observation: dict = dict((self.meta.get("extra") or {}).get("observation") or {})

    def reset(self, done: np.ndarray) -> None:
        """Clear the recurrent state of finished environments; nothing to do for feed-forward actors."""
        if self.recurrent:
            with torch.inference_mode():
                self.actor.reset(torch.as_tensor(np.asarray(done, dtype=bool)))

    def act(self, obs: Mapping[str, np.ndarray], state: NavState | None = None) -> np.ndarray:
        """(N, 2) float64 commands [v, w] for the observations of the N environments (``state`` is not read)."""
        from tensordict import TensorDict

        tensors = {}
        n = None
        for group in self.obs_groups:
            if group not in obs:
                raise UserError(f"policy {self.name} reads observation {group!r}, which the environment lacks")
            array = np.asarray(obs[group])
            if array.shape[1:] != self.obs_shapes[group]:
                raise UserError(
                    f"policy {self.name} expects {group} of shape {self.obs_shapes[group]} per environment, "
                    f"the environment gives {array.shape[1:]}"
                )
            n = array.shape[0] if n is None else n
            tensors[group] = torch.from_numpy(np.ascontiguousarray(array, dtype=np.float32))
        with torch.inference_mode():
            mean = self.actor(TensorDict(tensors, batch_size=[n]))
            actions = squash_actions(mean, self.action_low, self.action_high)
        return actions.numpy().astype(np.float64)
