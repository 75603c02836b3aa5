"""Configuration of the navigation environment: one plain dataclass, loadable from a dict or YAML.

Every threshold the task uses lives here (or in the preset files it names), never in code.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from warehouse_mj import validation
from warehouse_mj.densities import DEFAULT_PEOPLE_BEHAVIOUR, DENSITIES, PEOPLE_BEHAVIOURS, people_attentive_fraction
from warehouse_mj.errors import UserError
from warehouse_mj.observation import ObservationSpec
from warehouse_mj.presets import ENVIRONMENT, load_preset

if TYPE_CHECKING:
    from warehouse_mj.obstacles.people import PeopleConfig

DEFAULT_REWARD_WEIGHTS = {
    "progress": 1.0,  # per metre of route distance gained
    "success": 10.0,  # once, on reaching the goal
    "collision": -10.0,  # once, on any contact (binary, as in the paper's baseline)
    "time": -0.01,  # per control step
}


@dataclass(frozen=True)
class EnvConfig:
    """Everything that defines the task; see README "The navigation environment"."""

    layout_preset: str = "medium"
    layout_seeds: tuple[int, ...] = (0,)  # environment i drives layout_seeds[i % len(layout_seeds)]
    layout_dir: str | None = None  # or a folder/file written by `warehouse-mj layout` (one layout)
    density: str = "medium"  # a name of warehouse_mj.densities.DENSITY_NAMES
    people: int | None = None  # explicit counts override the density
    agvs: int | None = None
    debris: int | None = None
    randomization: str = "nominal"  # preset name (none, nominal, sim2real) or a YAML path
    near_miss: str = "default"  # near-miss operator preset (default, day_shift, night_shift) or a YAML path
    control_hz: float = 10.0
    seed: int = 0
    min_route_m: float = 10.0  # start and goal at least this far apart along free space
    goal_tolerance_m: float = 0.3
    timeout_base_s: float = 15.0  # timeout = base + route length / (fraction x top speed)
    timeout_speed_fraction: float = 0.4
    lookahead_m: float = 1.75  # subgoal distance ahead along the global route
    spawn_keepout_m: float = 1.5  # no obstacle spawns this close to the start or goal
    reward_weights: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_REWARD_WEIGHTS))
    near_miss_reward_weight: float = 0.0  # > 0: the reward-shaped variant subtracts weight x P_t
    people_behaviour: str = DEFAULT_PEOPLE_BEHAVIOUR  # mixed, oblivious or attentive (warehouse_mj.densities)
    attentive_fraction: float | None = None  # an explicit share of attentive people overrides the behaviour's
    people_settings: dict[str, Any] = field(default_factory=dict)  # PeopleConfig fields to change (gait, attention)
    # Collision attribution: the robot counts as standing when its ground-truth speed was below
    # standing_speed_mps at the start of the contact's control period, whether it had just braked
    # there or stood for long (the record says how long).
    standing_speed_mps: float = 0.1
    threads: int = 0  # MuJoCo batch threads (0: all CPUs)
    # Also the "privileged" observation group (ground truth, warehouse_mj.privileged), for
    # critics and teachers in training only; off, the batch computes none of it.
    privileged: bool = False
    # What the policy reads (warehouse_mj.observation.ObservationSpec: scan_stack,
    # scan_spacing_steps, last_command); empty: the paper's observation.
    observation: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(cls, values: dict, source: str = "config") -> EnvConfig:
        """Build from a plain dict (rsl-rl style configs, YAML); one-line UserError on bad keys or values."""
        if not isinstance(values, dict):
            raise UserError(f"{source}: expected a mapping, got {type(values).__name__}")
        names = {f.name: f for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - set(names))
        if unknown:
            raise UserError(f"{source}: unknown environment option {unknown[0]!r}")
        values = dict(values)
        if "layout_seeds" in values and isinstance(values["layout_seeds"], list | tuple):
            values["layout_seeds"] = tuple(values["layout_seeds"])
        if isinstance(values.get("reward_weights"), dict):
            # A preset names the terms it changes; the others keep their defaults (set one to 0 to drop it).
            values["reward_weights"] = {**DEFAULT_REWARD_WEIGHTS, **values["reward_weights"]}
        config = cls(**values)
        config.validate(source)
        return config

    @classmethod
    def load(cls, path: str | Path) -> EnvConfig:
        """Read a YAML file of options (read by ``warehouse_mj.presets``, like the preset files)."""
        preset = load_preset(ENVIRONMENT, path)
        return cls.from_dict(preset.values, preset.source)

    def replace(self, **changes) -> EnvConfig:
        """A validated copy with some options changed."""
        config = dataclasses.replace(self, **changes)
        config.validate()
        return config

    def validate(self, source: str = "config") -> None:
        """One-line UserError unless every option is usable (rules: ``warehouse_mj.validation``)."""
        for name in ("control_hz", "min_route_m", "goal_tolerance_m", "timeout_speed_fraction", "lookahead_m"):
            validation.positive(getattr(self, name), name, source)
        for name in ("timeout_base_s", "spawn_keepout_m", "near_miss_reward_weight"):
            validation.non_negative(getattr(self, name), name, source)
        if not self.layout_seeds or not all(validation.is_count(s) for s in self.layout_seeds):
            raise UserError(
                f"{source}: layout_seeds must be non-empty non-negative integers, got {self.layout_seeds!r}"
            )
        validation.count(self.seed, "seed", source)
        for name in ("people", "agvs", "debris"):
            if getattr(self, name) is not None:
                validation.count(getattr(self, name), name, source)
        validation.count(self.threads, "threads", source)
        if not isinstance(self.privileged, bool):
            raise UserError(f"{source}: privileged must be true or false, got {self.privileged!r}")
        validation.non_negative(self.standing_speed_mps, "standing_speed_mps", source)
        self.observation_spec(source)
        if self.people_behaviour not in PEOPLE_BEHAVIOURS:
            choices = ", ".join(PEOPLE_BEHAVIOURS)
            raise UserError(f"{source}: unknown people behaviour {self.people_behaviour!r}; choose one of {choices}")
        if self.attentive_fraction is not None:
            validation.bounded(self.attentive_fraction, "attentive_fraction", source, low=0.0, high=1.0)
        self.people_config(source)
        unknown = sorted(set(self.reward_weights) - set(DEFAULT_REWARD_WEIGHTS))
        if unknown:
            raise UserError(f"{source}: unknown reward term {unknown[0]!r}; terms: {', '.join(DEFAULT_REWARD_WEIGHTS)}")
        for name, weight in self.reward_weights.items():
            validation.finite_number(weight, f"reward weight {name}", source)

    def observation_spec(self, source: str = "config") -> ObservationSpec:
        """What the policy reads: ``observation`` as an ``ObservationSpec`` (one-line UserError if bad)."""
        return ObservationSpec.from_dict(self.observation, source)

    def people_config(self, source: str = "config") -> PeopleConfig:
        """The people's gait and attention: the defaults with ``people_settings`` applied."""
        from warehouse_mj.obstacles.people import PeopleConfig  # numba and OpenCV: only when asked

        return PeopleConfig.from_dict(self.people_settings, f"{source}: people_settings")

    def people_attentive_fraction(self) -> float:
        """The share of attentive people: ``attentive_fraction`` if set, else the behaviour's at this density."""
        if self.attentive_fraction is not None:
            return float(self.attentive_fraction)
        try:
            return people_attentive_fraction(self.people_behaviour, self.density)
        except KeyError:
            raise UserError(
                f"unknown obstacle density {self.density!r}; choose one of {', '.join(DENSITIES)}"
            ) from None
