"""The teacher-student stage: DAgger from the ground-truth planner into the lidar actor, then PPO."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from warehouse_mj.errors import UserError
from warehouse_mj.planners.privileged_dwa import PrivilegedDWAPolicy
from warehouse_mj.robot import load_robot_spec
from warehouse_mj_train import distill as distill_module
from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.checkpoint import read_checkpoint
from warehouse_mj_train.distill import (
    LOG_FILE,
    STUDENT_FILE,
    Dataset,
    DistillConfig,
    fit,
    imitation_loss,
    normalized_commands,
)
from warehouse_mj_train.presets import load_training_preset
from warehouse_mj_train.trainer import Trainer


def _settings(**distill) -> dict:
    settings = load_training_preset("near_miss_student", envs=4)
    settings["env"].update(layout_preset="small", layout_seeds=[3])
    settings.update(rollout_steps=8, torch_threads=1)
    settings["ppo"]["num_mini_batches"] = 2
    settings["distill"].update(rounds=1, steps_per_round=40, epochs=2, critic_warmup_iterations=1, **distill)
    return run_settings.validate(settings, "test settings")


def test_the_preset_distils_from_the_ground_truth_planner_so_the_environment_computes_it():
    settings = load_training_preset("near_miss_student")
    assert settings["distill"]["teacher"] == "privileged_dwa"
    assert run_settings.env_config(settings).privileged
    assert settings["obs_groups"]["actor"] == ["scan", "proprio"]  # the student reads what a robot has


def test_the_student_presets_pin_the_teacher_they_were_measured_with():
    """The planner's defaults moved on (turn-around escapes); the recipes keep the old teacher."""
    robot = load_robot_spec()
    for name in ("near_miss_student", "binary_student"):
        cfg = DistillConfig.from_dict(load_training_preset(name)["distill"], name)
        teacher = cfg.build_teacher(2, robot, 0.1)
        assert isinstance(teacher, PrivilegedDWAPolicy)
        assert teacher.config.escape_drive_s == 0.0 and teacher.config.turnaround_angles_rad == ()
    default = DistillConfig().build_teacher(2, robot, 0.1)
    assert default.config.escape_drive_s > 0 and default.config.turnaround_angles_rad


def test_the_tracked_teacher_takes_the_same_settings_and_reads_no_ground_truth():
    from warehouse_mj.planners.tracked_dwa import TrackedDWAPolicy

    cfg = DistillConfig.from_dict(load_training_preset("near_miss_tracked_student")["distill"], "tracked")
    teacher = cfg.build_teacher(2, load_robot_spec(), 0.1)
    assert isinstance(teacher, TrackedDWAPolicy) and not teacher.reads_privileged
    assert teacher.config.escape_drive_s == 0.0 and teacher.config.turnaround_angles_rad == ()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"rounds_": 2}, "unknown distill setting 'rounds_'"),
        ({"teacher": "oracle"}, "distill.teacher must be a planner"),
        ({"rounds": -1}, "distill.rounds must be an integer >= 0"),
        ({"steps_per_round": 0}, "distill.steps_per_round must be an integer >= 1"),
        ({"override_weight": 0}, "distill.override_weight must be a positive number"),
        ({"finetune_std": "small"}, "distill.finetune_std must be a positive number"),
        ({"anchor_learning_rate": -1e-4}, "distill.anchor_learning_rate must be a number >= 0"),
        ({"anchor_learning_rate": True}, "distill.anchor_learning_rate must be a number >= 0"),
        ({"teacher_settings": {"horizon": 3}}, "unknown privileged_dwa setting 'horizon'"),
        ({"teacher_settings": {"escape_drive_s": -1.0}}, "escape_drive_s must be >= 0"),
        ({"teacher_settings": [1]}, "privileged_dwa settings must be a mapping"),
        ({"teacher": "dwa", "teacher_settings": {"margin_m": 0.2}}, "teacher_settings are privileged_dwa's and"),
        ({"teacher": "tracked_dwa", "teacher_settings": {"horizon": 3}}, "unknown tracked_dwa setting 'horizon'"),
    ],
)
def test_bad_distill_settings_are_refused_in_one_line(change, message):
    settings = load_training_preset("near_miss_student")
    settings["distill"].update(change)
    with pytest.raises(UserError, match=message):
        run_settings.validate(settings, "preset.yaml")
    with pytest.raises(UserError, match="distill must be a mapping"):
        DistillConfig.from_dict(None, "preset.yaml")


def test_labels_map_the_action_box_onto_the_range_of_tanh():
    low, high = np.array([0.0, -2.0]), np.array([1.5, 2.0])
    commands = np.array([[0.0, -2.0], [1.5, 2.0], [0.75, 0.0], [2.0, 0.0]])  # the last is past the box
    np.testing.assert_allclose(normalized_commands(commands, low, high), [[-1, -1], [1, 1], [0, 0], [1, 0]])


class _Linear(torch.nn.Module):
    """A stand-in actor: tanh of its output is what it predicts."""

    def __init__(self) -> None:
        super().__init__()
        self.layer = torch.nn.Linear(4, 2)

    def forward(self, batch: TensorDict) -> torch.Tensor:
        return self.layer(batch["proprio"])


def test_the_loss_weighs_overridden_samples_as_configured():
    actor = _Linear()
    batch = TensorDict({"proprio": torch.randn(3, 4)}, batch_size=[3])
    target = torch.zeros(3, 2)
    weight = torch.tensor([1.0, 1.0, 5.0])
    with torch.no_grad():
        squared = (torch.tanh(actor(batch)) ** 2).sum(dim=1)
    expected = (squared[0] + squared[1] + 5.0 * squared[2]) / 7.0
    assert float(imitation_loss(actor, batch, target, weight).detach()) == pytest.approx(float(expected), rel=1e-6)


def test_fitting_learns_the_labels():
    rng = np.random.default_rng(0)
    data = Dataset(4096, (1, 8), 4)
    proprio = rng.normal(size=(4096, 4)).astype(np.float32)
    target = np.tanh(proprio[:, :2] @ np.array([[0.8, -0.3], [0.2, 0.5]], dtype=np.float32))
    data.add(np.zeros((4096, 1, 8)), proprio, target, np.ones(4096, dtype=np.float32))
    actor = _Linear()
    optimizer = torch.optim.Adam(actor.parameters(), lr=0.02)
    cfg = DistillConfig(epochs=1, batch_size=256)
    first = fit(actor, optimizer, data, cfg, torch.Generator().manual_seed(0))
    last = fit(actor, optimizer, data, DistillConfig(epochs=20, batch_size=256), torch.Generator().manual_seed(1))
    assert last < 0.05 * first and last < 1e-3


def test_a_teacher_whose_student_drove_ramps_from_the_student_s_command():
    robot = load_robot_spec()
    teacher = PrivilegedDWAPolicy(robot, 2, 0.1)
    teacher.executed(np.array([[0.3, 0.1], [1.2, -0.4]]))
    np.testing.assert_array_equal(teacher.dwa.prev_command, [[0.3, 0.1], [1.2, -0.4]])


def test_the_stage_distils_saves_the_student_and_ppo_starts_from_it(tmp_path, monkeypatch):
    settings = _settings()
    run = tmp_path / "run"
    trainer = Trainer(settings, run)
    try:
        untrained = {k: v.clone() for k, v in trainer.alg.actor.state_dict().items()}
        assert trainer.student() == 0.0  # it ran now: the run log's clock has counted it
        student = {k: v.clone() for k, v in trainer.alg.actor.state_dict().items()}
        assert any(not torch.equal(untrained[k], student[k]) for k in student)
        std = trainer.alg.actor.distribution.std_param if hasattr(trainer.alg.actor.distribution, "std_param") else None
        log_std = trainer.alg.actor.distribution.log_std_param
        assert std is None
        assert float(log_std.detach().exp().mean()) == pytest.approx(settings["distill"]["finetune_std"])
        # the critic's warm-up: iteration 0 leaves the actor as distilled and trains the critic
        critic_before = {k: v.clone() for k, v in trainer.alg.critic.state_dict().items()}
        trainer.alg.train_mode()
        trainer.iteration(0)
        after = trainer.alg.actor.state_dict()
        assert all(torch.equal(after[k], student[k]) for k in student if "normalizer" not in k)
        assert any(not torch.equal(critic_before[k], v) for k, v in trainer.alg.critic.state_dict().items())
        trainer.iteration(1)  # after it, PPO moves the actor
        assert any(not torch.equal(trainer.alg.actor.state_dict()[k], student[k]) for k in student)
    finally:
        trainer.close()
    rounds = json.loads((run / LOG_FILE).read_text())
    assert [r["driver"] for r in rounds] == ["teacher", "student"]
    assert rounds[1]["samples"] == 2 * rounds[0]["samples"] == 2 * 40 * 4
    loaded, meta = read_checkpoint(run / STUDENT_FILE)
    assert meta["extra"]["stage"] == "distilled"
    for key, value in student.items():
        torch.testing.assert_close(loaded["actor_state_dict"][key], value)

    # resumed before any PPO checkpoint: the student is loaded, not distilled again
    def refuse(*args, **kwargs):
        raise AssertionError("distilled twice")

    monkeypatch.setattr(distill_module, "distill", refuse)
    trainer = Trainer(settings, run, resume=True)
    try:
        assert trainer.student() == rounds[-1]["minutes"]  # ran before: the run log adds its minutes
        for key, value in student.items():
            torch.testing.assert_close(trainer.alg.actor.state_dict()[key], value)
    finally:
        trainer.close()


def _distance_to(actor: torch.nn.Module, student: torch.nn.Module, obs: TensorDict) -> float:
    with torch.no_grad():
        return float((torch.tanh(actor(obs)) - torch.tanh(student(obs))).pow(2).sum(dim=1).mean())


def test_an_anchored_fine_tuning_is_pulled_back_to_the_student_and_resumes_its_optimiser(tmp_path):
    settings = _settings(anchor_learning_rate=1e-3)
    run = tmp_path / "run"
    trainer = Trainer(settings, run)
    try:
        trainer.train(iterations=3, checkpoint_every=1, export=False)
        alg = trainer.alg
        loaded, _ = read_checkpoint(run / STUDENT_FILE)
        anchor = alg.anchor_actor.state_dict()
        assert all(torch.equal(anchor[k], v) for k, v in loaded["actor_state_dict"].items())  # the student itself
        assert not any(p.requires_grad for p in alg.anchor_actor.parameters())
        assert "anchor" not in trainer.iteration(0).losses  # a warm-up iteration: the actor is frozen, no pull
        assert trainer.iteration(3).losses["anchor"] >= 0.0
        # the pass moves the actor towards the student: moved away, pulled back
        obs = alg.storage.observations.flatten(0, 1)
        with torch.no_grad():
            generator = torch.Generator().manual_seed(0)
            for parameter in alg.actor.parameters():
                parameter.add_(0.05 * torch.randn(parameter.shape, generator=generator))
        before = _distance_to(alg.actor, alg.anchor_actor, obs)
        for _ in range(20):
            alg._pull_to_anchor()
        assert _distance_to(alg.actor, alg.anchor_actor, obs) < 0.5 * before
    finally:
        trainer.close()

    def steps(optimizer: torch.optim.Optimizer) -> set[int]:
        return {int(state["step"]) for state in optimizer.state_dict()["state"].values()}

    trainer = Trainer(settings, run, resume=True)  # from model_2.pt: two anchored iterations of 2 mini-batches
    try:
        trainer.train(iterations=4, checkpoint_every=1, export=False)
        assert steps(trainer.alg.anchor_optimizer) == {6}  # 4 saved, 2 more: the optimiser resumed
    finally:
        trainer.close()
    settings["distill"]["anchor_learning_rate"] = 0.0  # the default: no anchor, no optimiser
    trainer = Trainer(settings, tmp_path / "plain")
    try:
        trainer.train(iterations=2, checkpoint_every=2, export=False)
        assert trainer.alg.anchor_actor is None and "anchor" not in trainer.iteration(2).losses
    finally:
        trainer.close()
