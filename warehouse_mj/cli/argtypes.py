"""argparse types shared by the subcommands: each refuses a bad value with a one-line message."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from warehouse_mj import validation
from warehouse_mj.errors import UserError
from warehouse_mj.fileio import check_output_dir, check_output_file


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


def output_dir(text: str) -> Path:
    """A folder to write into: one that exists, or one that can be made (nothing is created yet)."""
    path = Path(text)
    _checked(check_output_dir, path, option="")
    return path


def output_file(text: str) -> Path:
    """A file to write: its folder exists or can be made, and it is not a folder itself."""
    path = Path(text)
    _checked(check_output_file, path, option="")
    return path


def choice_list(choices: tuple[str, ...]):
    """A comma-separated list of distinct names from ``choices``, in the order given."""

    def parse(text: str) -> tuple[str, ...]:
        names = tuple(dict.fromkeys(d.strip() for d in text.split(",") if d.strip()))
        if not names or any(d not in choices for d in names):
            raise argparse.ArgumentTypeError(f"expected a comma list of {', '.join(choices)}, got {text!r}")
        return names

    return parse


class DeprecatedAlias(argparse.Action):
    """An old spelling of an option that still works for one release, with a warning on stderr.

    ``parser.add_argument("--preset", dest="layout", action=DeprecatedAlias, new="--layout")``:
    the value lands where the new option's would, and one line tells the user what to type.
    """

    def __init__(self, option_strings: list[str], dest: str, new: str, **kwargs) -> None:
        kwargs.setdefault("help", argparse.SUPPRESS)
        kwargs.setdefault("default", argparse.SUPPRESS)  # the new option's default stands
        super().__init__(option_strings, dest, **kwargs)
        self.new = new

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        """Store the value under the new option's name and warn once per use."""
        sys.stderr.write(
            f"{parser.prog}: warning: {option_string} is deprecated and goes in the next release; use {self.new}\n"
        )
        setattr(namespace, self.dest, values)
