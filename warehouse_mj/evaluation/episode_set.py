"""The seeded episode set of an evaluation: which layout and which episode, for a seed and density.

Every policy evaluated with the same seed, density and episode count faces the same layouts,
starts, goals, debris, AGV motions and people (a paired comparison): an episode's content is a
function of (layout seed, environment seed, episode index) only.

Episodes are independent: episode k runs on layout k mod L with environment episode index k,
unique in the set, so its random streams (start, goal, randomization, debris, people, AGVs) are
its own. Before ``EPISODE_SET_VERSION`` 2 it ran as that layout's episode k // L, so episodes
10j..10j+9 drew the same streams on ten layouts that differ by under a metre: about 100 scenarios
ten times each, with intervals about 1.6 times too narrow. AGVs and distracted people never
react to the robot; attentive people react to it by fixed rules on the same random numbers, so
two policies meet the same people with the same intentions. Evaluation layouts come from seeds at
or above EVAL_LAYOUT_SEED_BASE; training configurations use smaller layout seeds, so the two never
share a warehouse.
"""

from __future__ import annotations

from dataclasses import dataclass

from warehouse_mj import validation
from warehouse_mj.densities import DENSITY_NAMES
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.errors import UserError

EVAL_LAYOUT_SEED_BASE = 1_000_000
LAYOUTS_PER_SET = 10  # episodes cycle over this many layouts of the evaluation seed
# What an episode number means; part of every run's fingerprint, so that ``--resume`` refuses to
# add episodes to a folder recorded under another numbering. 2: unique episode indices.
EPISODE_SET_VERSION = 2


@dataclass(frozen=True)
class EvalEpisode:
    """One episode of an evaluation set."""

    number: int  # 0 .. episodes-1 within the set
    density: str
    layout_seed: int
    episode_index: int  # the environment's episode index (unique in the set: its random streams)

    @property
    def key(self) -> tuple[str, int]:
        """(density, number): identifies the episode within a run for one policy."""
        return self.density, self.number


def eval_layout_seeds(seed: int, layouts: int = LAYOUTS_PER_SET) -> list[int]:
    """The evaluation layouts of an evaluation seed (disjoint from training seeds)."""
    validation.count(seed, "--seed")
    return [EVAL_LAYOUT_SEED_BASE + seed * LAYOUTS_PER_SET + k for k in range(layouts)]


def episode_set(seed: int, density: str, episodes: int, layouts: int = LAYOUTS_PER_SET) -> list[EvalEpisode]:
    """Episodes 0..episodes-1: episode k runs on layout k mod L with episode index k (its own streams)."""
    if density not in DENSITY_NAMES:
        raise UserError(f"unknown density {density!r}; choose from {', '.join(DENSITY_NAMES)}")
    validation.count(episodes, "--episodes", minimum=1)
    seeds = eval_layout_seeds(seed, min(layouts, episodes))
    return [EvalEpisode(k, density, seeds[k % len(seeds)], k) for k in range(episodes)]


def episode_config(base: EnvConfig, episode: EvalEpisode, seed: int) -> EnvConfig:
    """The environment configuration that runs ``episode``: its layout, density and seed.

    Densities share the seed, so episode k has the same start, goal and route at every density
    and only the traffic differs: success against density compares like with like.
    """
    return base.replace(layout_seeds=(episode.layout_seed,), layout_dir=None, density=episode.density, seed=seed)
