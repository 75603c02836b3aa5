"""Near-miss PPO: rsl-rl's PPO with the near-miss penalty in the policy's advantage (paper, section 3.2).

Plugged in by ``class_name`` (``"warehouse_mj_train.ppo:NearMissPPO"``), no fork of rsl-rl: the
subclass records each step's penalty P_t as the environment delivers it (``process_env_step``) and
changes the advantage after rsl-rl's GAE (``compute_returns``), where the mini-batch generator
picks it up; ``update`` is rsl-rl's own.

Modes (``near_miss_mode``):

- ``step``, the paper's formula: the policy loss uses A_t - lambda P_t. P_t is subtracted from the
  raw GAE advantages *before* their normalisation, so lambda stays in reward units (comparable with
  a reward-shaped weight) and the term cannot shift every sample's normalised advantage, which
  PPO's clip would turn into bias (``shared/notes/rsl-rl.md``). The returns the critic learns stay
  those of the reward: the critic values the task, the term shapes only the policy.
- ``gae``, our extension: a second critic (a fresh copy of the critic's network) learns the
  discounted penalty V_P, so the value side anticipates near-misses; the policy uses
  A_reward - lambda A_P, both by GAE with the same gamma and lambda_GAE; the penalty critic is
  trained on its own GAE returns, with its own optimiser, before each PPO update.
- ``off``: rsl-rl's PPO (the binary and reward-shaped baselines use it, so every run shares one code path).

Anchor (``anchor``, set by the trainer for a distilled student with ``distill.anchor_learning_rate``
> 0): after rsl-rl's update, one pass over the rollout in the PPO's mini-batches pulls the actor
back towards a frozen copy of the distilled student, minimising ``|tanh(mean) - tanh(mean_student)|^2``
(the distillation's loss, with the student as the label) with its own Adam at that learning rate.
Its own optimiser, and a learning rate rather than a loss weight, because Adam's steps are
blind to a loss's scale: how far the anchor pulls each iteration is its learning rate times its
steps, against the PPO's. The PPO stage was what lost the reality gap (issue 23: the student kept
45.5%, its fine-tuning 13.1%); the anchor bounds how far fine-tuning wanders from the imitation.

lambda comes from a :class:`~warehouse_mj_train.schedule.LambdaSchedule` fed with every finished
episode's success; it advances once per iteration, is saved in ``save()`` and restored by ``load()``.

Bootstrapping: rsl-rl bootstraps a time-out with gamma V(s_t) of the pre-step observation. Here a
time-out adds gamma V(s_T) of the true final observation (``extras["final_observations"]``) instead.
A fault (a simulation reset, no outcome of the policy) ends its episode (done) with the reward
V(s_t) in place of the environment's: its TD error r - V(s_t) is then exactly 0, so the faulted
step has no advantage and its return is the critic's own value (no learning signal either way),
and the step before it bootstraps from V(s_t) as if the episode had gone on. (Until this was
fixed the fault *added* gamma V(s_t) to the reward, a TD error of (gamma - 1) V(s_t), not 0; a
run without faults is unchanged.) The penalty critic's target in ``gae`` mode is treated alike
(see ``warehouse_mj_train.vecenv``).
"""

from __future__ import annotations

import copy
from typing import Any

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage
from tensordict import TensorDict
from torch import nn

from warehouse_mj_train.schedule import LambdaSchedule

MODES = ("off", "step", "gae")


class NearMissPPO(PPO):
    """rsl-rl PPO whose policy advantage is A - lambda P (``step``) or A - lambda A_P (``gae``)."""

    def __init__(
        self,
        actor: MLPModel,
        critic: MLPModel,
        storage: RolloutStorage,
        near_miss_mode: str = "step",
        lambda_schedule: dict[str, Any] | None = None,
        penalty_learning_rate: float = 1e-3,
        **ppo_kwargs: Any,
    ) -> None:
        super().__init__(actor, critic, storage, **ppo_kwargs)
        _step_all_tensors_at_once(self.optimizer)  # rsl-rl's, built without the choice
        if near_miss_mode not in MODES:
            raise ValueError(f"near_miss_mode must be one of {', '.join(MODES)}, got {near_miss_mode!r}")
        self.near_miss_mode = near_miss_mode
        # not ``self.schedule``: rsl-rl's PPO keeps its learning-rate schedule ("adaptive") under that name
        self.lambda_schedule = LambdaSchedule(**(lambda_schedule or {}))
        shape = (storage.num_transitions_per_env, storage.num_envs, 1)
        self.penalties = torch.zeros(shape, device=self.device)  # P_t as delivered, per transition
        self.near_miss_lambda = self.lambda_schedule.value  # the lambda the last advantage used
        self.penalty_critic: MLPModel | None = None
        if near_miss_mode == "gae":
            self.penalty_critic = _fresh_copy(critic).to(self.device)
            self.penalty_optimizer = torch.optim.Adam(
                self.penalty_critic.parameters(), lr=penalty_learning_rate, foreach=True
            )
            self.penalty_rewards = torch.zeros(shape, device=self.device)  # P_t plus its bootstraps
            self.penalty_values = torch.zeros(shape, device=self.device)
            self.penalty_returns = torch.zeros(shape, device=self.device)
            self._penalty_value: torch.Tensor | None = None
        self.anchor_actor: MLPModel | None = None
        self._anchor_optimizer_state: dict | None = None  # a checkpoint's, until anchor() builds the optimiser

    def anchor(self, student: MLPModel, learning_rate: float) -> None:
        """Pull the actor towards ``student`` (a frozen copy is kept) after every update, at ``learning_rate``."""
        if not learning_rate > 0.0:
            raise ValueError(f"the anchor's learning rate must be positive, got {learning_rate}")
        self.anchor_actor = copy.deepcopy(student).to(self.device).eval()
        for parameter in self.anchor_actor.parameters():
            parameter.requires_grad_(False)
        self.anchor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=learning_rate, foreach=True)
        if self._anchor_optimizer_state is not None:  # a resumed run's
            self.anchor_optimizer.load_state_dict(self._anchor_optimizer_state)
            _step_all_tensors_at_once(self.anchor_optimizer)

    # ----- rollout ---------------------------------------------------------------------------
    def act(self, obs: TensorDict) -> torch.Tensor:
        """rsl-rl's act; in ``gae`` mode also the penalty critic's value of the observation."""
        actions = super().act(obs)
        if self.penalty_critic is not None:
            self._penalty_value = self.penalty_critic(obs).detach()
        return actions

    def process_env_step(
        self, obs: TensorDict, rewards: torch.Tensor, dones: torch.Tensor, extras: dict[str, Any]
    ) -> None:
        """Record P_t at this transition, bootstrap time-outs from V(s_T), faults get r = V(s_t); then rsl-rl's step."""
        step = self.storage.step
        penalty = extras["near_miss_penalty"].to(self.device).float()
        self.penalties[step, :, 0] = penalty
        time_outs = extras["time_outs"].to(self.device).float()
        faults = extras["faults"].to(self.device).float()
        rewards = rewards.clone()
        penalty_target = penalty.clone()
        if time_outs.any():
            final = extras["final_observations"].to(self.device)
            rewards += self.gamma * self.critic(final).detach().squeeze(-1) * time_outs
            if self.penalty_critic is not None:
                penalty_target += self.gamma * self.penalty_critic(final).detach().squeeze(-1) * time_outs
        if faults.any():
            # done with r = V(s_t): a TD error of exactly 0 (r + gamma V(s_t) would leave (gamma - 1) V(s_t))
            faulted = faults.bool()
            rewards = torch.where(faulted, self.transition.values.squeeze(-1), rewards)
            if self.penalty_critic is not None:
                penalty_target = torch.where(faulted, self._penalty_value.squeeze(-1), penalty_target)
        if self.penalty_critic is not None:
            self.penalty_rewards[step, :, 0] = penalty_target
            self.penalty_values[step] = self._penalty_value
        self.lambda_schedule.record(extras.get("finished_success", ()))
        # rsl-rl would add its own pre-step bootstrap for "time_outs": done above, so leave it out
        super().process_env_step(obs, rewards, dones, {k: v for k, v in extras.items() if k != "time_outs"})

    # ----- advantages ------------------------------------------------------------------------
    def compute_returns(self, obs: TensorDict) -> None:
        """rsl-rl's GAE, then A - lambda P (or A - lambda A_P) before the normalisation rsl-rl would do."""
        normalize_whole_batch = not self.normalize_advantage_per_mini_batch
        self.normalize_advantage_per_mini_batch = True  # the parent leaves the raw advantages
        try:
            super().compute_returns(obs)
        finally:
            self.normalize_advantage_per_mini_batch = not normalize_whole_batch
        st = self.storage
        self.near_miss_lambda = self.lambda_schedule.advance()
        if self.near_miss_mode == "step":
            st.advantages = st.advantages - self.near_miss_lambda * self.penalties
        elif self.near_miss_mode == "gae":
            penalty_advantages = self._penalty_gae(obs)
            st.advantages = st.advantages - self.near_miss_lambda * penalty_advantages
        if normalize_whole_batch:
            st.advantages = (st.advantages - st.advantages.mean()) / (st.advantages.std() + 1e-8)

    def _penalty_gae(self, obs: TensorDict) -> torch.Tensor:
        """GAE of the penalty with the penalty critic; writes its returns (the penalty critic's targets)."""
        st = self.storage
        last_values = self.penalty_critic(obs).detach()
        advantage = torch.zeros_like(last_values)
        advantages = torch.zeros_like(self.penalty_values)
        for step in reversed(range(st.num_transitions_per_env)):
            next_values = last_values if step == st.num_transitions_per_env - 1 else self.penalty_values[step + 1]
            not_terminal = 1.0 - st.dones[step].float()
            delta = self.penalty_rewards[step] + not_terminal * self.gamma * next_values - self.penalty_values[step]
            advantage = delta + not_terminal * self.gamma * self.lam * advantage
            advantages[step] = advantage
        self.penalty_returns = advantages + self.penalty_values
        return advantages

    # ----- update ----------------------------------------------------------------------------
    def update(self) -> dict[str, float]:
        """rsl-rl's update (after fitting the penalty critic in ``gae`` mode); adds the near-miss figures."""
        penalty_loss = self._fit_penalty_critic() if self.penalty_critic is not None else None
        mean_penalty = float(self.penalties.mean())
        losses = super().update()
        if self.anchor_actor is not None and any(p.requires_grad for p in self.actor.parameters()):
            losses["anchor"] = self._pull_to_anchor()
        losses["near_miss_lambda"] = self.near_miss_lambda
        losses["near_miss_penalty"] = mean_penalty
        if penalty_loss is not None:
            losses["penalty_value"] = penalty_loss
        return losses

    def _pull_to_anchor(self) -> float:
        """One pass of the rollout's mini-batches towards the student; the mean squared distance before it.

        Reads the rollout's observations, which rsl-rl's ``storage.clear()`` leaves in place (it
        only rewinds the write cursor).
        """
        observations = self.storage.observations.flatten(0, 1)
        with torch.no_grad():
            targets = torch.tanh(self.anchor_actor(observations))
        size = observations.batch_size[0]
        mini = size // self.num_mini_batches
        order = torch.randperm(self.num_mini_batches * mini, device=self.device)
        total = 0.0
        for i in range(self.num_mini_batches):
            idx = order[i * mini : (i + 1) * mini]
            distance = (torch.tanh(self.actor(observations[idx])) - targets[idx]).pow(2).sum(dim=1).mean()
            self.anchor_optimizer.zero_grad()
            distance.backward()
            nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
            self.anchor_optimizer.step()
            total += distance.item()
        return total / self.num_mini_batches

    def _fit_penalty_critic(self) -> float:
        """Regress V_P on the penalty's GAE returns: the PPO epochs and mini-batches, plain MSE."""
        st = self.storage
        observations = st.observations.flatten(0, 1)
        targets = self.penalty_returns.flatten(0, 1)
        size = observations.batch_size[0]
        mini = size // self.num_mini_batches
        total, count = 0.0, 0
        for _ in range(self.num_learning_epochs):
            order = torch.randperm(self.num_mini_batches * mini, device=self.device)
            for i in range(self.num_mini_batches):
                idx = order[i * mini : (i + 1) * mini]
                loss = (self.penalty_critic(observations[idx]) - targets[idx]).pow(2).mean()
                self.penalty_optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(self.penalty_critic.parameters(), self.max_grad_norm)
                self.penalty_optimizer.step()
                total += loss.item()
                count += 1
        self.penalty_critic.update_normalization(observations)
        return total / max(count, 1)

    # ----- state -----------------------------------------------------------------------------
    def save(self) -> dict:
        """rsl-rl's state plus the lambda schedule (plain data) and the penalty critic."""
        saved = super().save()
        saved["near_miss_state"] = {"mode": self.near_miss_mode, "schedule": self.lambda_schedule.state_dict()}
        if self.penalty_critic is not None:
            saved["penalty_critic_state_dict"] = self.penalty_critic.state_dict()
            saved["penalty_optimizer_state_dict"] = self.penalty_optimizer.state_dict()
        if self.anchor_actor is not None:  # the student itself is the run's student.pt
            saved["anchor_optimizer_state_dict"] = self.anchor_optimizer.state_dict()
        return saved

    def load(self, loaded_dict: dict, load_cfg: dict | None = None, strict: bool = True) -> bool:
        """Restore ``save()``'s state: rsl-rl's, then lambda and the penalty critic."""
        load_iteration = super().load(loaded_dict, load_cfg, strict)
        _step_all_tensors_at_once(self.optimizer)  # a checkpoint's groups carry the choice they were saved with
        state = loaded_dict.get("near_miss_state")
        if state is not None:
            if state["mode"] != self.near_miss_mode:
                raise ValueError(
                    f"checkpoint was trained in near-miss mode {state['mode']!r}, not {self.near_miss_mode!r}"
                )
            self.lambda_schedule.load_state_dict(state["schedule"])
            self.near_miss_lambda = self.lambda_schedule.value
        if self.penalty_critic is not None and "penalty_critic_state_dict" in loaded_dict:
            self.penalty_critic.load_state_dict(loaded_dict["penalty_critic_state_dict"], strict=strict)
            self.penalty_optimizer.load_state_dict(loaded_dict["penalty_optimizer_state_dict"])
            _step_all_tensors_at_once(self.penalty_optimizer)
        self._anchor_optimizer_state = loaded_dict.get("anchor_optimizer_state_dict")  # for anchor() after loading
        return load_iteration

    def train_mode(self) -> None:
        """Train mode for every learnable model, the penalty critic included."""
        super().train_mode()
        if self.penalty_critic is not None:
            self.penalty_critic.train()

    def eval_mode(self) -> None:
        """Evaluation mode for every learnable model."""
        super().eval_mode()
        if self.penalty_critic is not None:
            self.penalty_critic.eval()


def _step_all_tensors_at_once(optimizer: torch.optim.Optimizer) -> None:
    """Let ``optimizer`` update all its tensors with torch's ``_foreach`` kernels.

    torch picks them by itself only on accelerators; on the CPU it loops over the parameters in
    Python: 1.05 ms a step against 0.69 ms (issue 21), 16 steps an iteration. The same arithmetic
    per element, so the same parameters to the bit. It lives in the parameter groups, which
    ``load_state_dict`` replaces with a checkpoint's (an older one says ``foreach: None``): set
    again after every load.
    """
    optimizer.defaults["foreach"] = True
    for group in optimizer.param_groups:
        group["foreach"] = True


def _fresh_copy(model: nn.Module) -> nn.Module:
    """A copy of ``model`` with freshly initialised weights (its own start, not the critic's)."""
    fresh = copy.deepcopy(model)
    for module in fresh.modules():
        if module is not fresh and hasattr(module, "reset_parameters"):
            module.reset_parameters()
    return fresh
