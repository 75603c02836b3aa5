"""The warehouse-mj command line: help, the layout command and its error paths."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from warehouse_mj.cli import COMMANDS, main


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "warehouse_mj.cli", *args], capture_output=True, text=True)


def test_help_lists_every_subcommand():
    result = run_cli("--help")
    assert result.returncode == 0
    for name in COMMANDS:
        assert name in result.stdout


def test_help_loads_no_simulation_or_training_stack():
    """--help builds every subcommand's options (densities, presets, layout fields) from light modules."""
    code = (
        "import sys; from warehouse_mj.cli import build_parser; build_parser(); "
        "heavy = sorted({m.split('.')[0] for m in sys.modules} & {'mujoco', 'numba', 'torch'}); "
        "assert not heavy, heavy"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_density_choices_are_the_density_table():
    from warehouse_mj.cli import build_parser
    from warehouse_mj.densities import DENSITIES, DENSITY_NAMES

    assert DENSITY_NAMES == tuple(DENSITIES) == ("none", "low", "medium", "high")
    parser = build_parser()
    for command in (["bench"], ["render", "--policy", "dwa", "--seed", "0", "--out", "v.mp4"]):
        for name in DENSITY_NAMES:
            assert parser.parse_args([*command, "--density", name]).density == name
    args = parser.parse_args(["eval", "--policy", "dwa", "--out", "o", "--density", ",".join(DENSITY_NAMES)])
    assert args.density == DENSITY_NAMES


LAYOUT_COMMANDS = {
    "layout": ["layout", "--seed", "1", "--out", "o"],
    "eval": ["eval", "--policy", "dwa", "--out", "o"],
    "render": ["render", "--policy", "dwa", "--seed", "0", "--out", "v.mp4"],
    "bench": ["bench"],
}


@pytest.mark.parametrize("command", sorted(LAYOUT_COMMANDS))
def test_layout_names_the_layout_preset_and_preset_is_a_deprecated_alias(command, capsys):
    from warehouse_mj.cli import build_parser

    args = LAYOUT_COMMANDS[command]
    assert build_parser().parse_args(args).layout == "medium"
    assert build_parser().parse_args([*args, "--layout", "small"]).layout == "small"
    assert capsys.readouterr().err == ""
    assert build_parser().parse_args([*args, "--preset", "small"]).layout == "small"
    warning = capsys.readouterr().err
    assert warning.count("\n") == 1
    assert "--preset is deprecated" in warning and "use --layout" in warning


def test_the_deprecated_preset_option_still_works_end_to_end(tmp_path):
    result = run_cli("layout", "--seed", "2", "--preset", "small", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert result.stderr.count("\n") == 1 and "warning: --preset is deprecated" in result.stderr
    assert '"preset": "small"' in (tmp_path / "layout.json").read_text()


def test_layout_writes_three_files(tmp_path):
    result = run_cli("layout", "--seed", "7", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["layout.json", "map.png", "warehouse.xml"]
    assert "mujoco.viewer" in result.stdout


def test_layout_options_override_the_preset(tmp_path):
    result = run_cli("layout", "--seed", "2", "--layout", "small", "--aisle-width", "1.2", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert '"aisle_width_m": 1.2' in (tmp_path / "layout.json").read_text()


@pytest.mark.parametrize(
    "args",
    [
        ["layout", "--seed", "7", "--aisle-width", "0.5"],
        ["layout", "--seed", "7", "--rack-rows", "50"],
        ["layout", "--seed", "7", "--rack-depth", "-1"],
        ["layout", "--seed", "7", "--rack-length", "abc"],
        ["layout", "--seed", "-3"],
        ["layout", "--seed", "1.5"],
        ["layout", "--seed", "7", "--layout", "gigantic"],
        ["layout", "--seed", "7", "--preset", "gigantic"],
        ["layout", "--seed", "7", "--floor-width", "nan"],
        ["layout", "--seed", "7", "--no-such-flag", "1"],
        ["layout"],
        ["nonsense"],
        [],
    ],
)
def test_bad_arguments_give_one_line_and_exit_2_and_write_nothing(tmp_path, args):
    out = tmp_path / "out"
    extra = ["--out", str(out)] if args and args[0] == "layout" and args != ["layout"] else []
    result = run_cli(*args, *extra)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    if args:
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "error" in result.stderr
    assert not out.exists()


def _exit_code_and_stderr(argv: list[str], capsys) -> tuple[int, str]:
    """What a user sees: the exit code of ``main`` (argparse's refusals exit 2 by SystemExit) and stderr."""
    try:
        code = main(argv)
    except SystemExit as exit_:
        code = exit_.code
    return code, capsys.readouterr().err


def test_out_that_is_a_file_is_refused(tmp_path, capsys):
    target = tmp_path / "f"
    target.write_text("")
    code, err = _exit_code_and_stderr(["layout", "--seed", "1", "--out", str(target)], capsys)
    assert code == 2 and "exists and is not a folder" in err and err.count("\n") == 1


# Every command with an output path, given one under a file: one line naming the path, exit 2,
# nothing written and no traceback (issue 20, item 6).
_UNDER_A_FILE = [
    ["eval", "--policy", "dwa", "--episodes", "2", "--out", "{file}/x"],
    ["eval", "--compare", "{tmp}", "--out", "{file}/x"],
    ["layout", "--seed", "1", "--out", "{file}/x"],
    ["render", "--policy", "dwa", "--seed", "0", "--out", "{file}/x.mp4"],
    ["bench", "--json", "{file}/x.json"],
    ["train", "--preset", "near_miss", "--iterations", "1", "--out", "{file}/x"],
    ["bag", "--policy", "dwa", "--seed", "0", "--out", "{file}/x"],
    ["replay", "{tmp}/bag", "--policy", "p.onnx", "--out", "{file}/x"],
]


@pytest.mark.parametrize("argv", _UNDER_A_FILE, ids=lambda argv: argv[0])
def test_an_output_path_under_a_file_is_one_line_and_exit_2(tmp_path, capsys, argv):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    argv = [a.format(file=blocker, tmp=tmp_path) for a in argv]
    code, err = _exit_code_and_stderr(argv, capsys)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err and "internal error" not in err
    assert (
        f"cannot write {argv[argv.index('--out' if '--out' in argv else '--json') + 1]}: {blocker} is not a folder"
        in err
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["bench", "--train-checkpoint", "{tmp}/model.pt"], "--train-checkpoint is a --train option"),
        (["bench", "--train", "--train-checkpoint", "{tmp}/missing.pt"], "no checkpoint at"),
    ],
    ids=["without-train", "missing"],
)
def test_a_bench_checkpoint_it_cannot_use_is_one_line(tmp_path, capsys, argv, message):
    code, err = _exit_code_and_stderr([a.format(tmp=tmp_path) for a in argv], capsys)
    assert code == 2 and message in err and err.count("\n") == 1 and "Traceback" not in err


def test_an_output_file_that_is_a_folder_is_refused(tmp_path, capsys):
    folder = tmp_path / "v.mp4"
    folder.mkdir()
    code, err = _exit_code_and_stderr(["render", "--policy", "dwa", "--seed", "0", "--out", str(folder)], capsys)
    assert code == 2 and "is a folder" in err


def test_an_unwritable_output_folder_is_refused(capsys):
    """/proc takes no new files, even from root: the probe tries, as permission bits cannot tell."""
    code, err = _exit_code_and_stderr(["layout", "--seed", "1", "--out", "/proc/warehouse_mj_test/run"], capsys)
    assert code == 2 and err.count("\n") == 1 and "cannot write /proc/warehouse_mj_test/run: /proc" in err


def test_a_reader_that_closes_stdout_early_ends_the_command_quietly():
    """``warehouse-mj eval --compare ... | head``: the reader gone is exit 141 (as SIGPIPE), stderr empty."""
    # a command whose report is longer than a pipe's buffer, run with stdout's reader already gone
    code = (
        "import sys; import warehouse_mj.cli.layout as command; from warehouse_mj.cli import main; "
        "command.run = lambda args: print('row\\n' * 50_000); "
        "sys.exit(main(['layout', '--seed', '1', '--out', 'unused']))"
    )
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        result = subprocess.run([sys.executable, "-c", code], stdout=write_end, stderr=subprocess.PIPE, text=True)
    finally:
        os.close(write_end)
    assert result.stderr == ""
    assert result.returncode == 141


def test_a_broken_pipe_that_is_not_stdout_is_still_an_internal_error(monkeypatch, capsys):
    import warehouse_mj.cli.layout as layout_command

    def broken(args):
        raise BrokenPipeError("a worker's pipe")

    monkeypatch.setattr(layout_command, "run", broken)
    code, err = _exit_code_and_stderr(["layout", "--seed", "1", "--out", "x"], capsys)
    assert code == 1 and "internal error: BrokenPipeError" in err and err.count("\n") == 1
