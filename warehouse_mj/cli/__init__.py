"""The ``warehouse-mj`` command line: one subcommand per job.

Each subcommand lives in its own module with ``add_arguments(parser)`` and ``run(args)``; the
module imports its heavy dependencies inside ``run``, so ``warehouse-mj --help`` and a layout
never load torch or the training stack.
"""

from __future__ import annotations

import argparse
import importlib
import os
import select
import sys
import tempfile
import traceback

from warehouse_mj.errors import UserError

# name -> (module, one-line help). Modules are imported only when their command runs.
COMMANDS: dict[str, tuple[str, str]] = {
    "layout": ("warehouse_mj.cli.layout", "generate a warehouse layout: MJCF, layout.json and map.png"),
    "bench": ("warehouse_mj.cli.bench", "measure environment throughput against the no-Python MuJoCo reference"),
    "render": ("warehouse_mj.cli.render", "render an evaluation episode to an H.264 MP4 with near-miss overlays"),
    "eval": ("warehouse_mj.cli.eval", "evaluate a policy (dwa, checkpoint, ONNX) on the seeded episode set"),
    "view": ("warehouse_mj.cli.view", "watch an evaluation episode in dm_control's viewer (needs a display)"),
    "bag": ("warehouse_mj.cli.bag", "write evaluation episodes as ROS 2 bags (MCAP) for Foxglove and rviz"),
    "replay": ("warehouse_mj.cli.replay", "replay a ROS 2 bag's scans and odometry through an exported policy"),
}


# Commands of other installed packages (the training side's ``train``), from the package entry point
# group ``warehouse_mj.commands``: name = "module" holding ``HELP``, ``add_arguments`` and ``run``.
# The simulation package never imports them itself; an absent training side means no such command.
PLUGIN_GROUP = "warehouse_mj.commands"


def plugin_commands() -> dict[str, str]:
    """The commands other installed packages register, name -> module (built-in names win)."""
    from importlib.metadata import entry_points

    return {ep.name: ep.value for ep in entry_points(group=PLUGIN_GROUP) if ep.name not in COMMANDS}


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Print ``prog: error: message`` and exit 2 (argparse prints the usage too)."""
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def build_parser() -> OneLineParser:
    """The top-level parser with every subcommand's arguments."""
    parser = OneLineParser(
        prog="warehouse-mj",
        description="Warehouse robot navigation in MuJoCo: layouts, training, evaluation, videos.",
    )
    from warehouse_mj import __version__

    parser.add_argument("--version", action="version", version=f"warehouse-mj {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for name, (module_name, help_text) in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text)
        module = importlib.import_module(module_name)
        module.add_arguments(command)
        command.set_defaults(_module=module_name)
    for name, module_name in plugin_commands().items():
        module = importlib.import_module(module_name)
        help_text = getattr(module, "HELP", "")
        command = sub.add_parser(name, help=help_text, description=help_text)
        module.add_arguments(command)
        command.set_defaults(_module=module_name)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code.

    A reader that closes standard output early (``warehouse-mj eval --compare ... | head``) ends
    the command quietly with 141, as a shell's SIGPIPE would, rather than as an internal error.
    """
    try:
        return _run_command(argv)
    except BrokenPipeError:
        if not _stdout_is_broken():
            raise
        # Point stdout at /dev/null so that the interpreter's last flush finds nothing to complain about.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


def _stdout_is_broken() -> bool:
    """Whether standard output is a pipe whose reader has gone (poll says POLLERR), not some other pipe."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # replaced by a stream without a descriptor (tests)
        return False
    poller = select.poll()
    poller.register(fd, select.POLLOUT)
    return any(events & select.POLLERR for _, events in poller.poll(0))


def _run_command(argv: list[str] | None) -> int:
    """Parse ``argv`` and run its command, with one-line errors for bad input and bugs."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    module = importlib.import_module(args._module)
    try:
        return int(module.run(args) or 0)
    except UserError as exc:
        sys.stderr.write(f"warehouse-mj {args.command}: error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write(f"warehouse-mj {args.command}: interrupted\n")
        return 130
    except Exception as exc:  # a bug, not bad input: one line for the user, the traceback kept for the report
        if isinstance(exc, BrokenPipeError) and _stdout_is_broken():
            raise  # the reader has gone: main ends quietly
        return _internal_error(args.command)


def _internal_error(command: str) -> int:
    """Report the exception being handled as a bug: one line, the traceback saved to a file; exit 1."""
    exc = sys.exc_info()[1]
    if os.environ.get("WAREHOUSE_MJ_TRACEBACK"):
        raise
    report = _save_traceback()
    sys.stderr.write(
        f"warehouse-mj {command}: internal error: {type(exc).__name__}: {exc} "
        f"(a bug; traceback in {report}, please report it)\n"
    )
    return 1


def _save_traceback() -> str:
    """Write the current exception's traceback to a fresh temporary file and return its path."""
    fd, path = tempfile.mkstemp(prefix="warehouse-mj-traceback-", suffix=".txt")
    with os.fdopen(fd, "w") as out:
        traceback.print_exc(file=out)
    return path


if __name__ == "__main__":
    sys.exit(main())
