"""The policy and value networks: a circular 1D-conv encoder over the lidar history, then rsl-rl's MLP.

The paper (section 3.2) stacks the last three scans, extracts spatial features with 1D
convolutions, concatenates them with the proprioceptive state and maps the result through fully
connected layers to the mean (and std) of the action distribution. :class:`ScanModel` is that
network as an rsl-rl 5.5.1 model, so ``OnPolicyRunner`` builds it from a plain config::

    {"class_name": "warehouse_mj_train.models:ScanModel", "hidden_dims": [128, 128], "activation": "elu",
     "obs_normalization": True, "encoder_channels": [8, 16], "range_max_m": 12.0, "distribution_cfg": {...}}

Observation groups (the env's, see ``warehouse_mj.observation``): ``scan`` (N, 3, 360) ranges / the
lidar's range_max in [0, 1], oldest scan first, beam k at k degrees counter-clockwise, and
``proprio`` (N, 4). ``range_max_m`` is that scale; it is a robot parameter, so it comes from the
MJCF (``default_actor_cfg`` reads ``warehouse_mj.robot.load_robot_spec().lidar_range_max_m``) and
the models take it as an explicit argument. The
runner's ``obs_groups`` names, per observation set, the groups a model reads, e.g.
``{"actor": ["scan", "proprio"], "critic": ["scan", "proprio"]}``. A model routes its one 3D group
(``scan_group``, (N, channels, beams)) to the encoder *unnormalised*: the scan is already in [0, 1]
and rsl-rl's running normaliser would only blur the near field. Every 2D group (``proprio``) is
concatenated, normalised by rsl-rl's ``EmpiricalNormalization`` when ``obs_normalization`` is on,
and joined with the encoder's features in front of the MLP.

The actor's deterministic output is the Gaussian mean in an unbounded space; :func:`squash_actions`
is the one map from it to the robot's action box, used by the training environment wrapper, by
``warehouse_mj_train.checkpoint.TorchPolicy`` and inside the exported ONNX graph, so all three agree.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import torch
from rsl_rl.models import MLPModel
from rsl_rl.modules import HiddenState
from rsl_rl.utils import resolve_nn_activation
from tensordict import TensorDict
from torch import nn

from warehouse_mj.robot import RobotSpec, load_robot_spec


def squash_actions(mean: torch.Tensor, low: torch.Tensor, high: torch.Tensor) -> torch.Tensor:
    """Map unbounded actor outputs to the action box: ``low + (tanh(mean) + 1) / 2 * (high - low)``.

    The one definition of the squashing: the policy is trained on raw Gaussian samples and the
    environment wrapper squashes them with this function, so deployment (TorchPolicy, ONNX) must
    squash the mean in exactly the same way. tanh keeps the map smooth and every command reachable;
    ``low``/``high`` broadcast against the last dimension of ``mean``.
    """
    return low + (torch.tanh(mean) + 1.0) * 0.5 * (high - low)


def default_distribution_cfg() -> dict[str, Any]:
    """The actor's Gaussian: rsl-rl's state-independent std, initialised and capped for tanh squashing.

    The std lives in pre-tanh space, where a std above about 1 mostly produces saturated actions on
    which the entropy bonus is free (stack.md: it grew from 0.55 to 1.56 in an hour): the cap keeps
    exploration meaningful.
    """
    return {"class_name": "GaussianDistribution", "init_std": 0.6, "std_type": "log", "std_range": [0.05, 1.0]}


def default_actor_cfg(robot: RobotSpec | None = None) -> dict[str, Any]:
    """A fresh actor config for ``train_cfg["actor"]``: small enough for PPO on two CPU cores.

    ``range_max_m`` is the lidar's, from ``robot`` (by default the robot's MJCF).
    """
    robot = robot or load_robot_spec()
    return {
        "class_name": "warehouse_mj_train.models:ScanModel",
        "hidden_dims": [128, 128],
        "activation": "elu",
        "obs_normalization": True,
        "encoder_channels": [8, 16],
        "range_max_m": robot.lidar_range_max_m,
        "distribution_cfg": default_distribution_cfg(),
    }


def default_critic_cfg(robot: RobotSpec | None = None) -> dict[str, Any]:
    """A fresh critic config for ``train_cfg["critic"]``: the actor's network without a distribution."""
    cfg = default_actor_cfg(robot)
    del cfg["distribution_cfg"]
    return cfg


def circular_pad(x: torch.Tensor, pad: int) -> torch.Tensor:
    """Pad the last (beam) axis by wrapping around: beam 359 is the neighbour of beam 0.

    Written as slices and a concat rather than ``padding_mode="circular"`` so that the ONNX graph
    holds nothing but Slice/Concat and exports the same on any opset.
    """
    if pad == 0:
        return x
    return torch.cat([x[..., -pad:], x, x[..., :pad]], dim=-1)


class CircularConv1d(nn.Module):
    """A Conv1d whose input wraps around the scan: features are the same at every bearing."""

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int, stride: int) -> None:
        super().__init__()
        if kernel_size % 2 != 1:
            raise ValueError(f"encoder kernel size must be odd (centred on a beam), got {kernel_size}")
        self.pad = kernel_size // 2
        self.conv = nn.Conv1d(in_channels, out_channels, kernel_size, stride=stride)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, C_in, L) -> (B, C_out, L / stride)."""
        return self.conv(circular_pad(x, self.pad))


class ScanEncoder(nn.Module):
    """Scan history (B, history, beams) -> a compact feature vector (B, feature_dim).

    Layers: optional near-field channels, then ``len(channels)`` circular stride-``stride`` convs with
    the activation, a max-pool to ``pool_bins`` sectors of bearing (max: the nearest obstacle in a
    sector is what matters), flatten, one linear layer with the activation.

    Near field: the scan is ranges / range_max_m (12 m on the diffbot), which squeezes the first
    metre into 0-0.08; the extra channels ``clamp(1 - r / near_field_m, 0, 1)`` per scan spread the
    close range over [0, 1] (stack.md: this halved early collisions in a prototype). ``range_max_m``
    is the scan's scale, the lidar's range_max (``RobotSpec.lidar_range_max_m``).
    """

    def __init__(
        self,
        history: int,
        beams: int,
        channels: Sequence[int] = (8, 16),
        kernel_size: int = 5,
        stride: int = 2,
        pool_bins: int = 18,
        feature_dim: int = 64,
        activation: str = "elu",
        near_field_m: float | None = 2.0,
        *,
        range_max_m: float,
    ) -> None:
        super().__init__()
        if not channels:
            raise ValueError("encoder_channels must name at least one conv layer")
        self.history = history
        self.beams = beams
        self.near_field_scale = range_max_m / near_field_m if near_field_m else 0.0
        in_channels = history * (2 if self.near_field_scale else 1)
        layers: list[nn.Module] = []
        length = beams
        for out_channels in channels:
            if length % stride:
                raise ValueError(f"{length} scan positions do not divide by the encoder stride {stride}")
            layers += [
                CircularConv1d(in_channels, out_channels, kernel_size, stride),
                resolve_nn_activation(activation),
            ]
            in_channels = out_channels
            length //= stride
        if length % pool_bins:
            raise ValueError(f"{length} positions after the convs do not divide into {pool_bins} pool bins")
        self.convs = nn.Sequential(*layers)
        self.pool_bins = pool_bins
        self.pool = nn.MaxPool1d(length // pool_bins)
        self.head = nn.Sequential(nn.Linear(in_channels * pool_bins, feature_dim), resolve_nn_activation(activation))
        self.output_dim = feature_dim

    def conv_features(self, scan: torch.Tensor) -> torch.Tensor:
        """The conv stack's output (B, channels[-1], beams / stride**layers), before pooling.

        Equivariant to rotation: rolling the scan by ``stride**layers`` beams rolls this by one.
        """
        x = scan
        if self.near_field_scale:
            x = torch.cat([x, torch.clamp(1.0 - x * self.near_field_scale, 0.0, 1.0)], dim=1)
        return self.convs(x)

    def forward(self, scan: torch.Tensor) -> torch.Tensor:
        """(B, history, beams) in [0, 1] -> (B, feature_dim)."""
        return self.head(torch.flatten(self.sector_max(self.conv_features(scan)), start_dim=1))

    def sector_max(self, features: torch.Tensor) -> torch.Tensor:
        """(B, C, L) -> (B, C, pool_bins): the largest feature of each sector of bearing.

        Two ways to one result: ``nn.MaxPool1d`` in inference and in eval mode, where it is the
        faster (and the exported ONNX graph's MaxPool); a max over a (pool_bins, L / pool_bins)
        view where a training model's gradients flow, whose forward and backward take 1.39 ms
        against max-pool's 1.76 ms on a PPO mini-batch (384 x 16 x 90, 2 threads; issue 21).
        Both pick the first of tied maxima, so values and gradients are the same to the bit
        (tests/train/test_models.py).
        """
        if self.training and features.requires_grad:
            return features.unflatten(-1, (self.pool_bins, -1)).max(dim=-1).values
        return self.pool(features)


class ScanModel(MLPModel):
    """rsl-rl model: circular conv encoder over the scan group + (normalised) 1D groups -> MLP.

    Used for both the actor (with ``distribution_cfg``, e.g. :func:`default_distribution_cfg`) and
    the critic (without). The observation set's groups are split by rank: exactly one 3D group,
    ``scan_group``, goes through the :class:`ScanEncoder` unnormalised; the 2D groups, in config
    order, are concatenated and go through rsl-rl's observation normaliser (if
    ``obs_normalization``) - so ``update_normalization`` keeps statistics of proprio only. The MLP
    sees ``[normalised 1D groups, scan features]``.

    Beyond ``MLPModel``'s arguments: ``encoder_channels`` (one circular conv per entry),
    ``encoder_kernel``, ``encoder_stride``, ``encoder_pool_bins``, ``encoder_features``,
    ``near_field_m`` (None or 0 for no near-field channels) and ``range_max_m`` (the scan's scale, the
    lidar's range_max: required, as configs from ``default_actor_cfg`` carry it).
    """

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, ...] | list[int] = (128, 128),
        activation: str = "elu",
        obs_normalization: bool = False,
        distribution_cfg: dict | None = None,
        scan_group: str = "scan",
        encoder_channels: Sequence[int] = (8, 16),
        encoder_kernel: int = 5,
        encoder_stride: int = 2,
        encoder_pool_bins: int = 18,
        encoder_features: int = 64,
        near_field_m: float | None = 2.0,
        *,
        range_max_m: float,
    ) -> None:
        # Set before MLPModel.__init__, which calls _get_obs_dim and _get_latent_dim.
        self.scan_group = scan_group
        self.encoder_features = encoder_features
        super().__init__(
            obs, obs_groups, obs_set, output_dim, hidden_dims, activation, obs_normalization, distribution_cfg
        )
        history, beams = obs[scan_group].shape[1:]
        self.scan_shape = (int(history), int(beams))
        self.encoder = ScanEncoder(
            int(history),
            int(beams),
            encoder_channels,
            encoder_kernel,
            encoder_stride,
            encoder_pool_bins,
            encoder_features,
            activation,
            near_field_m,
            range_max_m=range_max_m,
        )

    def get_latent(
        self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state: HiddenState = None
    ) -> torch.Tensor:
        """``[normalised 1D groups, encoder(scan)]``: the MLP's input."""
        features = self.encoder(obs[self.scan_group])
        if not self.obs_groups:
            return features
        return torch.cat([super().get_latent(obs), features], dim=-1)

    def update_normalization(self, obs: TensorDict) -> None:
        """Update the running statistics of the 1D groups (the scan is not normalised)."""
        if self.obs_groups:
            super().update_normalization(obs)

    def export_module(
        self, action_low: torch.Tensor | None = None, action_high: torch.Tensor | None = None
    ) -> nn.Module:
        """A self-contained copy for deployment: ``forward(scan, *groups_1d) -> output``.

        Holds the encoder, the normaliser, the MLP and the deterministic output (the mean); with
        an action box, also :func:`squash_actions`. Independent of this model (deep copies), in
        eval mode, on the CPU.
        """
        return ScanModelExport(self, action_low, action_high).cpu().eval()

    def as_onnx(self, verbose: bool = False) -> nn.Module:
        """rsl-rl's ONNX hook: the whole model (MLPModel's would silently drop the encoder), unsquashed."""
        module = ScanModelExport(self, None, None)
        module.verbose = verbose
        return module

    def as_jit(self) -> nn.Module:
        """Refused: MLPModel's TorchScript copy would silently drop the encoder; export ONNX instead."""
        raise NotImplementedError("ScanModel has no TorchScript export; use warehouse_mj_train.export.export_onnx")

    def _get_obs_dim(self, obs: TensorDict, obs_groups: dict[str, list[str]], obs_set: str) -> tuple[list[str], int]:
        """Split the set's groups: ``scan_group`` (3D) to the encoder, the 2D groups to the MLP."""
        active = list(obs_groups[obs_set])
        if self.scan_group not in active:
            raise ValueError(f"ScanModel needs the observation group {self.scan_group!r} in set {obs_set!r}: {active}")
        if obs[self.scan_group].dim() != 3:
            raise ValueError(
                f"'{self.scan_group}' must be (N, history, beams), got {tuple(obs[self.scan_group].shape)}"
            )
        self.input_groups = active
        groups_1d = []
        self.group_dims_1d = []
        obs_dim = 0
        for group in active:
            if group == self.scan_group:
                continue
            if obs[group].dim() != 2:
                raise ValueError(
                    f"ScanModel takes one 3D group and 2D groups, got {tuple(obs[group].shape)} for {group!r}"
                )
            groups_1d.append(group)
            self.group_dims_1d.append(int(obs[group].shape[-1]))
            obs_dim += self.group_dims_1d[-1]
        return groups_1d, obs_dim

    def _get_latent_dim(self) -> int:
        """MLP input width: the 1D groups plus the encoder's features."""
        return self.obs_dim + self.encoder_features


class ScanModelExport(nn.Module):
    """Deployment copy of a :class:`ScanModel`: plain tensors in, deterministic output out.

    ``forward(scan, *groups_1d)`` takes the scan group and then the 1D groups in the model's order
    (``input_names``), so the ONNX graph has one named input per observation group and no caller
    has to know how they are concatenated or normalised.
    """

    is_recurrent: bool = False

    def __init__(self, model: ScanModel, action_low: torch.Tensor | None, action_high: torch.Tensor | None) -> None:
        super().__init__()
        self.verbose = False
        self.encoder = copy.deepcopy(model.encoder)
        self.obs_normalizer = copy.deepcopy(model.obs_normalizer)
        self.mlp = copy.deepcopy(model.mlp)
        if model.distribution is not None:
            self.deterministic_output = model.distribution.as_deterministic_output_module()
        else:
            self.deterministic_output = nn.Identity()
        self.scan_group = model.scan_group
        self.groups_1d = list(model.obs_groups)
        self.scan_shape = model.scan_shape
        self.dims_1d = list(model.group_dims_1d)
        self.squash = action_low is not None and action_high is not None
        low = torch.as_tensor(action_low if self.squash else 0.0, dtype=torch.float32)
        high = torch.as_tensor(action_high if self.squash else 0.0, dtype=torch.float32)
        self.register_buffer("action_low", low.reshape(-1).clone())
        self.register_buffer("action_high", high.reshape(-1).clone())

    def forward(self, scan: torch.Tensor, *obs_1d: torch.Tensor) -> torch.Tensor:
        """Deterministic output for (B, history, beams) scans and the (B, d_i) 1D groups."""
        latent = self.encoder(scan)
        if obs_1d:
            latent = torch.cat([self.obs_normalizer(torch.cat(obs_1d, dim=-1)), latent], dim=-1)
        out = self.deterministic_output(self.mlp(latent))
        if self.squash:
            out = squash_actions(out, self.action_low, self.action_high)
        return out

    def get_dummy_inputs(self) -> tuple[torch.Tensor, ...]:
        """Zero inputs of batch 2 for tracing (2, not 1, so that no exporter specialises the batch)."""
        return (torch.zeros(2, *self.scan_shape), *(torch.zeros(2, d) for d in self.dims_1d))

    @property
    def input_names(self) -> list[str]:
        """The graph's inputs, one per observation group: with the env's groups ``["scan", "proprio"]``."""
        return [self.scan_group, *self.groups_1d]

    @property
    def output_names(self) -> list[str]:
        """The graph's output: ``action`` when squashed to the box, else the raw ``actions`` (rsl-rl's name)."""
        return ["action"] if self.squash else ["actions"]


def parameter_count(module: nn.Module) -> int:
    """Number of trainable parameters, for logs and reports."""
    return sum(p.numel() for p in module.parameters() if p.requires_grad)


__all__ = [
    "CircularConv1d",
    "ScanEncoder",
    "ScanModel",
    "ScanModelExport",
    "circular_pad",
    "default_actor_cfg",
    "default_critic_cfg",
    "default_distribution_cfg",
    "parameter_count",
    "squash_actions",
]
