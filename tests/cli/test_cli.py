"""The warehouse-mj command line: help, the layout command and its error paths."""

from __future__ import annotations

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


def test_out_that_is_a_file_is_refused(tmp_path):
    target = tmp_path / "f"
    target.write_text("")
    assert main(["layout", "--seed", "1", "--out", str(target)]) == 2


def test_the_simulation_package_imports_and_generates_without_torch(tmp_path):
    code = (
        "import sys; from warehouse_mj.cli import main; "
        f"assert main(['layout', '--seed', '1', '--out', {str(tmp_path)!r}]) == 0; "
        "assert 'torch' not in sys.modules, 'torch was imported'"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_bench_writes_its_json(tmp_path):
    import json

    out = tmp_path / "bench.json"
    result = run_cli(
        "bench", "--envs", "2", "--steps", "3", "--layout", "small", "--density", "low", "--json", str(out)
    )
    assert result.returncode == 0, result.stderr
    doc = json.loads(out.read_text())
    assert set(doc["env_steps_per_s"]) == {"1", "2"}
    assert doc["reference_env_steps_per_s"] > 0 and doc["ratio"] > 0
    per_round = doc["details"]["2"]["ratio_per_round"]
    assert len(per_round) == doc["settings"]["rounds"]
    assert doc["ratio"] == pytest.approx(sorted(per_round)[len(per_round) // 2], abs=1e-3)
    assert "ratio_per_round" not in doc["details"]["1"]
    for key in ("density", "substeps", "beams", "threads", "timestep_s"):
        assert key in doc["settings"]


@pytest.mark.parametrize(
    "args",
    [
        ["bench", "--envs", "0"],
        ["bench", "--envs", "x"],
        ["bench", "--density", "rush"],
        ["bench", "--randomization", "no_such_file.yaml", "--envs", "1", "--steps", "1"],
        ["bench", "--threads", "-1"],
    ],
)
def test_bench_bad_arguments(args):
    result = run_cli(*args)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_an_internal_error_is_one_line_with_the_traceback_saved(tmp_path, monkeypatch, capsys):
    import warehouse_mj.cli.layout as layout_cli

    def broken(args):
        raise IndexError("pop from empty list")

    monkeypatch.setattr(layout_cli, "run", broken)
    monkeypatch.delenv("WAREHOUSE_MJ_TRACEBACK", raising=False)
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path))
    assert main(["layout", "--seed", "1", "--out", str(tmp_path / "x")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "internal error: IndexError: pop from empty list" in err
    (report,) = tmp_path.glob("warehouse-mj-traceback-*.txt")
    assert "Traceback" in report.read_text()
    assert report.name in err
    monkeypatch.setenv("WAREHOUSE_MJ_TRACEBACK", "1")
    with pytest.raises(IndexError):
        main(["layout", "--seed", "1", "--out", str(tmp_path / "x")])
