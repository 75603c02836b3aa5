"""The PPO trainer's resume: weights, optimiser, lambda and the episode counter come back as they were saved."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.presets import load_training_preset
from warehouse_mj_train.trainer import Trainer


def _settings(mode: str) -> dict:
    """near_miss on a small layout, 4 envs, 8-step rollouts, 1 s episodes; lambda rises 0.05 every iteration."""
    settings = load_training_preset("near_miss", envs=4)
    settings["env"].update(layout_preset="small", layout_seeds=[3], timeout_base_s=1.0, timeout_speed_fraction=100.0)
    settings.update(rollout_steps=8, iterations=2, torch_threads=1)
    settings["ppo"]["num_mini_batches"] = 2
    schedule = {"lambda_min": 0.05, "lambda_max": 0.5, "success_thresholds": [], "window": 4, "max_step": 0.05}
    settings["near_miss_advantage"] = {"mode": mode, "lambda_schedule": schedule}
    return run_settings.validate(settings, "test settings")


def _assert_same_tensors(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        assert torch.equal(a[key], b[key]), key


def _assert_same_optimiser(a: torch.optim.Optimizer, b: torch.optim.Optimizer) -> None:
    sa, sb = a.state_dict(), b.state_dict()
    assert sa["param_groups"] == sb["param_groups"]
    assert sa["state"].keys() == sb["state"].keys() and sa["state"]  # Adam has moments: it has stepped
    for key, state in sa["state"].items():
        _assert_same_tensors(state, sb["state"][key])


@pytest.mark.parametrize("mode", ["step", "gae"])
def test_resume_restores_weights_optimiser_lambda_and_the_episode_counter(tmp_path, mode):
    settings = _settings(mode)
    run = tmp_path / "run"
    trained = Trainer(settings, run)
    try:
        trained.train(2, checkpoint_every=1, export=False)
    finally:
        trained.close()
    fresh = Trainer(settings, tmp_path / "fresh")
    resumed = Trainer(settings, run, resume=True)
    try:
        assert resumed.start_iteration == 2
        before, after, new = trained.alg, resumed.alg, fresh.alg
        _assert_same_tensors(before.actor.state_dict(), after.actor.state_dict())  # normalisers included
        _assert_same_tensors(before.critic.state_dict(), after.critic.state_dict())
        _assert_same_optimiser(before.optimizer, after.optimizer)
        # a resume that restored nothing would hold the fresh run's weights and an unstepped optimiser
        assert any(not torch.equal(v, new.actor.state_dict()[k]) for k, v in after.actor.state_dict().items())
        assert not new.optimizer.state_dict()["state"]
        if mode == "gae":
            _assert_same_tensors(before.penalty_critic.state_dict(), after.penalty_critic.state_dict())
            _assert_same_optimiser(before.penalty_optimizer, after.penalty_optimizer)
        # lambda: 0.05, then +0.05 at each of the two iterations
        assert before.near_miss_lambda == pytest.approx(0.15)
        assert after.near_miss_lambda == before.near_miss_lambda
        assert after.lambda_schedule.state_dict() == before.lambda_schedule.state_dict()
        assert new.near_miss_lambda == 0.05
        # the episode counter: the resumed run starts the episodes after those the saved run had started
        started = trained.episodes_started
        assert started > 4  # 1 s episodes: some finished in 16 steps
        assert resumed.episodes_started == started + 4
        np.testing.assert_array_equal(resumed.env.env.state().episode_index, np.arange(started, started + 4))
        assert fresh.episodes_started == 4
        resumed.train(3, checkpoint_every=1, export=False)
        assert (run / "model_2.pt").is_file() and after.near_miss_lambda == pytest.approx(0.2)
    finally:
        resumed.close()
        fresh.close()


def test_load_weights_starts_from_another_run_s_policy_at_iteration_zero(tmp_path):
    """bench --train --train-checkpoint: another run's networks and optimiser, this run's own counters."""
    from warehouse_mj.errors import UserError

    settings = _settings("step")
    trained = Trainer(settings, tmp_path / "trained")
    try:
        trained.train(1, checkpoint_every=1, export=False)
    finally:
        trained.close()
    other = Trainer(settings, tmp_path / "other")
    try:
        other.load_weights(tmp_path / "trained" / "model_0.pt")
        assert other.start_iteration == 0
        _assert_same_tensors(trained.alg.actor.state_dict(), other.alg.actor.state_dict())
        _assert_same_tensors(trained.alg.critic.state_dict(), other.alg.critic.state_dict())
        _assert_same_optimiser(trained.alg.optimizer, other.alg.optimizer)
        with pytest.raises(UserError, match="no checkpoint at"):
            other.load_weights(tmp_path / "missing.pt")
    finally:
        other.close()
    wider = _settings("step")
    wider["actor"]["encoder_channels"] = [8, 32]
    mismatched = Trainer(run_settings.validate(wider, "test settings"), tmp_path / "wider")
    try:
        with pytest.raises(UserError, match="does not fit the near_miss preset's networks") as raised:
            mismatched.load_weights(tmp_path / "trained" / "model_0.pt")
        assert "\n" not in str(raised.value)
    finally:
        mismatched.close()


def test_the_rollout_infers_on_one_torch_thread_and_the_update_on_the_preset_s(tmp_path, monkeypatch):
    """Issue 21: a second inference thread only spun against MuJoCo's; the update keeps its threads."""
    from warehouse_mj_train import trainer as trainer_module

    settings = _settings("step")
    settings["torch_threads"] = 2
    trainer = Trainer(settings, tmp_path / "run")
    seen_in_step, seen_in_update = [], []
    step, update = trainer.env.step, trainer.alg.update
    monkeypatch.setattr(trainer.env, "step", lambda a: (seen_in_step.append(torch.get_num_threads()), step(a))[1])
    monkeypatch.setattr(trainer.alg, "update", lambda: (seen_in_update.append(torch.get_num_threads()), update())[1])
    try:
        trainer.iteration(0)
    finally:
        trainer.close()
    assert seen_in_step == [trainer_module.ROLLOUT_TORCH_THREADS] * settings["rollout_steps"] == [1] * 8
    assert seen_in_update == [2] and torch.get_num_threads() == 2


def test_the_trainer_s_route_planners_start_warm(tmp_path):
    """Every candidate goal's field is computed before the first rollout: no reset pays a search."""
    trainer = Trainer(_settings("step"), tmp_path / "run")
    try:
        world = trainer.env.env.worlds[0]
        computed = world.planner.fields_computed
        assert computed == len({world.planner._node(np.array([c.x_m, c.y_m]), "goal") for c in world.layout.candidates})
        trainer.iteration(0)  # 1 s episodes: every environment resets during it
        assert world.planner.fields_computed == computed
    finally:
        trainer.close()


def test_a_run_logs_the_same_losses_with_one_and_two_processes(tmp_path):
    """Worker processes change how the environments step, not what the run learns.

    Two layouts over 6 environments (a worker's block crosses the layout boundary) and 1 s
    episodes, so both runs auto-reset many environments: the losses, the rewards' outcomes and the
    weights after three iterations are equal bit for bit.
    """
    settings = _settings("step")
    settings["envs"] = 6
    settings["env"]["layout_seeds"] = [3, 4]
    settings = run_settings.validate(settings, "test settings")
    runs = {}
    for processes in (1, 2):
        torch.manual_seed(0)
        trainer = Trainer(settings, tmp_path / f"p{processes}", processes=processes)
        try:
            trainer.alg.train_mode()
            stats = [trainer.iteration(k) for k in range(3)]
            runs[processes] = (stats, trainer.alg.actor.state_dict(), trainer.episodes_started)
        finally:
            trainer.close()
    (one, weights_one, started_one), (two, weights_two, started_two) = runs[1], runs[2]
    assert sum(s.episodes for s in one) >= 12
    assert [s.losses for s in one] == [s.losses for s in two]
    assert [(s.episodes, s.success, s.collision, s.mean_penalty) for s in one] == [
        (s.episodes, s.success, s.collision, s.mean_penalty) for s in two
    ]
    assert started_one == started_two
    _assert_same_tensors(weights_one, weights_two)
