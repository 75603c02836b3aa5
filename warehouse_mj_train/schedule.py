"""The near-miss weight lambda, annealed by success (the paper's section 3.2 curriculum).

Early in training a heavy near-miss term teaches a robot that standing still is safest, before it
has ever found a goal; so lambda starts at ``lambda_min`` and is raised toward ``lambda_max`` as the
rolling success rate (the last ``window`` finished episodes) crosses each of ``success_thresholds``
in turn: after k of K thresholds the target is ``lambda_min + k / K (lambda_max - lambda_min)``.
lambda moves toward its target by at most ``max_step`` per iteration (no jump in the objective
between two updates) and is never lowered: a threshold once crossed stays crossed, so a bad spell
does not undo what the curriculum reached.

The state is plain data (``state_dict`` / ``load_state_dict``), saved with every checkpoint so a
resumed run continues with the same lambda.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any


@dataclass
class LambdaSchedule:
    """lambda for the advantage term A - lambda P, from the rolling success rate (see the module docstring)."""

    lambda_min: float = 0.0
    lambda_max: float = 0.0
    success_thresholds: Sequence[float] = (0.3, 0.5, 0.7)
    window: int = 200
    max_step: float = 0.05
    value: float = field(init=False)
    crossed: int = field(init=False, default=0)
    _recent: deque = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("lambda_min", "lambda_max", "max_step"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if self.lambda_max < self.lambda_min:
            raise ValueError(f"lambda_max ({self.lambda_max}) is below lambda_min ({self.lambda_min})")
        thresholds = list(self.success_thresholds)
        if any(not 0.0 <= t <= 1.0 for t in thresholds) or thresholds != sorted(thresholds):
            raise ValueError(f"success_thresholds must be increasing rates in [0, 1], got {thresholds}")
        if isinstance(self.window, bool) or not isinstance(self.window, int) or self.window < 1:
            raise ValueError(f"window must be a positive integer, got {self.window!r}")
        self.success_thresholds = tuple(float(t) for t in thresholds)
        self.value = float(self.lambda_min)
        self._recent = deque(maxlen=self.window)

    @property
    def success_rate(self) -> float:
        """Share of successes among the last ``window`` finished episodes (0 before any)."""
        return sum(self._recent) / len(self._recent) if self._recent else 0.0

    @property
    def target(self) -> float:
        """Where lambda is heading: lambda_min plus the crossed share of the range."""
        if not self.success_thresholds:
            return self.lambda_max
        share = self.crossed / len(self.success_thresholds)
        return self.lambda_min + share * (self.lambda_max - self.lambda_min)

    def record(self, successes: Iterable[bool]) -> None:
        """Add finished episodes (True: reached the goal) to the rolling window."""
        self._recent.extend(bool(s) for s in successes)

    def advance(self) -> float:
        """Once per iteration: cross the thresholds the full window has reached, step lambda; return it."""
        if len(self._recent) == self.window:
            rate = self.success_rate
            while self.crossed < len(self.success_thresholds) and rate >= self.success_thresholds[self.crossed]:
                self.crossed += 1
        target = self.target
        if self.value < target:
            self.value = min(target, self.value + self.max_step) if self.max_step > 0 else target
        return self.value

    def state_dict(self) -> dict[str, Any]:
        """Plain data: lambda, the thresholds crossed and the window's episodes."""
        return {"value": self.value, "crossed": self.crossed, "recent": [bool(s) for s in self._recent]}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore ``state_dict``'s output (a resumed run continues where it stopped)."""
        self.value = float(state["value"])
        self.crossed = int(state["crossed"])
        self._recent.clear()
        self._recent.extend(bool(s) for s in state["recent"])
