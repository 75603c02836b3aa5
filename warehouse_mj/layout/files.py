"""Write a layout's three files: warehouse.xml, layout.json and map.png."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco

from warehouse_mj.errors import UserError
from warehouse_mj.fileio import write_bytes_atomic, write_text_atomic
from warehouse_mj.layout.mapimage import map_png
from warehouse_mj.layout.mjcf import warehouse_xml
from warehouse_mj.layout.types import Layout
from warehouse_mj.robot import RobotSpec

XML_NAME = "warehouse.xml"
JSON_NAME = "layout.json"
MAP_NAME = "map.png"


@dataclass(frozen=True)
class LayoutFiles:
    """Paths of the files written for one layout."""

    xml: Path
    json: Path
    map: Path


def write_layout(layout: Layout, robot: RobotSpec, out_dir: Path) -> LayoutFiles:
    """Render all three files in memory, check the MJCF compiles, then write each atomically.

    Nothing is written unless everything was produced, and each file is replaced whole.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"--out {out_dir} exists and is not a folder")
    xml = warehouse_xml(layout, robot)
    mujoco.MjModel.from_xml_string(xml)  # a model that does not compile is a bug: fail before writing
    text = layout.to_json()
    png = map_png(layout)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot create --out {out_dir}: {exc.strerror}") from None
    files = LayoutFiles(out_dir / XML_NAME, out_dir / JSON_NAME, out_dir / MAP_NAME)
    write_text_atomic(files.xml, xml)
    write_text_atomic(files.json, text)
    write_bytes_atomic(files.map, png)
    return files
