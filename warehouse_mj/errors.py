"""Errors that mean "the user asked for something impossible", not "the program is broken".

The CLI turns a UserError into one line on stderr and exit code 2; any other exception is a bug.
"""

from __future__ import annotations


class UserError(ValueError):
    """A bad argument, parameter, configuration file or checkpoint; the message is shown as is."""
