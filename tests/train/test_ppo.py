"""Near-miss PPO: the advantage term, the penalty critic's GAE, bootstrapping and the lambda schedule."""

from __future__ import annotations

import pytest
import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from warehouse_mj_train.ppo import NearMissPPO
from warehouse_mj_train.schedule import LambdaSchedule

N, T = 3, 5


def _obs(seed: int) -> TensorDict:
    g = torch.Generator().manual_seed(seed)
    return TensorDict({"proprio": torch.randn(N, 4, generator=g)}, batch_size=[N])


def _algorithm(mode: str, lam: float = 0.0, **kwargs) -> NearMissPPO:
    torch.manual_seed(0)
    obs = _obs(0)
    groups = {"actor": ["proprio"], "critic": ["proprio"]}
    actor = MLPModel(obs, groups, "actor", 2, hidden_dims=[8], distribution_cfg={"class_name": "GaussianDistribution"})
    critic = MLPModel(obs, groups, "critic", 1, hidden_dims=[8])
    storage = RolloutStorage("rl", N, T, obs, [2], "cpu")
    schedule = {"lambda_min": lam, "lambda_max": lam, "success_thresholds": []}
    return NearMissPPO(actor, critic, storage, near_miss_mode=mode, lambda_schedule=schedule, **kwargs)


def _rollout(alg: NearMissPPO, penalties: torch.Tensor, time_outs_at: int | None = None) -> TensorDict:
    """T steps with fixed rewards, one episode end at step 2 and the given per-step penalties."""
    obs = _obs(1)
    with torch.inference_mode():
        for step in range(T):
            alg.act(obs)
            obs = _obs(10 + step)
            dones = torch.zeros(N, dtype=torch.bool)
            time_outs = torch.zeros(N, dtype=torch.bool)
            if step == 2:
                dones[0] = True
            if step == time_outs_at:
                dones[1] = time_outs[1] = True
            extras = {
                "time_outs": time_outs,
                "faults": torch.zeros(N, dtype=torch.bool),
                "near_miss_penalty": penalties[step],
                "final_observations": obs,
            }
            alg.process_env_step(obs, torch.full((N,), 0.1 * (step + 1)), dones, extras)
    return obs


def test_step_mode_subtracts_lambda_p_before_normalisation_and_keeps_the_returns():
    lam = 0.7
    alg = _algorithm("step", lam, normalize_advantage_per_mini_batch=True)  # no normalisation: raw advantages
    penalties = torch.rand(T, N, generator=torch.Generator().manual_seed(3))
    last_obs = _rollout(alg, penalties)
    with torch.inference_mode():
        PPO.compute_returns(alg, last_obs)  # rsl-rl's own GAE on the same storage
        plain_advantages = alg.storage.advantages.clone()
        plain_returns = alg.storage.returns.clone()
        alg.compute_returns(last_obs)
    torch.testing.assert_close(alg.storage.returns, plain_returns, rtol=0, atol=0)
    torch.testing.assert_close(alg.storage.advantages, plain_advantages - lam * penalties.unsqueeze(-1), rtol=0, atol=0)
    assert alg.near_miss_lambda == lam


def test_whole_batch_normalisation_comes_after_the_term():
    lam = 0.4
    alg = _algorithm("step", lam)
    penalties = torch.rand(T, N, generator=torch.Generator().manual_seed(4))
    last_obs = _rollout(alg, penalties)
    with torch.inference_mode():
        alg.normalize_advantage_per_mini_batch = True
        PPO.compute_returns(alg, last_obs)
        raw = alg.storage.advantages - lam * penalties.unsqueeze(-1)
        alg.normalize_advantage_per_mini_batch = False
        alg.compute_returns(last_obs)
    expected = (raw - raw.mean()) / (raw.std() + 1e-8)
    torch.testing.assert_close(alg.storage.advantages, expected)
    assert alg.normalize_advantage_per_mini_batch is False  # the flag is restored


def test_off_mode_is_rsl_rl_ppo():
    alg = _algorithm("off", 5.0, normalize_advantage_per_mini_batch=True)
    last_obs = _rollout(alg, torch.ones(T, N))
    with torch.inference_mode():
        PPO.compute_returns(alg, last_obs)
        expected = alg.storage.advantages.clone()
        alg.compute_returns(last_obs)
    torch.testing.assert_close(alg.storage.advantages, expected, rtol=0, atol=0)


class _Constant(torch.nn.Module):
    def __init__(self, value: float) -> None:
        super().__init__()
        self.value = value

    def forward(self, obs: TensorDict) -> torch.Tensor:
        return torch.full((obs.batch_size[0], 1), self.value)


def test_gae_mode_on_a_hand_computed_two_step_example():
    """gamma 0.9, GAE lambda 0.5; P = (1, 2), V_P = (0.5, 0.25), V_P(s_2) = 0.4; no episode end."""
    torch.manual_seed(0)
    obs = TensorDict({"proprio": torch.zeros(1, 4)}, batch_size=[1])
    groups = {"actor": ["proprio"], "critic": ["proprio"]}
    actor = MLPModel(obs, groups, "actor", 2, hidden_dims=[8], distribution_cfg={"class_name": "GaussianDistribution"})
    critic = MLPModel(obs, groups, "critic", 1, hidden_dims=[8])
    storage = RolloutStorage("rl", 1, 2, obs, [2], "cpu")
    alg = NearMissPPO(
        actor,
        critic,
        storage,
        near_miss_mode="gae",
        lambda_schedule={"lambda_min": 2.0, "lambda_max": 2.0, "success_thresholds": []},
        gamma=0.9,
        lam=0.5,
        normalize_advantage_per_mini_batch=True,
    )
    alg.penalty_critic = _Constant(0.4)  # V_P of the observation after the rollout
    storage.step = 2
    storage.dones.zero_()
    storage.rewards.zero_()
    storage.values.zero_()
    alg.penalty_rewards[:, 0, 0] = torch.tensor([1.0, 2.0])
    alg.penalty_values[:, 0, 0] = torch.tensor([0.5, 0.25])
    with torch.inference_mode():
        alg.compute_returns(obs)
    # delta_1 = 2 + 0.9 * 0.4 - 0.25 = 2.11 = A_1; delta_0 = 1 + 0.9 * 0.25 - 0.5 = 0.725, A_0 = 0.725 + 0.45 * 2.11
    expected_penalty_advantage = torch.tensor([0.725 + 0.45 * 2.11, 2.11])
    torch.testing.assert_close(alg.penalty_returns[:, 0, 0], expected_penalty_advantage + torch.tensor([0.5, 0.25]))
    reward_advantage = storage.returns[:, 0, 0] - storage.values[:, 0, 0]
    torch.testing.assert_close(storage.advantages[:, 0, 0], reward_advantage - 2.0 * expected_penalty_advantage)
    # an episode ending at step 0 cuts the penalty's credit there
    storage.dones[0] = True
    with torch.inference_mode():
        alg.compute_returns(obs)
    torch.testing.assert_close(alg.penalty_returns[0, 0, 0], torch.tensor(1.0))


def test_time_outs_bootstrap_from_the_final_observation_and_faults_from_the_current_value():
    alg = _algorithm("step", 0.0)
    gamma = alg.gamma
    obs, final = _obs(1), _obs(99)
    with torch.inference_mode():
        alg.act(obs)
        pre_step_value = alg.transition.values.squeeze(-1).clone()
        extras = {
            "time_outs": torch.tensor([True, False, False]),
            "faults": torch.tensor([False, True, False]),
            "near_miss_penalty": torch.zeros(N),
            "final_observations": final,
        }
        alg.process_env_step(_obs(2), torch.ones(N), torch.tensor([True, True, False]), extras)
        final_value = alg.critic(final).squeeze(-1)
    stored = alg.storage.rewards[0, :, 0]
    torch.testing.assert_close(stored[0], 1.0 + gamma * final_value[0])
    torch.testing.assert_close(stored[1], 1.0 + gamma * pre_step_value[1])
    torch.testing.assert_close(stored[2], torch.tensor(1.0))


def test_the_schedule_state_is_saved_and_restored():
    alg = _algorithm("gae", 0.0)
    alg.lambda_schedule = LambdaSchedule(0.0, 1.0, (0.5,), window=2, max_step=0.25)
    alg.lambda_schedule.record([True, True])
    alg.lambda_schedule.advance()
    saved = alg.save()
    other = _algorithm("gae", 0.0)
    other.lambda_schedule = LambdaSchedule(0.0, 1.0, (0.5,), window=2, max_step=0.25)
    other.load(saved)
    assert other.lambda_schedule.state_dict() == alg.lambda_schedule.state_dict()
    assert other.near_miss_lambda == 0.25
    with pytest.raises(ValueError, match="mode"):
        _algorithm("step").load(saved)


@pytest.mark.parametrize(("desired_kl", "moves"), [(1e-9, "down"), (10.0, "up")])
def test_the_adaptive_learning_rate_follows_desired_kl(desired_kl, moves):
    """rsl-rl adapts the step size to the KL only while ``schedule == "adaptive"``: the lambda schedule
    must not take that attribute's name (it did, and every run trained at a fixed learning rate)."""
    alg = _algorithm("step", 0.2, schedule="adaptive", desired_kl=desired_kl, learning_rate=1e-3)
    assert alg.schedule == "adaptive"
    last_obs = _rollout(alg, torch.rand(T, N, generator=torch.Generator().manual_seed(5)))
    with torch.inference_mode():
        alg.compute_returns(last_obs)
    alg.update()
    assert alg.learning_rate < 1e-3 if moves == "down" else alg.learning_rate > 1e-3
    assert alg.optimizer.param_groups[0]["lr"] == alg.learning_rate


def test_the_fixed_schedule_keeps_the_learning_rate_whatever_the_kl():
    """The presets' ``schedule: fixed``: the step stays at ``learning_rate``, as it did in every run
    trained before the name clash with rsl-rl's ``schedule`` was fixed."""
    alg = _algorithm("step", 0.2, schedule="fixed", desired_kl=1e-9, learning_rate=1e-3)
    last_obs = _rollout(alg, torch.rand(T, N, generator=torch.Generator().manual_seed(5)))
    with torch.inference_mode():
        alg.compute_returns(last_obs)
    alg.update()
    assert alg.learning_rate == 1e-3 and alg.optimizer.param_groups[0]["lr"] == 1e-3


def test_the_lambda_schedule_rises_with_success_and_never_falls():
    schedule = LambdaSchedule(0.1, 0.4, (0.5, 0.8), window=4, max_step=0.1)
    assert schedule.advance() == pytest.approx(0.1)
    schedule.record([True, True, False, False])  # 50%: the first threshold
    assert schedule.advance() == pytest.approx(0.2)  # target 0.25, at most 0.1 a step
    assert schedule.advance() == pytest.approx(0.25)
    schedule.record([False] * 4)  # a bad spell does not lower lambda
    assert schedule.advance() == pytest.approx(0.25)
    schedule.record([True] * 4)
    values = [schedule.advance() for _ in range(3)]
    assert values == pytest.approx([0.35, 0.4, 0.4])
    restored = LambdaSchedule(0.1, 0.4, (0.5, 0.8), window=4, max_step=0.1)
    restored.load_state_dict(schedule.state_dict())
    assert restored.value == schedule.value and restored.crossed == 2


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"lambda_min": -1.0}, "lambda_min"),
        ({"lambda_min": 1.0, "lambda_max": 0.5}, "below"),
        ({"success_thresholds": (0.7, 0.3)}, "increasing"),
        ({"window": 0}, "window"),
    ],
)
def test_bad_schedules_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LambdaSchedule(**kwargs)
