"""The off-policy baselines' networks for Stable-Baselines3: the PPO presets' scan encoder, then SB3's MLPs.

SB3's TD3/DDPG policy is ``features extractor -> MLP`` for the actor (ending in tanh) and
``[features, action] -> MLP -> Q`` for the critic; SAC's actor is ``features extractor -> MLP``
(``latent_pi``) then a mean (``mu``) and a log-std head, squashed by tanh, and its critics are
TD3's. ``ScanFeaturesExtractor`` is the features
extractor that makes it the same network as the PPO presets' ``ScanModel``
(``warehouse_mj_train.models``): the scan history goes unnormalised through the same
``ScanEncoder`` class (circular 1D convs, near-field channels, max-pool by bearing, one linear
layer) with the same config keys (``encoder_channels``, ``encoder_kernel``, ``encoder_stride``,
``encoder_pool_bins``, ``encoder_features``, ``near_field_m``, ``range_max_m`` from the robot's
MJCF), and the proprio vector goes through rsl-rl's ``EmpiricalNormalization`` when
``obs_normalization`` is on; the MLP sees ``[normalised proprio, scan features]``, ScanModel's
order. ``sb3_policy_kwargs`` sets SB3's actor (``pi``) and critic (``qf``) MLPs to the preset's
``hidden_dims`` and ``activation`` (rsl-rl's names: ``elu`` is ``nn.ELU``).

What differs from the PPO side, and why:

- The normaliser's statistics are updated from every environment step's observations by the
  trainer (``update_normalization``), not by gradient descent, and copied to the critic and both
  target networks, so all four networks see one normalisation (SB3 gives each network its own
  extractor: actor and critic do not share one, like ScanModel's actor and critic). rsl-rl
  updates its normaliser in train mode only; SB3 collects in eval mode, so the update switches the
  normaliser to train mode for the call.
- DDPG's and TD3's actor is deterministic: SB3 explores with Gaussian noise added to the tanh
  output (in its [-1, 1] action units), where PPO samples a Gaussian before the squashing. SAC
  samples its Gaussian before the tanh, as PPO does; it is deployed by its mean.
- The critic is Q(s, a), SB3's ``ContinuousCritic``: the action (in [-1, 1]) is appended to the
  features in front of its MLP.

``Sb3ActorExport`` is the deterministic actor (SAC's mean) as the project's ONNX exporter wants it
(``warehouse_mj_train.export.export_policy_module``): ``forward(scan, proprio) -> action`` in the
action box, the encoder, normaliser and MLP deep-copied, SB3's final tanh and ``unscale_action``
replaced by ``squash_actions`` of the pre-tanh output, which is the same map (tested).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import Any

import torch
from gymnasium import spaces
from rsl_rl.modules import EmpiricalNormalization
from rsl_rl.utils import resolve_nn_activation
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from warehouse_mj_train.models import ScanEncoder, squash_actions
from warehouse_mj_train.off_policy_settings import ENCODER_KEYS


class ScanFeaturesExtractor(BaseFeaturesExtractor):
    """SB3 features extractor: ``[normalised proprio, ScanEncoder(scan)]`` (see the module docstring).

    The defaults are ScanModel's; ``range_max_m`` (the scan's scale, the lidar's range_max) is
    required, as the presets carry it from the robot's MJCF.
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        encoder_channels: Sequence[int] = (8, 16),
        encoder_kernel: int = 5,
        encoder_stride: int = 2,
        encoder_pool_bins: int = 18,
        encoder_features: int = 64,
        near_field_m: float | None = 2.0,
        activation: str = "elu",
        obs_normalization: bool = True,
        *,
        range_max_m: float,
    ) -> None:
        history, beams = (int(d) for d in observation_space["scan"].shape)
        proprio_dim = int(observation_space["proprio"].shape[0])
        super().__init__(observation_space, features_dim=proprio_dim + int(encoder_features))
        self.encoder = ScanEncoder(
            history,
            beams,
            encoder_channels,
            encoder_kernel,
            encoder_stride,
            encoder_pool_bins,
            encoder_features,
            activation,
            near_field_m,
            range_max_m=range_max_m,
        )
        self.scan_shape = (history, beams)
        self.proprio_dim = proprio_dim
        self.proprio_normalizer: nn.Module = EmpiricalNormalization(proprio_dim) if obs_normalization else nn.Identity()

    def forward(self, observations: Mapping[str, torch.Tensor]) -> torch.Tensor:
        """(B, proprio_dim + encoder_features): the MLP's input, in ScanModel's order."""
        return torch.cat([self.proprio_normalizer(observations["proprio"]), self.encoder(observations["scan"])], dim=-1)

    @torch.no_grad()
    def update_normalization(self, proprio: torch.Tensor) -> None:
        """Add a batch of proprio rows (B, proprio_dim) to the running statistics (no-op without normalisation)."""
        normalizer = self.proprio_normalizer
        if isinstance(normalizer, EmpiricalNormalization):
            was_training = normalizer.training
            normalizer.train(True)  # rsl-rl's update() learns in train mode only; SB3 collects in eval mode
            normalizer.update(proprio)
            normalizer.train(was_training)


# The actor class each algorithm's policy holds, named in an export's metadata.
ACTOR_CLASSES = {
    "ddpg": "stable_baselines3.td3.policies:Actor",
    "td3": "stable_baselines3.td3.policies:Actor",
    "sac": "stable_baselines3.sac.policies:Actor",
}


def sync_normalization(policy: Any) -> None:
    """Copy the actor's proprio statistics to the critic and the targets, after ``update_normalization``.

    ``policy`` is SB3's ``TD3Policy`` (actor, critic and a target of each) or ``SACPolicy`` (no
    actor target). Polyak averaging touches parameters only (and SB3 copies buffers named
    ``running_*``), so the normaliser's buffers are copied here, in full.
    """
    source = policy.actor.features_extractor.proprio_normalizer.state_dict()
    for name in ("actor_target", "critic", "critic_target"):
        if (net := getattr(policy, name, None)) is not None:
            net.features_extractor.proprio_normalizer.load_state_dict(source)


def sb3_policy_kwargs(network: Mapping[str, Any]) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` for a preset's ``network`` block: the extractor and both MLPs.

    ``hidden_dims`` gives the actor's (``pi``) and the critic's (``qf``) hidden layers, as the PPO
    presets give their actor and critic the same ``hidden_dims``; ``activation`` is a name that
    rsl-rl resolves (the PPO side's), handed to SB3 as the module class it wants.
    """
    hidden = [int(d) for d in network["hidden_dims"]]
    activation = str(network.get("activation", "elu"))
    extractor = {k: network[k] for k in ENCODER_KEYS if k in network}
    if "encoder_channels" in extractor:
        extractor["encoder_channels"] = tuple(int(c) for c in extractor["encoder_channels"])
    extractor["activation"] = activation
    extractor["obs_normalization"] = bool(network.get("obs_normalization", True))
    return {
        "net_arch": {"pi": hidden, "qf": list(hidden)},
        "activation_fn": type(resolve_nn_activation(activation)),
        "features_extractor_class": ScanFeaturesExtractor,
        "features_extractor_kwargs": extractor,
    }


class Sb3ActorExport(nn.Module):
    """Deployment copy of SB3's DDPG/TD3 actor or SAC's mean: ``forward(scan, proprio) -> action`` in the box.

    Deep copies of the actor's extractor (encoder and proprio normaliser) and of its MLP without
    the final tanh (TD3's ``mu`` less its Tanh; SAC's ``latent_pi`` then its mean head ``mu``); the
    output is ``squash_actions(pre_tanh, low, high)``, which equals SB3's
    ``unscale_action(tanh(pre_tanh))`` (``low + (a + 1) / 2 * (high - low)``). Eval mode, CPU.
    The interface (``input_names``, ``get_dummy_inputs``, ``forward(scan, *groups_1d)``) is
    ``ScanModelExport``'s, so both go through one exporter.
    """

    is_recurrent: bool = False

    def __init__(self, actor: nn.Module, action_low: torch.Tensor, action_high: torch.Tensor) -> None:
        super().__init__()
        extractor = actor.features_extractor
        if not isinstance(extractor, ScanFeaturesExtractor):
            raise TypeError(f"the SB3 actor export needs a ScanFeaturesExtractor, got {type(extractor).__name__}")
        self.encoder = copy.deepcopy(extractor.encoder)
        self.proprio_normalizer = copy.deepcopy(extractor.proprio_normalizer)
        self.pre_tanh = copy.deepcopy(_pre_tanh(actor))
        self.scan_shape = extractor.scan_shape
        self.proprio_dim = extractor.proprio_dim
        self.register_buffer("action_low", torch.as_tensor(action_low, dtype=torch.float32).reshape(-1).clone())
        self.register_buffer("action_high", torch.as_tensor(action_high, dtype=torch.float32).reshape(-1).clone())
        self.cpu().eval()

    def forward(self, scan: torch.Tensor, *obs_1d: torch.Tensor) -> torch.Tensor:
        """Commands (B, 2) for scans (B, history, beams) in [0, 1] and proprio (B, 4)."""
        (proprio,) = obs_1d
        features = torch.cat([self.proprio_normalizer(proprio), self.encoder(scan)], dim=-1)
        return squash_actions(self.pre_tanh(features), self.action_low, self.action_high)

    def get_dummy_inputs(self) -> tuple[torch.Tensor, ...]:
        """Zero inputs of batch 2 for tracing (2, not 1, so that no exporter specialises the batch)."""
        return torch.zeros(2, *self.scan_shape), torch.zeros(2, self.proprio_dim)

    @property
    def input_names(self) -> list[str]:
        """The graph's inputs: the environment's observation groups."""
        return ["scan", "proprio"]


def _pre_tanh(actor: nn.Module) -> nn.Sequential:
    """The actor's map from features to the action before SB3's tanh (see ``Sb3ActorExport``)."""
    if hasattr(actor, "latent_pi"):  # SAC: tanh(mu(latent_pi(features))) is its deterministic action
        if getattr(actor, "use_sde", False) or not isinstance(actor.mu, nn.Linear):
            raise TypeError("the SAC export takes a plain Gaussian actor (no gSDE, no clipped mean)")
        return nn.Sequential(*actor.latent_pi, actor.mu)
    layers = list(actor.mu)
    if not layers or not isinstance(layers[-1], nn.Tanh):
        raise TypeError("SB3's TD3 actor no longer ends with tanh: the export's squashing would be wrong")
    return nn.Sequential(*layers[:-1])


__all__ = ["ACTOR_CLASSES", "Sb3ActorExport", "ScanFeaturesExtractor", "sb3_policy_kwargs", "sync_normalization"]
