"""argparse types shared by the subcommands: each refuses a bad value with a one-line message."""

from __future__ import annotations

import argparse

from warehouse_mj import validation
from warehouse_mj.errors import UserError


def _checked(check, *args, **kwargs):
    """A warehouse_mj.validation check whose UserError becomes argparse's (which names the option)."""
    try:
        return check(*args, **kwargs)
    except UserError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def non_negative_int(text: str) -> int:
    """An integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid non-negative integer: {text!r}") from None
    return _checked(validation.count, value)


def positive_int(text: str) -> int:
    """An integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid positive integer: {text!r}") from None
    return _checked(validation.count, value, minimum=1)


def positive_seconds(text: str) -> float:
    """A finite number of seconds > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number of seconds: {text!r}") from None
    return _checked(validation.positive, value)


def choice_list(choices: tuple[str, ...]):
    """A comma-separated list of distinct names from ``choices``, in the order given."""

    def parse(text: str) -> tuple[str, ...]:
        names = tuple(dict.fromkeys(d.strip() for d in text.split(",") if d.strip()))
        if not names or any(d not in choices for d in names):
            raise argparse.ArgumentTypeError(f"expected a comma list of {', '.join(choices)}, got {text!r}")
        return names

    return parse
