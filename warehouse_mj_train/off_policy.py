"""The off-policy baselines: Stable-Baselines3's DDPG (the paper's), TD3 and SAC on the binary PPO's environment.

DDPG is the paper's binary baseline; TD3 and SAC, its two successors in SB3, run through the same
loop so that a result of DDPG's can be checked against them on the same experience. What is
shared with the binary PPO (``training/presets/binary.yaml``) and what is each algorithm's own is
set out in ``warehouse_mj_train.off_policy_settings`` and ``warehouse_mj_train.sb3_models``; this
module runs them. The algorithms are SB3's, unmodified (``stable_baselines3.DDPG``, ``TD3`` or
``SAC`` with ``MultiInputPolicy`` and the project's ``ScanFeaturesExtractor``) on ``NavSb3VecEnv``
over one ``WarehouseNavBatch``.

The loop calls the algorithm's ``learn`` for one SB3 rollout at a time (``train_freq`` vectorised steps, then
its gradient steps) with ``reset_num_timesteps=False``, SB3's way to continue training, so that
between two calls the model, its counters and its replay buffer agree; there it checks the
wall-clock budget, writes progress and checkpoints. A callback (``_StepHook``) sees every step:
it updates the proprio normaliser (``sb3_models``) and collects the finished episodes' summaries.

- Budget: ``minutes`` of training wall time (SB3 model and replay buffer updates, environment
  steps, logging, checkpoints), counted across ``--resume`` stretches: each checkpoint records the
  minutes it holds, and a resumed run continues from there (time after a run's last checkpoint
  is lost with the steps it made, as PPO loses iterations); and, when the settings give
  ``env_steps``, that many environment steps, whichever ends first. Both are checked after each
  SB3 rollout, so a run overshoots by at most one (one vectorised step and its gradient steps).
  Both budgets are logged: the minutes and the environment steps (and gradient steps) they bought.
- Progress: one line in ``RUN/progress.jsonl`` (and TensorBoard, ``RUN/tensorboard``) at most every
  ``PROGRESS_EVERY_S`` seconds and at each checkpoint, through the PPO trainer's ``RunLogger``:
  ``iteration`` (SB3 rollouts so far), ``minutes``, ``env_steps``, ``gradient_steps``, the rolling
  success / collision / near-misses over the last 200 episodes (``runlog.rolling_figures``, the
  PPO trainer's), the episodes since the last line, SB3's actor and critic losses (the means of
  the last update before the line), the replay buffer's size, env-steps/s and gradient-steps/s
  since the last line, and the seconds inside the environment's ``step``, collecting and
  updating; ``tools/learning_curve.py`` reads it.
- Checkpoints, every ``checkpoint_minutes`` and at the end, each file written atomically
  (``warehouse_mj.fileio``): ``replay_<env_steps>.npz`` (the replay buffer's filled rows, numpy
  only), ``model_<env_steps>.zip`` (SB3's own format: ``DDPG.load``, ``TD3.load`` or ``SAC.load`` opens it) and last
  ``checkpoint_<env_steps>.json`` (the counters, the elapsed time, the episode counter and the two
  files' names), which is what makes a checkpoint whole: ``--resume`` takes the newest JSON whose
  files exist. Older replay buffers are deleted once a newer checkpoint is whole (they are up to
  1.7 GB each); models and JSONs are small and kept.
- Resume rebuilds the model from the settings, loads its weights and optimiser states with SB3's
  ``set_parameters`` and its other tensors (SAC's learned entropy coefficient) from the same zip
  (tensors only, ``torch.load(weights_only=True)``: no pickled objects are loaded from the run
  folder), restores ``num_timesteps`` and the gradient-step count, refills the replay buffer, and
  continues the episode sequence. Random streams (action noise, minibatch
  sampling) restart from the seed: a resumed run is not bit-identical to an unbroken one.
- At the end, ``RUN/policy.onnx``: the deterministic actor (SAC's: its mean action) through the project's exporter
  (``warehouse_mj_train.export.export_policy_module``), with the same inputs, output and deploy
  metadata as the PPO exports, so ``warehouse-mj eval --policy RUN/policy.onnx`` evaluates it.
"""

from __future__ import annotations

import io
import json
import math
import re
import time
from collections import deque
from collections.abc import Callable
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import DDPG, SAC, TD3
from stable_baselines3.common.buffers import DictReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.save_util import load_from_zip_file, recursive_setattr

from warehouse_mj.errors import UserError, one_line
from warehouse_mj.fileio import open_atomic, write_bytes_atomic, write_text_atomic
from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.runlog import ROLLING_WINDOW, RunLogger, prepare_run_dir, rolling_figures
from warehouse_mj_train.sb3_models import ACTOR_CLASSES, Sb3ActorExport, sb3_policy_kwargs, sync_normalization
from warehouse_mj_train.sb3_vecenv import OBS_GROUPS, NavSb3VecEnv

ONNX_FILE = "policy.onnx"
PROGRESS_EVERY_S = 5.0  # wall seconds between progress lines (and one at every checkpoint)
STATE_FORMAT = "warehouse-mj-ddpg-checkpoint"  # the name from when DDPG was the one algorithm, kept: old runs resume
STATE_VERSION = 1
_STATE = re.compile(r"^checkpoint_(\d+)\.json$")
_BUFFER_ARRAYS = ("actions", "rewards", "dones", "timeouts")


def latest_checkpoint(run_dir: Path) -> tuple[int, Path] | None:
    """(env steps, path) of the newest whole ``checkpoint_<env_steps>.json`` in ``run_dir``, or None.

    Whole: the model and replay buffer files it names exist (a kill while writing a newer
    checkpoint leaves the previous one the newest whole one).
    """
    found = []
    for path in run_dir.glob("checkpoint_*.json"):
        if (match := _STATE.match(path.name)) is None:
            continue
        try:
            state = json.loads(path.read_text())
            whole = (run_dir / state["model"]).is_file() and (run_dir / state["replay_buffer"]).is_file()
        except (OSError, ValueError, KeyError, TypeError):
            whole = False
        if whole:
            found.append((int(match.group(1)), path))
    return max(found) if found else None


_CLASSES: dict[str, type[OffPolicyAlgorithm]] = {"ddpg": DDPG, "td3": TD3, "sac": SAC}


def _own_arguments(algorithm: str, block: dict[str, Any]) -> dict[str, Any]:
    """The arguments of SB3's ``algorithm`` beyond the shared ones: its exploration and target terms."""
    if algorithm == "sac":
        return {"ent_coef": block["ent_coef"], "target_entropy": block["target_entropy"]}
    std = float(block["action_noise_std"])
    own: dict[str, Any] = {
        "action_noise": NormalActionNoise(mean=np.zeros(2), sigma=np.full(2, std)) if std > 0 else None
    }
    if algorithm == "td3":
        own.update(
            policy_delay=int(block["policy_delay"]),
            target_policy_noise=float(block["target_policy_noise"]),
            target_noise_clip=float(block["target_noise_clip"]),
        )
    return own


def build_model(settings: dict[str, Any], env: NavSb3VecEnv) -> OffPolicyAlgorithm:
    """SB3's algorithm for the settings' own block and ``network``, on the CPU, seeded, logging to nothing.

    The logger is SB3's with no outputs: the trainer reads the losses from it after each update
    and writes its own progress lines.
    """
    algorithm = settings["algorithm"]
    d = settings[algorithm]
    model = _CLASSES[algorithm](
        "MultiInputPolicy",
        env,
        learning_rate=float(d["learning_rate"]),
        buffer_size=int(d["buffer_size"]),
        learning_starts=int(d["learning_starts"]),
        batch_size=int(d["batch_size"]),
        tau=float(d["tau"]),
        gamma=float(d["gamma"]),
        train_freq=int(d["train_freq"]),
        gradient_steps=int(d["gradient_steps"]),
        policy_kwargs=sb3_policy_kwargs(settings["network"]),
        seed=int(settings["seed"]),
        device="cpu",
        verbose=0,
        **_own_arguments(algorithm, d),
    )
    model.set_logger(Logger(folder=None, output_formats=[]))
    return model


class _StepHook(BaseCallback):
    """Called by SB3 at every vectorised step: proprio statistics, finished episodes, collection time."""

    def __init__(self, trainer: OffPolicyTrainer) -> None:
        super().__init__(verbose=0)
        self.trainer = trainer
        self._rollout_start = 0.0

    def _on_rollout_start(self) -> None:
        self._rollout_start = time.perf_counter()

    def _on_rollout_end(self) -> None:
        self.trainer.collect_s += time.perf_counter() - self._rollout_start

    def _on_step(self) -> bool:
        policy = self.trainer.model.policy
        proprio = torch.as_tensor(self.locals["new_obs"]["proprio"], dtype=torch.float32)
        policy.actor.features_extractor.update_normalization(proprio)
        sync_normalization(policy)
        for info in self.locals["infos"]:
            if "summary" in info:
                self.trainer.finished.append(info["summary"])
        return True


class OffPolicyTrainer:
    """One off-policy (DDPG, TD3 or SAC) training run in ``run_dir`` (see the module docstring)."""

    def __init__(self, settings: dict[str, Any], run_dir: Path, resume: bool = False) -> None:
        self.settings = settings
        self.run_dir = Path(run_dir)
        prepare_run_dir(self.run_dir, settings, resume)
        torch.set_num_threads(settings["torch_threads"])
        torch.manual_seed(settings["seed"])
        from warehouse_mj.env.batched import WarehouseNavBatch

        state: dict[str, Any] | None = None
        self.checkpoint: Path | None = None
        if resume:
            _remove_stale_temporaries(self.run_dir)
            if (found := latest_checkpoint(self.run_dir)) is not None:
                self.checkpoint = found[1]
                state = _read_state(found[1], settings)
        self.elapsed_s = float(state["elapsed_s"]) if state else 0.0
        self.rollouts = int(state["rollouts"]) if state else 0
        self.episodes_started = int(state["episodes_started"]) if state else 0
        num_envs = settings["envs"]
        first = self.episodes_started
        batch = WarehouseNavBatch(run_settings.env_config(settings), num_envs, first_auto_episode=first + num_envs)
        self.env = NavSb3VecEnv(batch, first_episode=first)
        self.episodes_started = first + num_envs
        self.model = build_model(settings, self.env)
        if state is not None:
            self._restore(state)
        self.recent: deque[dict] = deque(maxlen=ROLLING_WINDOW)  # finished episodes, for the rolling figures
        self.finished: list[dict] = []  # finished since the last progress line (filled by _StepHook)
        self.collect_s = 0.0  # SB3's rollout collection since the last progress line (by _StepHook)

    # ----- counters ----------------------------------------------------------------------------
    @property
    def env_steps(self) -> int:
        """Environment steps so far (SB3's ``num_timesteps``: vectorised steps times envs)."""
        return int(self.model.num_timesteps)

    @property
    def gradient_steps(self) -> int:
        """Gradient steps so far (each: a critic update on a minibatch, the actor's as the algorithm says, Polyak).

        SB3's own counter (``_n_updates``, what it logs as ``train/n_updates``): it has no public accessor.
        """
        return int(self.model._n_updates)

    @property
    def replay_size(self) -> int:
        """Transitions in the replay buffer."""
        return int(self.model.replay_buffer.size() * self.env.num_envs)

    # ----- the loop ----------------------------------------------------------------------------
    def train(
        self,
        on_progress: Callable[[dict[str, Any], OffPolicyTrainer, bool], None] | None = None,
        export: bool = True,
    ) -> Path:
        """Train to ``minutes`` of training time or ``env_steps``, checkpointing; return the last checkpoint.

        ``on_progress(line, trainer, at_checkpoint)`` sees every progress line as written. A run
        whose budget is already spent only exports (from its newest checkpoint).
        """
        settings = self.settings
        budget_s = float(settings["minutes"]) * 60.0
        step_budget = settings.get("env_steps") or math.inf
        every_s = float(settings["checkpoint_minutes"]) * 60.0
        next_checkpoint_s = (math.floor(self.elapsed_s / every_s) + 1) * every_s
        chunk = self.env.num_envs * int(settings[settings["algorithm"]]["train_freq"])
        hook = _StepHook(self)
        logger = RunLogger(self.run_dir, start_iteration=self.rollouts)
        stretch_start, elapsed_before = time.perf_counter(), self.elapsed_s
        self._mark = _Mark(time.perf_counter(), self.env_steps, self.gradient_steps, self.env.seconds_in_step)
        try:
            while self.elapsed_s < budget_s and self.env_steps < step_budget:
                self.model.learn(chunk, callback=hook, log_interval=None, reset_num_timesteps=False)
                self.rollouts += 1
                self.elapsed_s = elapsed_before + (time.perf_counter() - stretch_start)
                spent = self.elapsed_s >= budget_s or self.env_steps >= step_budget
                checkpoint_due = self.elapsed_s >= next_checkpoint_s or spent
                if checkpoint_due or time.perf_counter() - self._mark.time_s >= PROGRESS_EVERY_S:
                    line = self._progress_line()
                    logger.write(self.rollouts, line, self.elapsed_s / 60.0, self.env_steps)
                    if on_progress is not None:
                        on_progress(line, self, checkpoint_due)
                if checkpoint_due:
                    self.checkpoint = self.save()
                    next_checkpoint_s += every_s
        finally:
            logger.close()
        if self.checkpoint is None:
            raise UserError(f"{self.run_dir}: nothing was trained and there is no checkpoint")
        if export:
            self.export(self.run_dir / ONNX_FILE)
        return self.checkpoint

    def _progress_line(self) -> dict[str, Any]:
        """The figures since the previous line (and the rolling ones), and a new mark."""
        now = time.perf_counter()
        mark = self._mark
        wall_s = max(now - mark.time_s, 1e-9)
        finished, self.finished = self.finished, []
        self.episodes_started += len(finished)
        self.recent.extend(finished)
        rolling = rolling_figures(list(self.recent))
        outcomes = [e["outcome"] for e in finished]

        def share(name: str) -> float:
            return outcomes.count(name) / len(outcomes) if outcomes else math.nan

        values = self.model.logger.name_to_value
        losses = {
            "actor": values.get("train/actor_loss", math.nan),
            "critic": values.get("train/critic_loss", math.nan),
        }
        self.model.logger.dump(self.env_steps)  # clears SB3's values (its logger writes nowhere)
        env_steps, gradient_steps = self.env_steps - mark.env_steps, self.gradient_steps - mark.gradient_steps
        env_step_s = self.env.seconds_in_step - mark.env_step_s
        line = {
            "gradient_steps": self.gradient_steps,
            "episode/success": share("success"),
            "episode/collision": share("collision"),
            "episode/timeout": share("timeout"),
            "episode/near_misses": float(np.mean([e["near_misses"] for e in finished])) if finished else math.nan,
            "episode/count": len(finished),
            **{f"rolling/{k}": v for k, v in rolling.items()},
            "replay/size": self.replay_size,
            **{f"loss/{k}": float(v) for k, v in losses.items()},
            "time/env_step_s": env_step_s,
            "time/collect_s": self.collect_s,
            "time/train_s": max(wall_s - self.collect_s, 0.0),
            "perf/env_steps_per_s": env_steps / wall_s,
            "perf/gradient_steps_per_s": gradient_steps / wall_s,
        }
        self.collect_s = 0.0
        self._mark = _Mark(now, self.env_steps, self.gradient_steps, self.env.seconds_in_step)
        return line

    # ----- checkpoints -------------------------------------------------------------------------
    def save(self) -> Path:
        """Write the replay buffer, the SB3 model and last the state JSON (each atomically); return the JSON."""
        steps = self.env_steps
        names = {"model": f"model_{steps}.zip", "replay_buffer": f"replay_{steps}.npz"}
        state = {
            "format": STATE_FORMAT,
            "version": STATE_VERSION,
            "env_steps": steps,
            "gradient_steps": self.gradient_steps,
            "rollouts": self.rollouts,
            "elapsed_s": self.elapsed_s,
            "episodes_started": self.episodes_started + len(self.finished),
            "episode_num": int(self.model._episode_num),
            "replay_size": self.replay_size,
            "settings_fingerprint": run_settings.fingerprint(self.settings),
            "stable_baselines3": version("stable-baselines3"),
            **names,
        }
        path = self.run_dir / f"checkpoint_{steps}.json"
        try:
            with open_atomic(self.run_dir / names["replay_buffer"]) as handle:
                np.savez(handle, **_buffer_arrays(self.model.replay_buffer))
            buffer = io.BytesIO()
            self.model.save(buffer)
            write_bytes_atomic(self.run_dir / names["model"], buffer.getvalue())
            write_text_atomic(path, json.dumps(state, indent=1, sort_keys=True) + "\n")
        except OSError as exc:
            raise UserError(f"cannot write checkpoint {path}: {exc.strerror or one_line(exc)}") from None
        for old in self.run_dir.glob("replay_*.npz"):
            if old.name != names["replay_buffer"]:
                old.unlink(missing_ok=True)
        return path

    def _restore(self, state: dict[str, Any]) -> None:
        """Weights, optimiser states, counters and replay buffer of a checkpoint (``state``, already checked)."""
        assert self.checkpoint is not None
        try:  # the zip read once: its state dicts for set_parameters, its other tensors below
            _, params, tensors = load_from_zip_file(self.run_dir / state["model"], device="cpu", load_data=False)
            self.model.set_parameters(params, exact_match=True, device="cpu")
        except Exception as exc:  # a corrupt zip, other networks: every way is "cannot resume"
            raise UserError(f"{self.run_dir}: cannot resume from {state['model']}: {one_line(exc)}") from None
        self.model.num_timesteps = int(state["env_steps"])
        self.model._n_updates = int(state["gradient_steps"])
        self.model._episode_num = int(state.get("episode_num", 0))
        for name, tensor in (tensors or {}).items():  # SAC's log_ent_coef: set_parameters loads state dicts only
            if tensor is not None:
                recursive_setattr(self.model, f"{name}.data", tensor.data)
        _load_buffer(self.model.replay_buffer, self.run_dir / state["replay_buffer"], int(state["replay_size"]))

    # ----- the deployable policy ---------------------------------------------------------------
    def export(self, onnx_path: Path) -> Path:
        """The deterministic actor as ``onnx_path``, through the project's exporter (see the module docstring)."""
        from warehouse_mj_train.checkpoint import policy_metadata
        from warehouse_mj_train.export import export_policy_module

        env = self.env.env
        low = torch.as_tensor(env.action_low, dtype=torch.float32)
        high = torch.as_tensor(env.action_high, dtype=torch.float32)
        algorithm = self.settings["algorithm"]
        module = Sb3ActorExport(self.model.actor, low, high)
        space = self.env.observation_space
        meta = policy_metadata(
            {
                "class_name": ACTOR_CLASSES[algorithm],
                "features_extractor": "warehouse_mj_train.sb3_models:ScanFeaturesExtractor",
                **self.settings["network"],
            },
            env.action_low,
            env.action_high,
            {g: list(space[g].shape) for g in OBS_GROUPS},
            obs_groups=list(OBS_GROUPS),
            extra={
                "algorithm": algorithm,
                "stable_baselines3": version("stable-baselines3"),
                "settings_fingerprint": run_settings.fingerprint(self.settings),
                "env_steps": self.env_steps,
                "gradient_steps": self.gradient_steps,
                "minutes": round(self.elapsed_s / 60.0, 3),
            },
        )
        assert self.checkpoint is not None
        state = json.loads(self.checkpoint.read_text())
        return export_policy_module(module, meta, onnx_path, self.run_dir / state["model"])

    def close(self) -> None:
        """Release the environments."""
        self.env.close()


class _Mark:
    """Where the previous progress line was: wall time and the counters then."""

    def __init__(self, time_s: float, env_steps: int, gradient_steps: int, env_step_s: float) -> None:
        self.time_s = time_s
        self.env_steps = env_steps
        self.gradient_steps = gradient_steps
        self.env_step_s = env_step_s


def _buffer_arrays(buffer: DictReplayBuffer) -> dict[str, np.ndarray]:
    """The filled rows of SB3's DictReplayBuffer as named arrays (``pos`` and ``full`` as 0-d arrays)."""
    rows = buffer.buffer_size if buffer.full else buffer.pos
    arrays = {f"observations.{k}": v[:rows] for k, v in buffer.observations.items()}
    arrays.update({f"next_observations.{k}": v[:rows] for k, v in buffer.next_observations.items()})
    arrays.update({name: getattr(buffer, name)[:rows] for name in _BUFFER_ARRAYS})
    arrays["pos"] = np.asarray(buffer.pos)
    arrays["full"] = np.asarray(buffer.full)
    return arrays


def _load_buffer(buffer: DictReplayBuffer, path: Path, expected_size: int) -> None:
    """Refill a fresh, preallocated DictReplayBuffer from a ``_buffer_arrays`` file; UserError if it does not fit."""
    try:
        with np.load(path, allow_pickle=False) as data:
            full, pos = bool(data["full"]), int(data["pos"])
            rows = buffer.buffer_size if full else pos
            targets = {f"observations.{k}": v for k, v in buffer.observations.items()}
            targets.update({f"next_observations.{k}": v for k, v in buffer.next_observations.items()})
            targets.update({name: getattr(buffer, name) for name in _BUFFER_ARRAYS})
            if set(targets) | {"pos", "full"} != set(data.files):
                raise ValueError(f"it holds {sorted(data.files)}")
            for name, target in targets.items():
                array = data[name]
                if array.shape != (rows, *target.shape[1:]) or array.dtype != target.dtype:
                    raise ValueError(f"{name} is {array.shape} {array.dtype}, the buffer takes {target[:rows].shape}")
                target[:rows] = array
    except (OSError, ValueError, KeyError) as exc:
        raise UserError(f"{path}: not this run's replay buffer: {one_line(exc)}") from None
    buffer.pos, buffer.full = pos, full
    if buffer.size() * buffer.n_envs != expected_size:
        raise UserError(
            f"{path}: holds {buffer.size() * buffer.n_envs} transitions, its checkpoint says {expected_size}"
        )


def _read_state(path: Path, settings: dict[str, Any]) -> dict[str, Any]:
    """A checkpoint's state JSON, checked to be this run's; UserError otherwise."""
    try:
        state = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise UserError(f"{path} is unreadable: {one_line(exc)}") from None
    if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
        raise UserError(f"{path} is not a warehouse-mj off-policy (DDPG, TD3, SAC) checkpoint")
    if not isinstance(state.get("version"), int) or state["version"] > STATE_VERSION:
        raise UserError(f"{path}: checkpoint version {state.get('version')!r} is newer than this code reads")
    if state.get("settings_fingerprint") != run_settings.fingerprint(settings):
        raise UserError(f"{path} was written by a run with other settings")
    return state


def _remove_stale_temporaries(run_dir: Path) -> None:
    """Delete the temporary files a killed checkpoint left (a replay buffer's can be gigabytes)."""
    for stale in run_dir.glob(".replay_*.npz.*.tmp"):
        stale.unlink(missing_ok=True)


__all__ = ["ONNX_FILE", "OffPolicyTrainer", "build_model", "latest_checkpoint"]
