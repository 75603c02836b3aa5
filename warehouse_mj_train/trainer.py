"""The training loop: rsl-rl's PPO (``NearMissPPO``) on a batch of navigation environments, checkpointed.

The loop is rsl-rl's on-policy loop (``rsl_rl/runners/on_policy_runner.py``) written out, because
the runner's own saving and exporting are unusable here (no project metadata, ``weights_only=False``,
an ONNX export that drops the scan encoder): collect ``rollout_steps`` per environment under
inference mode, compute returns, update. Around it:

- timing: seconds inside the environment's ``step``, collecting (inference and storage included)
  and updating, per iteration; env-steps/s end to end;
- logging: the episodes' success, collision and timeout rates, near-misses per episode, lambda and
  the mean penalty, to TensorBoard (``RUN/tensorboard``) and a progress bar;
- checkpoints: ``RUN/model_<iteration>.pt`` every ``checkpoint_every`` iterations and at the end,
  written atomically by the project's checkpoint code, with the critic, the optimiser, the
  observation normaliser (inside the models), the lambda schedule and the episode counter, so
  that ``resume`` continues from the newest one; the resolved settings in ``RUN/settings.json``;
- at the end, ``RUN/policy.onnx`` by the project's exporter;
- with a ``distill`` block in the settings, a teacher-student stage before the first iteration
  (``warehouse_mj_train.distill``): the actor imitates a ground-truth planner by DAgger, is saved
  as ``RUN/student.pt`` (a policy checkpoint like any other) with the rounds' figures in
  ``RUN/distill.json``, and PPO fine-tunes it, the critic alone for the first
  ``critic_warmup_iterations``. A run killed during the stage starts it again; one killed
  after it loads ``student.pt`` rather than distil twice;
- with a ``curriculum`` block, a success-gated density curriculum
  (``warehouse_mj_train.curriculum``): the batch starts at the first stage's density and is
  built anew at the next one when the stage's episodes open the gate; checkpoints keep the stage.

A run killed at any moment (even ``kill -9``) loses at most the iterations since its last
checkpoint: the files on disk are always whole.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import math
import re
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from warehouse_mj.errors import UserError, one_line
from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.curriculum import CurriculumGate, DensityCurriculum
from warehouse_mj_train.runlog import ROLLING_WINDOW, SETTINGS_FILE, prepare_run_dir, rolling_figures
from warehouse_mj_train.vecenv import OBS_GROUPS, NavVecEnv

__all__ = ["ONNX_FILE", "SETTINGS_FILE", "IterationStats", "Trainer", "latest_checkpoint"]

ONNX_FILE = "policy.onnx"
# Torch threads of the rollout's inference; the update uses the preset's ``torch_threads``.
ROLLOUT_TORCH_THREADS = 1
_CHECKPOINT = re.compile(r"^model_(\d+)\.pt$")


@dataclass
class IterationStats:
    """What one iteration measured."""

    iteration: int
    env_steps: int
    env_step_s: float  # inside NavBatch.step
    collect_s: float  # the rollout: inference, stepping, storage
    update_s: float  # returns and the PPO update
    episodes: int
    success: float
    collision: float
    timeout: float
    near_misses: float
    near_miss_lambda: float
    mean_penalty: float
    learning_rate: float  # PPO's step size after the update (constant unless ppo.schedule is adaptive)
    losses: dict[str, float] = field(default_factory=dict)
    curriculum_stage: int | None = None  # the density curriculum's stage this iteration trained at

    @property
    def wall_s(self) -> float:
        """The iteration's wall time."""
        return self.collect_s + self.update_s


def latest_checkpoint(run_dir: Path) -> tuple[int, Path] | None:
    """(iteration, path) of the newest ``model_<iteration>.pt`` in ``run_dir``, or None."""
    found = [(int(m.group(1)), p) for p in run_dir.glob("model_*.pt") if (m := _CHECKPOINT.match(p.name))]
    return max(found) if found else None


class Trainer:
    """One training run in ``run_dir`` (see the module docstring)."""

    def __init__(self, settings: dict[str, Any], run_dir: Path, resume: bool = False, processes: int = 1) -> None:
        """``processes`` > 1 steps the environments in that many worker processes (``ParallelNavBatch``).

        It is how the run executes, not what it learns: the episodes, and so the losses, are
        the same with any number of processes, and a run may resume with another.
        """
        self.settings = settings
        self.run_dir = Path(run_dir)
        self._prepare_run_dir(resume)
        torch.set_num_threads(settings["torch_threads"])
        torch.manual_seed(settings["seed"])
        from warehouse_mj_train.ppo import NearMissPPO

        self.start_iteration = 0
        self.episodes_started = 0
        loaded = None
        if resume and (found := latest_checkpoint(self.run_dir)) is not None:
            from warehouse_mj_train.checkpoint import read_checkpoint

            loaded, _ = read_checkpoint(found[1])
            self.start_iteration = int(loaded["iter"]) + 1
            self.episodes_started = int(loaded.get("trainer_state", {}).get("episodes_started", 0))
        self.processes = processes
        self.curriculum: CurriculumGate | None = None
        if "curriculum" in settings:
            stage = int(loaded.get("trainer_state", {}).get("curriculum_stage", 0)) if loaded is not None else 0
            curriculum = DensityCurriculum.from_dict(settings["curriculum"], settings["env"], "curriculum")
            self.curriculum = CurriculumGate(curriculum, stage)
        self.env = self._start_batch()
        self.train_cfg = run_settings.rsl_rl_config(settings)
        with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints both networks
            self.alg: NearMissPPO = NearMissPPO.construct_algorithm(
                self.env.get_observations(), self.env, self.train_cfg, "cpu"
            )
        if loaded is not None:
            self._load_state(loaded, f"{self.run_dir}: cannot resume from its checkpoint")
        self.recent: deque[dict] = deque(maxlen=ROLLING_WINDOW)  # finished episodes, for the progress figures
        self.distill_cfg = None
        if "distill" in settings:
            from warehouse_mj_train.distill import DistillConfig

            self.distill_cfg = DistillConfig.from_dict(settings["distill"], "distill")

    def _load_state(self, loaded: dict[str, Any], failure: str) -> None:
        """Restore a checkpoint dict's networks and optimisers; UserError ``failure: why`` if they do not fit."""
        try:
            self.alg.load(loaded, None, strict=True)
        except (RuntimeError, ValueError, KeyError) as exc:
            raise UserError(f"{failure}: {one_line(exc)}") from None

    def load_weights(self, path: str | Path) -> None:
        """Continue from another run's checkpoint: its networks, optimisers and lambda, not its iteration.

        What ``bench --train --train-checkpoint`` times: a trained policy's workload (long
        episodes, few resets) rather than a fresh run's first iterations.
        """
        from warehouse_mj_train.checkpoint import read_checkpoint

        loaded, _ = read_checkpoint(path)
        self._load_state(loaded, f"{path} does not fit the {self.settings['preset']} preset's networks")

    def _start_batch(self) -> NavVecEnv:
        """The environments at the run's density (the curriculum stage's, with one), their episodes started.

        One process by default: on two cores worker processes gain nothing (bench --train
        --processes). The episodes continue the run's sequence (a resumed run, a new stage)
        instead of replaying its first ones.
        """
        from warehouse_mj.env.batched import WarehouseNavBatch
        from warehouse_mj.env.parallel import ParallelNavBatch

        config = run_settings.env_config(self.settings)
        if self.curriculum is not None:
            config = dataclasses.replace(config, density=self.curriculum.density)
        num_envs = self.settings["envs"]
        first = self.episodes_started
        if self.processes > 1:
            batch = ParallelNavBatch(config, num_envs, workers=self.processes, first_auto_episode=first + num_envs)
        else:
            batch = WarehouseNavBatch(config, num_envs, first_auto_episode=first + num_envs)
        try:
            batch.warm_route_planners()  # the first rollouts' resets would compute them one by one
            batch.reset(np.arange(first, first + num_envs))
        except BaseException:
            batch.close()
            raise
        self.episodes_started = first + num_envs
        return NavVecEnv(batch, reset=False)

    def _next_stage(self) -> None:
        """Move the curriculum on: a new batch at the next density; the old one's episodes under way are dropped."""
        self.curriculum.advance()
        self.env.close()
        self.env = self._start_batch()
        self.recent.clear()  # the rolling figures describe the density trained now

    # ----- the run folder --------------------------------------------------------------------
    def _prepare_run_dir(self, resume: bool) -> None:
        """Create the folder, or check that a resumed one was made with these settings."""
        prepare_run_dir(self.run_dir, self.settings, resume)

    # ----- the loop --------------------------------------------------------------------------
    def iteration(self, index: int) -> IterationStats:
        """Collect one rollout and update the policy once."""
        alg, env = self.alg, self.env
        steps = self.train_cfg["num_steps_per_env"]
        finished: list[dict] = []
        env_step_s = 0.0
        start = time.perf_counter()
        obs = env.get_observations()
        # The rollout's inference (one batch of N observations a step) runs on one torch thread:
        # a second one only hands work over, then spins on a core MuJoCo's threads need for the
        # physics that follows (bench --train: the environment ran at 0.6 of its own rate).
        torch.set_num_threads(ROLLOUT_TORCH_THREADS)
        try:
            with torch.inference_mode():
                for _ in range(steps):
                    actions = alg.act(obs)
                    before = time.perf_counter()
                    obs, rewards, dones, extras = env.step(actions)
                    env_step_s += time.perf_counter() - before
                    alg.process_env_step(obs, rewards, dones, extras)
                    finished += extras.get("episodes", [])
                collect_s = time.perf_counter() - start
                start = time.perf_counter()
                alg.compute_returns(obs)
        finally:
            torch.set_num_threads(self.settings["torch_threads"])
        if self.distill_cfg is not None:  # a distilled actor waits for the critic to learn its values
            warming_up = index < self.distill_cfg.critic_warmup_iterations
            for parameter in alg.actor.parameters():
                parameter.requires_grad_(not warming_up)
        losses = alg.update()
        update_s = time.perf_counter() - start
        self.episodes_started += len(finished)
        self.recent.extend(finished)
        outcomes = [e["outcome"] for e in finished]
        count = len(finished)

        def share(name: str) -> float:
            return outcomes.count(name) / count if count else math.nan

        stage = None
        if self.curriculum is not None:
            stage = self.curriculum.stage
            if self.curriculum.record(finished):
                self._next_stage()  # the next iteration trains at the next density
        return IterationStats(
            iteration=index,
            env_steps=steps * env.num_envs,
            env_step_s=env_step_s,
            collect_s=collect_s,
            update_s=update_s,
            episodes=count,
            success=share("success"),
            collision=share("collision"),
            timeout=share("timeout"),
            near_misses=float(np.mean([e["near_misses"] for e in finished])) if count else math.nan,
            near_miss_lambda=float(losses.pop("near_miss_lambda")),
            mean_penalty=float(losses.pop("near_miss_penalty")),
            learning_rate=float(alg.learning_rate),
            losses=losses,
            curriculum_stage=stage,
        )

    def rolling(self) -> dict[str, float]:
        """Success, collision and near-misses per episode over the last 200 finished episodes.

        Also the collision rate split by what was hit and with the robot moving
        (``warehouse_mj_train.runlog.rolling_figures``, shared with the DDPG baseline).
        """
        return rolling_figures(list(self.recent))

    def train(
        self,
        iterations: int,
        checkpoint_every: int,
        on_iteration: Callable[[IterationStats, Trainer], None] | None = None,
        export: bool = True,
        on_round: Callable[[dict], None] | None = None,
        on_stage_end: Callable[[float], None] | None = None,
    ) -> Path:
        """Run up to iteration ``iterations`` (a total: a resumed run does what is left); return the last checkpoint.

        ``on_stage_end`` is called when a preset's distillation stage is done, before PPO starts,
        with the minutes the stage took outside this stretch: 0 when it ran now, its logged minutes
        when its ``student.pt`` was loaded (an earlier stretch of the run, or another run's student
        copied in, as binary_student's ablation does). The run log adds them, so that
        progress.jsonl's minutes always count the stage.
        """
        last = None
        if self.distill_cfg is not None and self.start_iteration == 0:
            earlier_minutes = self.student(on_round)
            if on_stage_end is not None:
                on_stage_end(earlier_minutes)
        if self.distill_cfg is not None and self.distill_cfg.anchor_learning_rate > 0:
            self.alg.anchor(self._distilled_student(), self.distill_cfg.anchor_learning_rate)
        self.alg.train_mode()
        for index in range(self.start_iteration, iterations):
            stats = self.iteration(index)
            if on_iteration is not None:
                on_iteration(stats, self)
            if (index + 1) % checkpoint_every == 0 or index == iterations - 1:
                last = self.save(index)
        if last is None:  # nothing left to do: the newest checkpoint is the result
            found = latest_checkpoint(self.run_dir)
            if found is None:
                raise UserError(f"{self.run_dir}: no iterations to run and no checkpoint")
            last = found[1]
        if export:
            from warehouse_mj_train.export import export_onnx

            export_onnx(last, self.run_dir / ONNX_FILE)
        return last

    def student(self, on_round: Callable[[dict], None] | None = None) -> float:
        """The distilled actor: loaded from ``RUN/student.pt`` if the stage ran before, else distilled and saved.

        Returns the minutes of a stage that ran before (from its ``distill.json``; 0 without one),
        or 0 when it ran now.
        """
        import json

        from warehouse_mj.fileio import write_text_atomic
        from warehouse_mj_train.distill import LOG_FILE, STUDENT_FILE, distill, logged_minutes, set_action_std

        path = self.run_dir / STUDENT_FILE
        actor = self.alg.actor
        if path.is_file():
            self._load_student(actor)
            set_action_std(actor, self.distill_cfg.finetune_std)  # this run's exploration, not the file's
            return logged_minutes(self.run_dir / LOG_FILE)
        rounds = distill(self.env.env, actor, self.distill_cfg, self.settings["seed"], on_round)
        self.episodes_started += sum(r["episodes"] for r in rounds)
        self.env.resync()  # the stage stepped the batch itself
        write_text_atomic(self.run_dir / LOG_FILE, json.dumps(rounds, indent=1) + "\n")
        self._write_checkpoint(path, 0, {"stage": "distilled"}, training=False)
        return 0.0

    def _distilled_student(self) -> torch.nn.Module:
        """The actor as the distillation stage left it: ``RUN/student.pt`` in a copy of the run's actor."""
        import copy

        from warehouse_mj_train.distill import STUDENT_FILE

        if not (self.run_dir / STUDENT_FILE).is_file():
            raise UserError(
                f"{self.run_dir / STUDENT_FILE}: distill.anchor_learning_rate needs the run's distilled student, "
                "and it is gone"
            )
        student = copy.deepcopy(self.alg.actor)
        self._load_student(student)
        return student

    def _load_student(self, actor: torch.nn.Module) -> None:
        """``RUN/student.pt``'s actor weights into ``actor``; a one-line UserError if they do not fit."""
        from warehouse_mj_train.checkpoint import read_checkpoint
        from warehouse_mj_train.distill import STUDENT_FILE

        path = self.run_dir / STUDENT_FILE
        loaded, _ = read_checkpoint(path)
        try:
            actor.load_state_dict(loaded["actor_state_dict"], strict=True)
        except (RuntimeError, KeyError) as exc:
            raise UserError(f"{path}: does not fit this run's actor: {one_line(exc)}") from None

    def save(self, index: int) -> Path:
        """Write ``model_<index>.pt`` atomically (policy metadata, critic, optimiser, lambda, episode counter)."""
        return self._write_checkpoint(self.run_dir / f"model_{index}.pt", index, {"iteration": index}, training=True)

    def _write_checkpoint(self, path: Path, index: int, extra: dict[str, Any], training: bool) -> Path:
        """The actor with its metadata, atomically; with ``training`` also the critic and the optimiser's state."""
        from warehouse_mj_train.checkpoint import save_policy_checkpoint

        alg = self.alg
        state = None
        if training:
            state = alg.save()
            # the actor and critic weights are written by save_policy_checkpoint itself, with the metadata
            del state["actor_state_dict"], state["critic_state_dict"]
            state["trainer_state"] = {"episodes_started": int(self.episodes_started)}
            if self.curriculum is not None:
                state["trainer_state"]["curriculum_stage"] = self.curriculum.stage
        obs = self.env.get_observations()
        shapes = {group: list(obs[group].shape[1:]) for group in OBS_GROUPS}
        try:
            save_policy_checkpoint(
                path,
                alg.get_policy(),
                self.settings["actor"],
                self.env.env.action_low,
                self.env.env.action_high,
                shapes,
                extra={
                    "settings_fingerprint": run_settings.fingerprint(self.settings),
                    "observation": self.env.env.observation_spec.to_dict(),  # what the export's runner rebuilds
                    **extra,
                },
                critic=alg.critic if training else None,
                iteration=index,
                training_state=state,
            )
        except OSError as exc:
            raise UserError(f"cannot write checkpoint {path}: {exc.strerror or one_line(exc)}") from None
        return path

    def close(self) -> None:
        """Release the environments."""
        self.env.close()
