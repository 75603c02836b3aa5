"""Which part of the reality gap costs a policy most: nominal with one group of terms at reality_gap's range.

``eval --randomization reality_gap`` moves every term at once, so its drop in success says how
much the gap costs but not what in it. This builds, for each group of randomization terms, the
``nominal`` preset with that group's ranges taken from ``reality_gap`` (the lidar, the latencies,
the floor, the load, the motors, the wheels; the drive terms together; the drive terms with the
latencies), runs the tuning harness of ``tools/tune_eval.py`` for each (training layouts,
environment seed 1000, never the evaluation set) and prints one JSON line per group, nominal and
the whole gap first and last. The presets are read from ``warehouse_mj/presets/randomization/``,
so the groups follow whatever the shipped presets say.

    .venv/bin/python tools/reality_gap_terms.py POLICY [--episodes 200] [--groups lidar latency ...]

The harness never runs the evaluation set. For the final tables, ``--write-presets DIR`` writes
each group's preset as ``DIR/gap_GROUP.yaml`` instead, for ``warehouse-mj eval --randomization
DIR/gap_GROUP.yaml --seed 0 ...`` (the seed-0 set), and runs nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import yaml
from tune_eval import add_harness_arguments, harness_of, tuning_row

from warehouse_mj.errors import UserError
from warehouse_mj.fileio import write_text_atomic
from warehouse_mj.randomization import RandomizationPreset

GROUPS: dict[str, tuple[str, ...]] = {
    "lidar": ("lidar_noise_std_m", "lidar_dropout_fraction"),
    "latency": ("lidar_latency_ms", "actuation_latency_ms"),
    "friction": ("floor_friction_scale",),
    "load": ("mass_scale", "payload_kg"),
    "motor": ("motor_strength_scale",),
    "wheel": ("wheel_radius_error",),
    "drive": ("floor_friction_scale", "mass_scale", "payload_kg", "motor_strength_scale"),
    "drive_latency": (
        "floor_friction_scale",
        "mass_scale",
        "payload_kg",
        "motor_strength_scale",
        "lidar_latency_ms",
        "actuation_latency_ms",
    ),
}


def preset_ranges(name: str) -> dict[str, list[float]]:
    """A shipped randomization preset's [low, high] range of every term (missing terms at their nominal)."""
    return {term: list(bounds) for term, bounds in RandomizationPreset.load(name).ranges.items()}


def group_preset(nominal: dict, gap: dict, terms: tuple[str, ...]) -> dict[str, list[float]]:
    """``nominal`` with ``terms`` taken from ``gap``."""
    unknown = [t for t in terms if t not in nominal or t not in gap]
    if unknown:
        raise UserError(f"randomization term {unknown[0]!r} is not in both presets")
    return {key: (gap[key] if key in terms else value) for key, value in nominal.items()}


def write_group_presets(folder: Path, groups: list[str]) -> list[Path]:
    """Write ``folder/gap_GROUP.yaml`` for each group (atomically); the paths written."""
    if folder.exists() and not folder.is_dir():
        raise UserError(f"--write-presets: {folder} is not a folder")
    nominal, gap = preset_ranges("nominal"), preset_ranges("reality_gap")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        paths = []
        for group in groups:
            path = folder / f"gap_{group}.yaml"
            header = f"# nominal with {', '.join(GROUPS[group])} at reality_gap's range (tools/reality_gap_terms.py)\n"
            write_text_atomic(path, header + yaml.safe_dump(group_preset(nominal, gap, GROUPS[group])))
            paths.append(path)
    except OSError as exc:
        raise UserError(f"--write-presets: cannot write into {folder}: {exc.strerror}") from exc
    return paths


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy", nargs="?", help="dwa, a .pt checkpoint or an .onnx policy")
    parser.add_argument("--groups", nargs="+", default=list(GROUPS), choices=list(GROUPS))
    parser.add_argument(
        "--write-presets", metavar="DIR", type=Path, help="write each group's preset to DIR/gap_GROUP.yaml and exit"
    )
    add_harness_arguments(parser)
    args = parser.parse_args()
    try:
        if args.write_presets is not None:
            if args.policy is not None:
                raise UserError("--write-presets runs nothing: leave the policy out")
            for path in write_group_presets(args.write_presets, args.groups):
                print(path)
            return 0
        if args.policy is None:
            raise UserError("name a policy (dwa, a .pt checkpoint or an .onnx policy), or --write-presets DIR")
        if args.randomization != "nominal":
            raise UserError("--randomization: the groups are built on nominal; leave it out")
        base = harness_of(args)
        if args.policy != "dwa" and not Path(args.policy).is_file():
            raise UserError(f"no policy file {args.policy}")
        with tempfile.TemporaryDirectory() as tmp:
            written = write_group_presets(Path(tmp), args.groups)
            runs = [("nominal", "nominal"), *zip(args.groups, map(str, written), strict=True)]
            runs.append(("reality_gap", "reality_gap"))
            for group, randomization in runs:
                harness = {**base, "randomization": randomization}
                start = time.perf_counter()
                row = tuning_row(args.policy, harness, args.workers)
                terms = list(GROUPS.get(group, ()))
                line = {"group": group, "terms": terms, **row, "wall_s": round(time.perf_counter() - start, 1)}
                print(json.dumps(line), flush=True)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
