"""Teacher and student: the lidar actor imitates a planner that reads ground truth, by DAgger.

The method issue's route to a learned policy that beats DWA: a privileged teacher (the planner
``privileged_dwa``, which checks DWA's command against the true people and AGVs predicted ahead)
labels every state the student meets, and the student (the run's own actor, lidar and
proprioception only) regresses onto the labels; then near-miss PPO fine-tunes it
(``warehouse_mj_train.trainer``), the paper's method as the last stage.

Round 0 lets the teacher drive (behaviour cloning); in rounds 1.. the student drives and the
teacher labels what it would have done in the student's states (DAgger, Ross et al. 2011), so the
student learns to recover from its own mistakes. The samples of all rounds are kept and the
student is trained on the whole set after each round.

Why weights: the teacher's command equals DWA's in about 95% of states; its safety lies in the
rare states where DWA's proposal conflicts with a predicted person or AGV and the teacher brakes
or turns (``PrivilegedDWAPolicy.last_conflict``). Plain regression averages those away (the
issue's probe reproduced a median 4% of each correction), so those samples weigh
``override_weight`` times as much.

The loss is in the squashed action space the robot receives: ``tanh(mean)`` against the label
mapped to [-1, 1] per command (``squash_actions`` inverted linearly), so a braking label (v = 0,
the box's edge) is a target the network can approach without an infinite pre-tanh value.

Settings (``distill`` in a preset; every key optional): ``teacher`` (a planner name:
``privileged_dwa``, or ``tracked_dwa``, the same check against people and AGVs tracked from the
lidar, which reads nothing the student lacks), ``teacher_settings`` (their config fields for this recipe),
``rounds`` (DAgger rounds after round 0), ``steps_per_round`` (control steps per environment per
round), ``epochs`` (passes over the whole set after each round), ``batch_size``, ``learning_rate``,
``override_weight``, ``finetune_std`` (the actor's Gaussian std when PPO takes over: exploration
around the imitation rather than the preset's initial 0.6) and ``critic_warmup_iterations`` (PPO
iterations in which only the critic learns: a fresh critic's advantages would otherwise pull the
student away from what it imitated) and ``anchor_learning_rate`` (0 by default: how fast PPO
fine-tuning is pulled back towards the distilled student after each update, ``NearMissPPO.anchor``;
issue 23 measured that the PPO stage is what loses the reality gap, 45.5% to 13.1%, while the
student it starts from keeps it).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict

from warehouse_mj.errors import UserError
from warehouse_mj.validation import refuse_unknown_keys

STUDENT_FILE = "student.pt"  # the distilled actor, before PPO: what resume loads when no model_<i>.pt exists
OUTCOMES = ("success", "collision", "timeout")
LOG_FILE = "distill.json"  # per round: who drove, their outcomes, the loss, the minutes
# planners a student may imitate; the last two are DWA checked against predicted people and AGVs
# (the ground truth's, or the lidar tracker's) and take teacher_settings
CHECKED_TEACHERS = ("privileged_dwa", "tracked_dwa")
TEACHERS = ("dwa", *CHECKED_TEACHERS)


@dataclass(frozen=True)
class DistillConfig:
    """The distillation stage's settings (see the module docstring)."""

    # the defaults are the recipe measured in results/issue22/student.md (near_miss_student)
    teacher: str = "privileged_dwa"
    # privileged_dwa's settings for this recipe (PrivilegedDWAConfig fields), so that a preset keeps
    # the teacher it was measured with when the planner's defaults move on; {} for the defaults
    teacher_settings: Mapping[str, Any] = field(default_factory=dict)
    rounds: int = 10
    steps_per_round: int = 800
    epochs: int = 6
    batch_size: int = 512
    learning_rate: float = 1e-3
    override_weight: float = 5.0
    finetune_std: float = 0.1
    critic_warmup_iterations: int = 50
    anchor_learning_rate: float = 0.0  # Adam's, pulling PPO fine-tuning back towards the student (0: none)

    @classmethod
    def from_dict(cls, values: Any, source: str) -> DistillConfig:
        """A checked config from a preset's ``distill`` mapping; one-line UserError naming the bad key."""
        if not isinstance(values, Mapping):
            raise UserError(f"{source}: distill must be a mapping, got {type(values).__name__}")
        refuse_unknown_keys(values, (f.name for f in fields(cls)), "distill", source)
        out = cls(**values)
        if out.teacher not in TEACHERS:
            raise UserError(f"{source}: distill.teacher must be a planner ({', '.join(TEACHERS)}), got {out.teacher!r}")
        if out.teacher_settings:
            if out.teacher not in CHECKED_TEACHERS:
                raise UserError(
                    f"{source}: distill.teacher_settings are privileged_dwa's and tracked_dwa's; "
                    f"the teacher is {out.teacher!r}"
                )
            out.teacher_config()  # the settings' own one-line errors
        counts = {"rounds": 0, "steps_per_round": 1, "epochs": 1, "batch_size": 1, "critic_warmup_iterations": 0}
        for key, least in counts.items():
            value = getattr(out, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < least:
                raise UserError(f"{source}: distill.{key} must be an integer >= {least}, got {value!r}")
        for key in ("learning_rate", "override_weight", "finetune_std"):
            value = getattr(out, key)
            if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
                raise UserError(f"{source}: distill.{key} must be a positive number, got {value!r}")
        value = out.anchor_learning_rate
        if isinstance(value, bool) or not isinstance(value, int | float) or not (math.isfinite(value) and value >= 0):
            raise UserError(f"{source}: distill.anchor_learning_rate must be a number >= 0, got {value!r}")
        return out

    def teacher_config(self) -> Any:
        """The planner's config (privileged_dwa's, which tracked_dwa shares) with ``teacher_settings`` applied.

        A UserError names a bad setting and the teacher it was for.
        """
        from warehouse_mj.planners.privileged_dwa import planner_config

        return planner_config(self.teacher_settings, "distill.teacher_settings", self.teacher)

    def build_teacher(self, num_envs: int, robot: Any, control_period_s: float) -> Any:
        """The teacher policy for ``num_envs`` environments: the named planner, with this recipe's settings."""
        from warehouse_mj.policies import load_policy

        if self.teacher == "privileged_dwa":
            from warehouse_mj.planners.privileged_dwa import PrivilegedDWAPolicy

            return PrivilegedDWAPolicy(robot, num_envs, control_period_s, self.teacher_config())
        if self.teacher == "tracked_dwa":
            from warehouse_mj.planners.tracked_dwa import TrackedDWAPolicy

            return TrackedDWAPolicy(robot, num_envs, control_period_s, self.teacher_config())
        return load_policy(self.teacher, num_envs, robot, control_period_s)


class Dataset:
    """The aggregated samples: scans (float16, they lie in [0, 1]), proprioception, labels, weights."""

    def __init__(self, capacity: int, scan_shape: tuple[int, ...], proprio_dim: int) -> None:
        self.scan = np.empty((capacity, *scan_shape), dtype=np.float16)
        self.proprio = np.empty((capacity, proprio_dim), dtype=np.float32)
        self.target = np.empty((capacity, 2), dtype=np.float32)
        self.weight = np.empty(capacity, dtype=np.float32)
        self.size = 0

    def add(self, scan: np.ndarray, proprio: np.ndarray, target: np.ndarray, weight: np.ndarray) -> None:
        """Append one step of every environment."""
        rows = slice(self.size, self.size + len(scan))
        self.scan[rows], self.proprio[rows], self.target[rows], self.weight[rows] = scan, proprio, target, weight
        self.size += len(scan)


def normalized_commands(commands: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Commands in the action box mapped to [-1, 1] per dimension: what ``tanh`` of the actor's mean should be."""
    return np.clip(2.0 * (commands - low) / (high - low) - 1.0, -1.0, 1.0).astype(np.float32)


def imitation_loss(
    actor: torch.nn.Module, batch: TensorDict, target: torch.Tensor, weight: torch.Tensor
) -> torch.Tensor:
    """Weighted mean squared error between ``tanh`` of the actor's mean and the normalised labels."""
    predicted = torch.tanh(actor(batch))
    return (weight * ((predicted - target) ** 2).sum(dim=1)).sum() / weight.sum()


def fit(actor: torch.nn.Module, optimizer: torch.optim.Optimizer, data: Dataset, cfg: DistillConfig,
        generator: torch.Generator) -> float:  # fmt: skip
    """``cfg.epochs`` passes over the whole set in shuffled mini-batches; the last epoch's mean loss."""
    n = data.size
    scan, proprio = torch.from_numpy(data.scan[:n]), torch.from_numpy(data.proprio[:n])
    target, weight = torch.from_numpy(data.target[:n]), torch.from_numpy(data.weight[:n])
    mean_loss = math.nan
    for _ in range(cfg.epochs):
        order = torch.randperm(n, generator=generator)
        total, count = 0.0, 0
        for start in range(0, n, cfg.batch_size):
            rows = order[start : start + cfg.batch_size]
            batch = TensorDict({"scan": scan[rows].float(), "proprio": proprio[rows]}, batch_size=[len(rows)])
            loss = imitation_loss(actor, batch, target[rows], weight[rows])
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(actor.parameters(), 1.0)
            optimizer.step()
            total += float(loss.detach()) * len(rows)
            count += len(rows)
        mean_loss = total / count
    return mean_loss


def set_action_std(actor: torch.nn.Module, std: float) -> None:
    """Set the actor's state-independent Gaussian std (rsl-rl's ``GaussianDistribution``, either parametrisation)."""
    distribution = actor.distribution
    with torch.no_grad():
        if hasattr(distribution, "log_std_param"):
            distribution.log_std_param.fill_(math.log(std))
        elif hasattr(distribution, "std_param"):
            distribution.std_param.fill_(std)
        else:
            raise UserError("distill.finetune_std needs the actor's GaussianDistribution with a learned std")


def distill(batch: Any, actor: torch.nn.Module, cfg: DistillConfig, seed: int,
            log: Callable[[dict], None] | None = None) -> list[dict]:  # fmt: skip
    """Run the DAgger stage on ``batch`` (an auto-resetting NavBatch that computes the teacher's groups).

    Trains ``actor`` in place and returns one dict per round: who drove, the finished episodes'
    success, collision and timeout shares, the share of samples where the teacher overrode DWA,
    the fit's loss and the stage's minutes so far. ``log`` is called with each as it is made.
    """
    n = batch.num_envs
    teacher = cfg.build_teacher(n, batch.robot, batch.control_period_s)
    teacher.reset(np.ones(n, dtype=bool))
    low, high = np.asarray(batch.action_low), np.asarray(batch.action_high)
    low_t, high_t = torch.as_tensor(low, dtype=torch.float32), torch.as_tensor(high, dtype=torch.float32)
    obs = batch.observation()
    data = Dataset((cfg.rounds + 1) * cfg.steps_per_round * n, obs["scan"].shape[1:], obs["proprio"].shape[1])
    parameters = [p for name, p in actor.named_parameters() if not name.startswith("distribution.")]
    optimizer = torch.optim.Adam(parameters, lr=cfg.learning_rate)
    generator = torch.Generator().manual_seed(seed)
    from warehouse_mj_train.models import squash_actions

    started = time.perf_counter()
    rounds = []
    for round_index in range(cfg.rounds + 1):
        outcomes: list[str] = []
        overrides = 0
        for _ in range(cfg.steps_per_round):
            label = teacher.act(obs)
            conflict = getattr(teacher, "last_conflict", np.zeros(n, dtype=bool))
            overrides += int(conflict.sum())
            weight = np.where(conflict, cfg.override_weight, 1.0).astype(np.float32)
            data.add(obs["scan"], obs["proprio"], normalized_commands(label, low, high), weight)
            tensors = TensorDict(
                {g: torch.as_tensor(obs[g], dtype=torch.float32) for g in ("scan", "proprio")}, batch_size=[n]
            )
            actor.update_normalization(tensors)
            if round_index == 0:
                command = label
            else:
                with torch.inference_mode():
                    command = squash_actions(actor(tensors), low_t, high_t).numpy().astype(np.float64)
                teacher.executed(command)  # its memory of the last command is what the robot received
            obs, *_, info = batch.step(command)
            episodes = info.get("episodes", [])
            if episodes:
                done = np.zeros(n, dtype=bool)
                done[info["done_ids"]] = True
                teacher.reset(done)
                outcomes += [e["outcome"] for e in episodes]
        actor.train()
        loss = fit(actor, optimizer, data, cfg, generator)
        count = len(outcomes)
        row = {
            "round": round_index,
            "driver": "teacher" if round_index == 0 else "student",
            "samples": data.size,
            "episodes": count,
            **{name: outcomes.count(name) / count if count else None for name in OUTCOMES},  # None: no episode ended
            "override_share": overrides / (cfg.steps_per_round * n),
            "loss": loss,
            "minutes": (time.perf_counter() - started) / 60.0,
        }
        rounds.append(row)
        if log is not None:
            log(row)
    set_action_std(actor, cfg.finetune_std)
    return rounds


def logged_minutes(log: Path) -> float:
    """The minutes a stage's log (``LOG_FILE``) says it took, to the end of its last round; 0 without a readable one."""
    try:
        rounds = json.loads(log.read_text())
        return float(rounds[-1]["minutes"])
    except (OSError, ValueError, LookupError, TypeError):
        return 0.0


__all__ = [
    "LOG_FILE",
    "STUDENT_FILE",
    "Dataset",
    "DistillConfig",
    "distill",
    "imitation_loss",
    "logged_minutes",
    "normalized_commands",
]
