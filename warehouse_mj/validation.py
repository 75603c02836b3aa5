"""Number validation, one home for every configuration, preset file and command-line value.

Environment options, near-miss and randomization presets, obstacle and layout parameters all
take numbers from people (YAML files, dicts, the command line). They share one set of rules so
that a value is refused the same way wherever it is typed:

- a number is an int or a float (numpy's too), never a bool: YAML reads ``yes`` as True, and
  True would otherwise pass as 1;
- a number must be finite: NaN slips through every comparison and inf through most;
- bounds are closed unless said open (``positive`` is "> 0", ``non_negative`` ">= 0");
- a count is an integer (never a float, even 3.0) of at least a minimum.

Every refusal is a one-line ``UserError`` that names the source (a file, a config class, an
option) and the field, then the rule and the value: ``my.yaml: alpha must be >= 0, got -1``.
The module imports nothing heavy, so the command line can use it while building ``--help``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence

from warehouse_mj.errors import UserError, one_line


def _subject(field: str, source: str) -> str:
    """``source: field``, or whichever of the two is given (argparse names the option itself)."""
    if source and field:
        return f"{source}: {field} "
    return f"{source or field} " if source or field else ""


def _shown(value: object) -> str:
    """The value as the user would recognise it, on one line and of bounded length."""
    return one_line(repr(value), 80)


def _refuse(field: str, source: str, rule: str, value: object) -> UserError:
    return UserError(f"{_subject(field, source)}must be {rule}, got {_shown(value)}")


def refuse_unknown_keys(values: Mapping[str, object], known: Iterable[str], what: str, source: str) -> None:
    """Refuse the first key of ``values`` not in ``known``: ``source: unknown WHAT setting 'k'; known: ...``.

    A misspelt setting in a preset would otherwise be ignored and its default used silently.
    """
    known = list(known)
    unknown = sorted(set(values) - set(known), key=str)
    if unknown:
        raise UserError(f"{source}: unknown {what} setting {_shown(unknown[0])}; known: {', '.join(known)}")


def is_number(value: object) -> bool:
    """True for a real number (Python or numpy int or float), False for bools and everything else."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def is_count(value: object, minimum: int = 0) -> bool:
    """True for an integer (Python or numpy, not bool, not a float) of at least ``minimum``."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool) and value >= minimum


def finite_number(value: object, field: str = "", source: str = "") -> float:
    """``value`` as a float; UserError unless it is a finite number."""
    if not is_number(value) or not math.isfinite(value):  # type: ignore[arg-type]
        raise _refuse(field, source, "a finite number", value)
    return float(value)  # type: ignore[arg-type]


def bounded(
    value: object,
    field: str = "",
    source: str = "",
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``value`` as a float; UserError unless it is a finite number within the bounds.

    A bound left as None is no bound; ``low_open``/``high_open`` exclude the bound itself. The
    message names the side that was crossed (``must be <= 0.9``), or ``positive`` for "> 0".
    """
    number = finite_number(value, field, source)
    if low is not None and (number <= low if low_open else number < low):
        rule = "positive" if low == 0 and low_open else f"{'>' if low_open else '>='} {low:g}"
        raise _refuse(field, source, rule, value)
    if high is not None and (number >= high if high_open else number > high):
        raise _refuse(field, source, f"{'<' if high_open else '<='} {high:g}", value)
    return number


def positive(value: object, field: str = "", source: str = "") -> float:
    """``value`` as a float; UserError unless it is a finite number > 0."""
    return bounded(value, field, source, low=0.0, low_open=True)


def non_negative(value: object, field: str = "", source: str = "") -> float:
    """``value`` as a float; UserError unless it is a finite number >= 0."""
    return bounded(value, field, source, low=0.0)


def count(value: object, field: str = "", source: str = "", minimum: int = 0) -> int:
    """``value`` as an int; UserError unless it is an integer >= ``minimum`` (0: non-negative, 1: positive)."""
    if not is_count(value, minimum):
        kind = {0: "a non-negative integer", 1: "a positive integer"}.get(minimum, f"an integer >= {minimum}")
        raise _refuse(field, source, kind, value)
    return int(value)  # type: ignore[call-overload]


def number_pair(
    pair: object,
    field: str = "",
    source: str = "",
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> tuple[float, float]:
    """``pair`` as (low, high) floats; UserError unless it is two bounded numbers in order (low <= high)."""
    if isinstance(pair, str) or not isinstance(pair, Sequence) or len(pair) != 2:
        raise _refuse(field, source, "a [low, high] pair", pair)
    first, second = (
        bounded(v, field, source, low=low, high=high, low_open=low_open, high_open=high_open) for v in pair
    )
    if first > second:
        raise _refuse(field, source, "ordered, low <= high", pair)
    return first, second


__all__ = [
    "bounded",
    "count",
    "finite_number",
    "is_count",
    "is_number",
    "non_negative",
    "number_pair",
    "positive",
]
