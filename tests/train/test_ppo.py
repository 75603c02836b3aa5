"""Near-miss PPO: the advantage term against an independent GAE, the update's gradient, the penalty critic's GAE,
bootstrapping (time-outs and faults) and the lambda schedule."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import torch
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict

from warehouse_mj_train.ppo import NearMissPPO
from warehouse_mj_train.schedule import LambdaSchedule

N, T = 3, 5
GAMMA, GAE_LAMBDA = 0.9, 0.8  # not rsl-rl's defaults, so a hard-coded constant would show


def _obs(seed: int, n: int = N) -> TensorDict:
    g = torch.Generator().manual_seed(seed)
    return TensorDict({"proprio": torch.randn(n, 4, generator=g)}, batch_size=[n])


def _algorithm(mode: str, lam: float = 0.0, n: int = N, steps: int = T, **kwargs) -> NearMissPPO:
    torch.manual_seed(0)
    obs = _obs(0, n)
    groups = {"actor": ["proprio"], "critic": ["proprio"]}
    actor = MLPModel(obs, groups, "actor", 2, hidden_dims=[8], distribution_cfg={"class_name": "GaussianDistribution"})
    critic = MLPModel(obs, groups, "critic", 1, hidden_dims=[8])
    storage = RolloutStorage("rl", n, steps, obs, [2], "cpu")
    schedule = {"lambda_min": lam, "lambda_max": lam, "success_thresholds": []}
    kwargs = {"gamma": GAMMA, "lam": GAE_LAMBDA, **kwargs}
    return NearMissPPO(actor, critic, storage, near_miss_mode=mode, lambda_schedule=schedule, **kwargs)


# ----- an independent GAE: four environments, six steps, every kind of episode end --------------
EPISODES_N, EPISODES_T = 4, 6
TERMINAL = {(2, 0)}  # (step, env): a collision or a goal
TIME_OUTS = {(3, 1), (EPISODES_T - 1, 3)}  # a time-out inside the rollout and one on its last step
FAULTS = {(1, 2)}  # a simulation fault


def _episodes_rollout(alg: NearMissPPO) -> dict[str, np.ndarray]:
    """Feed ``alg`` the rollout above as the environment delivers it; what the test needs to recompute it.

    The environment's reward and penalty of a faulted step are 0 (``warehouse_mj_train.vecenv``);
    at every episode end the next observation is a new episode's and the true final observation,
    in ``final_observations``, is another.
    """
    n, steps = EPISODES_N, EPISODES_T
    g = torch.Generator().manual_seed(7)
    rewards = torch.rand(steps, n, generator=g) - 0.5
    penalties = torch.rand(steps, n, generator=g)
    dones = torch.zeros(steps, n, dtype=torch.bool)
    time_outs = torch.zeros(steps, n, dtype=torch.bool)
    faults = torch.zeros(steps, n, dtype=torch.bool)
    for t, e in TERMINAL | TIME_OUTS | FAULTS:
        dones[t, e] = True
    for t, e in TIME_OUTS:
        time_outs[t, e] = True
    for t, e in FAULTS:
        faults[t, e] = True
        rewards[t, e] = penalties[t, e] = 0.0
    observations = [_obs(100 + t, n) for t in range(steps + 1)]
    finals = [_obs(200 + t, n) for t in range(steps)]
    with torch.inference_mode():
        for t in range(steps):
            alg.act(observations[t])
            final = observations[t + 1].clone()
            final["proprio"][dones[t]] = finals[t]["proprio"][dones[t]]
            extras = {
                "time_outs": time_outs[t],
                "faults": faults[t],
                "near_miss_penalty": penalties[t],
                "final_observations": final,
            }
            alg.process_env_step(observations[t + 1], rewards[t], dones[t], extras)
        values = torch.stack([alg.critic(o).squeeze(-1) for o in observations])
        final_values = torch.stack([alg.critic(f).squeeze(-1) for f in finals])
    out = {"rewards": rewards, "penalties": penalties, "dones": dones, "time_outs": time_outs, "faults": faults}
    out = {k: v.numpy().astype(np.float64) if v.is_floating_point() else v.numpy() for k, v in out.items()}
    out["values"] = values[:steps].numpy().astype(np.float64)
    out["last_values"] = values[steps].numpy().astype(np.float64)
    out["final_values"] = final_values.numpy().astype(np.float64)
    out["last_obs"] = observations[steps]
    return out


def _numpy_gae(r: dict[str, np.ndarray], gamma: float, lam: float) -> np.ndarray:
    """GAE written out per environment and step, with each kind of episode end spelled out.

    - running: delta = r + gamma V(s_t+1) - V(s_t) (the rollout's last step: V of the observation after it),
      and the next step's advantage carries back with gamma lam;
    - a time-out: delta = r + gamma V(final observation) - V(s_t), nothing carries across the end;
    - a terminal end: delta = r - V(s_t);
    - a fault: no signal, delta = 0 (its reward is the critic's own value).
    """
    steps, n = r["rewards"].shape
    advantages = np.zeros((steps, n))
    for e in range(n):
        carried = 0.0
        for t in reversed(range(steps)):
            value = r["values"][t, e]
            if r["faults"][t, e]:
                delta, carries = 0.0, False
            elif r["time_outs"][t, e]:
                delta, carries = r["rewards"][t, e] + gamma * r["final_values"][t, e] - value, False
            elif r["dones"][t, e]:
                delta, carries = r["rewards"][t, e] - value, False
            else:
                following = r["last_values"][e] if t == steps - 1 else r["values"][t + 1, e]
                delta, carries = r["rewards"][t, e] + gamma * following - value, True
            carried = delta + (gamma * lam * carried if carries else 0.0)
            advantages[t, e] = carried
    return advantages


def _episodes_algorithm(mode: str, lam: float, **kwargs) -> NearMissPPO:
    return _algorithm(mode, lam, n=EPISODES_N, steps=EPISODES_T, **kwargs)


def test_step_mode_subtracts_lambda_p_from_an_independent_gae_with_time_outs_and_a_fault():
    lam = 0.7
    alg = _episodes_algorithm("step", lam, normalize_advantage_per_mini_batch=True)  # raw advantages
    r = _episodes_rollout(alg)
    with torch.inference_mode():
        alg.compute_returns(r["last_obs"])
    gae = _numpy_gae(r, GAMMA, GAE_LAMBDA)
    np.testing.assert_allclose(alg.storage.advantages[..., 0].numpy(), gae - lam * r["penalties"], atol=1e-5)
    # the critic learns the reward's returns: no P in them
    np.testing.assert_allclose(alg.storage.returns[..., 0].numpy(), gae + r["values"], atol=1e-5)
    assert alg.near_miss_lambda == lam
    t, e = next(iter(FAULTS))
    assert alg.storage.advantages[t, e, 0] == 0.0  # the fault: no advantage at all
    assert alg.storage.returns[t, e, 0] == pytest.approx(r["values"][t, e], abs=1e-6)  # the critic's own value
    # the expectation is not blind to what it checks: the ends change the advantages
    assert np.abs(gae - _numpy_gae({**r, "dones": np.zeros_like(r["dones"])}, GAMMA, GAE_LAMBDA)).max() > 0.05


def test_whole_batch_normalisation_comes_after_the_term():
    lam = 0.4
    alg = _episodes_algorithm("step", lam)
    r = _episodes_rollout(alg)
    with torch.inference_mode():
        alg.compute_returns(r["last_obs"])
    raw = _numpy_gae(r, GAMMA, GAE_LAMBDA) - lam * r["penalties"]
    expected = (raw - raw.mean()) / (raw.std(ddof=1) + 1e-8)
    np.testing.assert_allclose(alg.storage.advantages[..., 0].numpy(), expected, atol=1e-5)
    assert alg.normalize_advantage_per_mini_batch is False  # the flag is restored


def test_off_mode_leaves_the_advantage_without_the_term():
    alg = _episodes_algorithm("off", 5.0, normalize_advantage_per_mini_batch=True)
    r = _episodes_rollout(alg)
    with torch.inference_mode():
        alg.compute_returns(r["last_obs"])
    np.testing.assert_allclose(alg.storage.advantages[..., 0].numpy(), _numpy_gae(r, GAMMA, GAE_LAMBDA), atol=1e-5)


def _log_prob(actor: MLPModel, obs: TensorDict, actions: torch.Tensor) -> torch.Tensor:
    """log N(actions; mean, std) summed over the action dimensions, written out."""
    mean = actor(obs)
    std = actor.distribution.std_param
    return (-0.5 * ((actions - mean) / std) ** 2 - torch.log(std) - 0.5 * math.log(2 * math.pi)).sum(-1)


def test_update_follows_the_clipped_surrogate_gradient_of_a_minus_lambda_p():
    """One epoch on one mini-batch: the actor's gradient is that of PPO's clipped surrogate, by hand, on the
    normalised A - lambda P; the policy moved (0.3 noise on its weights) so that the clip bites on some samples."""
    lam, clip = 1.5, 0.2
    alg = _episodes_algorithm(
        "step", lam, num_learning_epochs=1, num_mini_batches=1, clip_param=clip,
        entropy_coef=0.0, max_grad_norm=1e9,
    )  # fmt: skip
    # the rollout's actions and observations, as act() returns and sees them
    seen, acted = [], []
    act = alg.act

    def recording_act(obs: TensorDict) -> torch.Tensor:
        actions = act(obs)
        seen.append(obs.clone())
        acted.append(actions.clone())
        return actions

    alg.act = recording_act
    r = _episodes_rollout(alg)
    with torch.inference_mode():
        alg.compute_returns(r["last_obs"])
    old = copy.deepcopy(alg.actor)
    g = torch.Generator().manual_seed(11)
    with torch.no_grad():
        for parameter in alg.actor.mlp.parameters():
            parameter.add_(0.3 * torch.randn(parameter.shape, generator=g))
    moved = copy.deepcopy(alg.actor)
    alg.update()
    ours = {name: p.grad.clone() for name, p in alg.actor.named_parameters() if p.grad is not None}

    obs = torch.cat([o["proprio"] for o in seen])
    obs = TensorDict({"proprio": obs}, batch_size=[len(obs)])
    actions = torch.cat(acted)

    def surrogate_gradient(advantages: np.ndarray) -> dict[str, torch.Tensor]:
        a = torch.as_tensor((advantages - advantages.mean()) / (advantages.std(ddof=1) + 1e-8)).float().reshape(-1)
        with torch.no_grad():
            old_log_prob = _log_prob(old, obs, actions)
        model = copy.deepcopy(moved)
        ratio = torch.exp(_log_prob(model, obs, actions) - old_log_prob)
        loss = torch.max(-a * ratio, -a * ratio.clamp(1 - clip, 1 + clip)).mean()
        loss.backward()
        clipped = ((ratio < 1 - clip) | (ratio > 1 + clip)).detach()
        assert 0 < int(clipped.sum()) < len(clipped)  # the clip is exercised, and not on every sample
        return {name: p.grad for name, p in model.named_parameters() if p.grad is not None}

    gae = _numpy_gae(r, GAMMA, GAE_LAMBDA)
    expected = surrogate_gradient(gae - lam * r["penalties"])
    without_term = surrogate_gradient(gae)
    assert set(ours) == set(expected)
    for name in expected:
        torch.testing.assert_close(ours[name], expected[name], atol=1e-5, rtol=1e-4)
    # the term matters to the gradient: the test could tell A from A - lambda P
    assert max(float((expected[k] - without_term[k]).abs().max()) for k in expected) > 1e-2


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


@pytest.mark.parametrize("mode", ["step", "gae"])
def test_time_outs_bootstrap_from_the_final_observation_and_a_fault_has_no_td_error(mode):
    """Env 0 times out, env 1 faults (reward and penalty 0, as the environment delivers them), env 2 runs on."""
    alg = _algorithm(mode, 0.0)
    gamma = alg.gamma
    obs, final = _obs(1), _obs(99)
    penalty = torch.tensor([0.3, 0.0, 0.2])
    with torch.inference_mode():
        alg.act(obs)
        pre_step_value = alg.transition.values.squeeze(-1).clone()
        extras = {
            "time_outs": torch.tensor([True, False, False]),
            "faults": torch.tensor([False, True, False]),
            "near_miss_penalty": penalty,
            "final_observations": final,
        }
        rewards = torch.tensor([1.0, 0.0, 1.0])
        alg.process_env_step(_obs(2), rewards, torch.tensor([True, True, False]), extras)
        final_value = alg.critic(final).squeeze(-1)
    stored = alg.storage.rewards[0, :, 0]
    torch.testing.assert_close(stored[0], 1.0 + gamma * final_value[0])
    # done, so the TD error is r - V(s_t): exactly 0 for the fault (gamma V(s_t) would leave (gamma - 1) V(s_t))
    assert stored[1] - alg.storage.values[0, 1, 0] == 0.0
    assert abs(float(pre_step_value[1])) > 1e-3  # a zero value would hide the difference
    assert stored[2] == 1.0  # a step that neither timed out nor faulted keeps the environment's reward
    if mode == "gae":
        with torch.inference_mode():
            final_penalty_value = alg.penalty_critic(final).squeeze(-1)
        targets, values = alg.penalty_rewards[0, :, 0], alg.penalty_values[0, :, 0]
        torch.testing.assert_close(targets[0], penalty[0] + gamma * final_penalty_value[0])
        assert targets[1] - values[1] == 0.0  # the penalty critic sees no signal from the fault either
        assert abs(float(values[1])) > 1e-3
        assert targets[2] == penalty[2]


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


def _optimizers(alg: NearMissPPO) -> list[torch.optim.Optimizer]:
    return [alg.optimizer] + ([alg.penalty_optimizer] if alg.penalty_critic is not None else [])


def test_the_optimisers_step_all_tensors_at_once_and_land_where_the_loop_lands():
    """foreach Adam (issue 21: cheaper on the CPU) moves every parameter as the per-tensor loop does, to the bit."""
    fast, loop = _episodes_algorithm("gae", 0.3), _episodes_algorithm("gae", 0.3)
    for alg, foreach in ((fast, True), (loop, False)):
        assert all(g["foreach"] is True for o in _optimizers(alg) for g in o.param_groups)
        for optimizer in _optimizers(alg):
            for group in optimizer.param_groups:
                group["foreach"] = foreach
        torch.manual_seed(1)  # the same sampled actions and mini-batches for both
        r = _episodes_rollout(alg)
        with torch.inference_mode():
            alg.compute_returns(r["last_obs"])
        alg.update()
    for model in ("actor", "critic", "penalty_critic"):
        fast_state, loop_state = getattr(fast, model).state_dict(), getattr(loop, model).state_dict()
        assert all(torch.equal(fast_state[k], loop_state[k]) for k in fast_state), model
    untrained = _episodes_algorithm("gae", 0.3).actor.state_dict()
    assert not all(torch.equal(fast.actor.state_dict()[k], untrained[k]) for k in untrained)  # the update moved it
    # a checkpoint whose groups were saved with torch's default (None) still steps at once after loading
    saved = loop.save()
    other = _episodes_algorithm("gae", 0.3)
    other.load(saved)
    assert all(g["foreach"] is True for o in _optimizers(other) for g in o.param_groups)


@pytest.mark.parametrize(("desired_kl", "moves"), [(1e-9, "down"), (10.0, "up")])
def test_the_adaptive_learning_rate_follows_desired_kl(desired_kl, moves):
    """rsl-rl adapts the step size to the KL only while ``schedule == "adaptive"``: the lambda schedule
    must not take that attribute's name (it did, and every run trained at a fixed learning rate)."""
    alg = _episodes_algorithm("step", 0.2, schedule="adaptive", desired_kl=desired_kl, learning_rate=1e-3)
    assert alg.schedule == "adaptive"
    r = _episodes_rollout(alg)
    with torch.inference_mode():
        alg.compute_returns(r["last_obs"])
    alg.update()
    assert alg.learning_rate < 1e-3 if moves == "down" else alg.learning_rate > 1e-3
    assert alg.optimizer.param_groups[0]["lr"] == alg.learning_rate


def test_the_fixed_schedule_keeps_the_learning_rate_whatever_the_kl():
    """The presets' ``schedule: fixed``: the step stays at ``learning_rate``, as it did in every run
    trained before the name clash with rsl-rl's ``schedule`` was fixed."""
    alg = _episodes_algorithm("step", 0.2, schedule="fixed", desired_kl=1e-9, learning_rate=1e-3)
    r = _episodes_rollout(alg)
    with torch.inference_mode():
        alg.compute_returns(r["last_obs"])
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
