"""``warehouse-mj layout``: write a seeded warehouse as MJCF, layout.json and map.png."""

from __future__ import annotations

import argparse
import dataclasses
import time

from warehouse_mj.cli.argtypes import DeprecatedAlias, output_dir
from warehouse_mj.layout.params import DEFAULT_PRESET, PRESETS, LayoutParams

_UNIT_SUFFIXES = ("_m",)


def flag_for(field_name: str) -> str:
    """--aisle-width for aisle_width_m: the unit stays in the help, not in the flag."""
    for suffix in _UNIT_SUFFIXES:
        if field_name.endswith(suffix):
            field_name = field_name[: -len(suffix)]
    return "--" + field_name.replace("_", "-")


def add_layout_option(parser: argparse.ArgumentParser, help_text: str = "layout preset") -> None:
    """--layout NAME, the layout preset (args.layout), with --preset as its deprecated alias.

    "Preset" otherwise means a randomization or near-miss file in this project, hence the name;
    --preset keeps working for one release and says so on stderr.
    """
    choices = sorted(PRESETS)
    shown = f"{help_text}: {', '.join(choices)} (default: %(default)s)"
    parser.add_argument("--layout", choices=choices, default=DEFAULT_PRESET, metavar="NAME", help=shown)
    parser.add_argument("--preset", dest="layout", choices=choices, action=DeprecatedAlias, new="--layout")


def add_layout_arguments(parser: argparse.ArgumentParser) -> None:
    """--layout and one option per LayoutParams field (shared by commands that build layouts)."""
    add_layout_option(parser)
    group = parser.add_argument_group("layout parameters (override the preset)")
    for field in dataclasses.fields(LayoutParams):
        unit = " (m)" if field.name.endswith("_m") else ""
        kind = int if field.type == "int" else float
        group.add_argument(
            flag_for(field.name),
            dest=f"layout_{field.name}",
            type=kind,
            default=None,
            metavar=kind.__name__.upper(),
            help=f"{field.metadata['help']}{unit}",
        )


def layout_params_from_args(args: argparse.Namespace) -> LayoutParams:
    """The preset with the command line's overrides applied."""
    params = PRESETS[args.layout]
    overrides = {
        f.name: getattr(args, f"layout_{f.name}")
        for f in dataclasses.fields(LayoutParams)
        if getattr(args, f"layout_{f.name}") is not None
    }
    return params.replace(**overrides)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``warehouse-mj layout``."""
    parser.add_argument("--seed", type=int, required=True, help="layout seed (non-negative integer)")
    parser.add_argument(
        "--out", type=output_dir, required=True, metavar="DIR", help="folder to write the three files into"
    )
    add_layout_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Generate, check and write the layout; print where the files are."""
    from warehouse_mj.layout.files import write_layout
    from warehouse_mj.layout.generator import generate_layout
    from warehouse_mj.robot import load_robot_spec

    robot = load_robot_spec()
    params = layout_params_from_args(args)
    start = time.perf_counter()
    layout = generate_layout(params, args.seed, robot, preset=args.layout)
    files = write_layout(layout, robot, args.out)
    elapsed_ms = 1000 * (time.perf_counter() - start)
    blind = sum(i.blind for i in layout.intersections)
    print(f"wrote {layout.name} to {args.out}/")
    print(f"  {files.xml}  MJCF, robot included; open it with: python -m mujoco.viewer --mjcf {files.xml}")
    print(f"  {files.json}  bounds, boxes, aisles, intersections, AGV tracks, candidate poses, occupancy grid")
    print(f"  {files.map}  top view")
    print(
        f"  {len(layout.boxes)} boxes, {len(layout.candidates)} candidate poses, {len(layout.intersections)} "
        f"intersections ({blind} blind), {len(layout.tracks)} AGV tracks, "
        f"{layout.free_floor_area_m2():.0f} m^2 free floor; {elapsed_ms:.0f} ms"
    )
    return 0
