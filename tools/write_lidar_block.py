"""Write the diffbot's 360 lidar beam sites and rangefinder sensors into its MJCF.

The beams are written out, not made with ``<replicate>``: compiling 360 replicated sites
took about 0.6 s against 0.006 s for written-out ones (../shared/notes/stack.md), and every
environment compiles the robot. The beam geometry comes from the lidar numerics in the same
file, so this script is the only place that turns those numbers into sites.

Usage: python tools/write_lidar_block.py [--check]
  --check: exit 1 if the file is not what this script would write (used by the tests).
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import mujoco

DIFFBOT_XML = Path(__file__).resolve().parents[1] / "assets" / "robots" / "diffbot" / "diffbot.xml"
SITE_MARKERS = ("<!-- lidar:begin -->", "<!-- lidar:end -->")
SENSOR_MARKERS = ("<!-- lidar-sensors:begin -->", "<!-- lidar-sensors:end -->")


def _numeric(model: mujoco.MjModel, name: str) -> float:
    return float(model.numeric(name).data[0])


def lidar_blocks(model: mujoco.MjModel) -> tuple[list[str], list[str]]:
    """Return the site lines and the sensor lines for the model's lidar numerics."""
    beams = int(_numeric(model, "lidar_beams"))
    angle_min = _numeric(model, "lidar_angle_min_rad")
    increment = _numeric(model, "lidar_angle_increment_rad")
    range_max = _numeric(model, "lidar_range_max_m")
    rate_hz = _numeric(model, "lidar_rate_hz")
    axle_height = _numeric(model, "wheel_radius_m")
    site_z = _numeric(model, "lidar_height_m") - axle_height
    site_x = _numeric(model, "lidar_x_m")
    period = 1.0 / rate_hz
    # Scheduled half a physics step early so float round-off never slips a scan by one step.
    phase = -0.5 * model.opt.timestep
    sites, sensors = [], []
    for k in range(beams):
        angle = angle_min + k * increment
        name = f"lidar_{k:03d}"
        sites.append(
            f'<site name="{name}" class="lidar_beam" pos="{site_x:g} 0 {site_z:g}" '
            f'zaxis="{math.cos(angle):.9f} {math.sin(angle):.9f} 0"/>'
        )
        sensors.append(
            f'<rangefinder name="{name}" site="{name}" cutoff="{range_max:g}" nsample="1" '
            f'interval="{period:g} {phase:g}"/>'
        )
    return sites, sensors


def _fill(text: str, markers: tuple[str, str], lines: list[str]) -> str:
    begin, end = markers
    pattern = re.compile(rf"^([ \t]*){re.escape(begin)}.*?{re.escape(end)}", re.S | re.M)
    match = pattern.search(text)
    if match is None:
        raise SystemExit(f"markers {begin} ... {end} not found in {DIFFBOT_XML}")
    indent = match.group(1)
    body = "".join(f"{indent}{line}\n" for line in lines)
    return text[: match.start()] + f"{indent}{begin}\n{body}{indent}{end}" + text[match.end() :]


def render(text: str) -> str:
    """Return the XML text with both lidar blocks rewritten from its numerics."""
    empty = _fill(_fill(text, SITE_MARKERS, []), SENSOR_MARKERS, [])
    model = mujoco.MjModel.from_xml_string(empty)
    sites, sensors = lidar_blocks(model)
    return _fill(_fill(empty, SITE_MARKERS, sites), SENSOR_MARKERS, sensors)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, write nothing")
    args = parser.parse_args(argv)
    current = DIFFBOT_XML.read_text()
    wanted = render(current)
    if args.check:
        if current != wanted:
            print(f"{DIFFBOT_XML} is stale: run python tools/write_lidar_block.py", file=sys.stderr)
            return 1
        return 0
    tmp = DIFFBOT_XML.with_suffix(".xml.tmp")
    tmp.write_text(wanted)
    tmp.replace(DIFFBOT_XML)
    return 0


if __name__ == "__main__":
    sys.exit(main())
