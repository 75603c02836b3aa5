"""Errors that mean "the user asked for something impossible", not "the program is broken".

The CLI turns a UserError into one line on stderr and exit code 2; any other exception is a bug.
"""

from __future__ import annotations


class UserError(ValueError):
    """A bad argument, parameter, configuration file or checkpoint; the message is shown as is."""


def one_line(text: object, limit: int = 200) -> str:
    """``text`` with its whitespace collapsed, cut to ``limit`` characters.

    Exception messages from torch, onnxruntime or YAML are paragraphs, and a user's odd value can
    hold newlines: this keeps every error the CLI prints to one line.
    """
    line = " ".join(str(text).split())
    return line if len(line) <= limit else line[: limit - 3] + "..."
