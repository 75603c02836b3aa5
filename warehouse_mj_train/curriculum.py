"""A success-gated density curriculum: PPO trains at low density first and moves on when it succeeds there.

Issue 22's item 5 (Arena-Rosnav trains its agents so, stage by stage): a ``curriculum`` block in a
preset lists densities in increasing order, ending at the run's own ``env.density``::

    curriculum:
      densities: [low, medium, high]
      success_gate: 0.6      # share of successes over the stage's last `window` episodes
      window: 200            # finished episodes of the stage the gate reads

The trainer starts at the first density; after every iteration, once the stage has finished
``window`` episodes, it moves to the next density when their success rate is at least
``success_gate``. The last stage is the run's density and lasts to the end of the run. A move
builds a new batch at the next density (the episodes under way in the old batch are dropped, not
counted), and the stage is saved in every checkpoint, so ``--resume`` continues at it.

Explicit obstacle counts (``env.people``, ``env.agvs``, ``env.debris``) override any density,
so a curriculum refuses them: it would change nothing.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from warehouse_mj.densities import DENSITY_NAMES
from warehouse_mj.errors import UserError
from warehouse_mj.validation import refuse_unknown_keys

KEYS = ("densities", "success_gate", "window")


@dataclass(frozen=True)
class DensityCurriculum:
    """The stages and the gate between them (see the module docstring)."""

    densities: tuple[str, ...]
    success_gate: float = 0.6
    window: int = 200

    @classmethod
    def from_dict(cls, values: Any, env: Mapping[str, Any], source: str) -> DensityCurriculum:
        """Check a preset's ``curriculum`` block against its ``env`` block; one-line UserError."""
        if not isinstance(values, Mapping):
            raise UserError(f"{source}: curriculum must be a mapping of {', '.join(KEYS)}")
        refuse_unknown_keys(values, KEYS, "curriculum", source)
        densities = values.get("densities")
        if not isinstance(densities, list) or len(densities) < 2:
            raise UserError(f"{source}: curriculum.densities must list two or more densities, got {densities!r}")
        unknown = [d for d in densities if d not in DENSITY_NAMES]
        if unknown:
            raise UserError(
                f"{source}: curriculum.densities: unknown density {unknown[0]!r}; "
                f"choose from {', '.join(DENSITY_NAMES)}"
            )
        ranks = [DENSITY_NAMES.index(d) for d in densities]
        if any(b <= a for a, b in itertools.pairwise(ranks)):
            raise UserError(f"{source}: curriculum.densities must rise from stage to stage, got {densities!r}")
        from warehouse_mj.env.config import EnvConfig

        final = env.get("density", EnvConfig.density)  # the environment's own default, not a copy of it
        if densities[-1] != final:
            raise UserError(
                f"{source}: curriculum.densities must end at the run's env.density ({final}), got {densities[-1]!r}"
            )
        explicit = [k for k in ("people", "agvs", "debris") if env.get(k) is not None]
        if explicit:
            raise UserError(f"{source}: a density curriculum with env.{explicit[0]} set: explicit counts override it")
        gate = values.get("success_gate", cls.success_gate)
        if isinstance(gate, bool) or not isinstance(gate, int | float) or not 0.0 < gate <= 1.0:
            raise UserError(f"{source}: curriculum.success_gate must be a share in (0, 1], got {gate!r}")
        window = values.get("window", cls.window)
        if isinstance(window, bool) or not isinstance(window, int) or window < 1:
            raise UserError(f"{source}: curriculum.window must be a positive integer, got {window!r}")
        return cls(tuple(densities), float(gate), window)

    @property
    def last_stage(self) -> int:
        """The index of the run's own density."""
        return len(self.densities) - 1


class CurriculumGate:
    """Which stage a run is at, and whether its finished episodes open the gate to the next."""

    def __init__(self, curriculum: DensityCurriculum, stage: int = 0) -> None:
        if not 0 <= stage <= curriculum.last_stage:
            raise UserError(f"curriculum stage {stage} is not one of the {len(curriculum.densities)} stages")
        self.curriculum = curriculum
        self.stage = stage
        self._outcomes: deque[bool] = deque(maxlen=curriculum.window)

    @property
    def density(self) -> str:
        """The density of the current stage."""
        return self.curriculum.densities[self.stage]

    @property
    def success(self) -> float | None:
        """Success over the stage's last ``window`` finished episodes; None before it has that many."""
        if len(self._outcomes) < self.curriculum.window:
            return None
        return sum(self._outcomes) / len(self._outcomes)

    def record(self, episodes: Iterable[Mapping[str, Any]]) -> bool:
        """Count the iteration's finished episodes; True when the run should move to the next stage now.

        The move itself (``advance``) is the caller's, after it has built the next batch.
        """
        self._outcomes.extend(e["outcome"] == "success" for e in episodes)
        if self.stage == self.curriculum.last_stage or (success := self.success) is None:
            return False
        return success >= self.curriculum.success_gate

    def advance(self) -> None:
        """Move to the next stage; its gate starts with no episodes."""
        if self.stage == self.curriculum.last_stage:
            raise RuntimeError("the curriculum is at its last stage")
        self.stage += 1
        self._outcomes.clear()
