"""map.png: a top view of a layout for people, with aisles, AGV tracks and candidate poses."""

from __future__ import annotations

import math

import cv2
import numpy as np

from warehouse_mj.layout.types import Layout

PIXELS_PER_M = 20
_MARGIN_PX = 30
_LEGEND_PX = 28
# BGR colours (OpenCV)
_FREE = (245, 245, 245)
_COLORS = {
    "rack": (158, 87, 46),
    "wall": (90, 90, 90),
    "sorting_table": (71, 107, 140),
    "conveyor": (70, 64, 64),
    "dock": (76, 166, 51),
}
_AISLE = (200, 200, 200)
_TRACK_COLORS = [(0, 140, 255), (200, 0, 160), (0, 170, 170), (160, 120, 0)]
_CANDIDATE = (40, 170, 40)
_BLIND = (30, 30, 220)
_OPEN = (160, 160, 160)


class _Canvas:
    """World-to-pixel mapping with +y drawn upwards."""

    def __init__(self, layout: Layout) -> None:
        xmin, ymin, xmax, ymax = layout.bounds_m
        self.xmin, self.ymax = xmin, ymax
        width = round((xmax - xmin) * PIXELS_PER_M) + 2 * _MARGIN_PX
        height = round((ymax - ymin) * PIXELS_PER_M) + 2 * _MARGIN_PX + _LEGEND_PX
        self.image = np.full((height, width, 3), 255, dtype=np.uint8)

    def px(self, x: float, y: float) -> tuple[int, int]:
        return (
            round(_MARGIN_PX + (x - self.xmin) * PIXELS_PER_M),
            round(_MARGIN_PX + (self.ymax - y) * PIXELS_PER_M),
        )


def render_map(layout: Layout) -> np.ndarray:
    """The map as a BGR uint8 image."""
    canvas = _Canvas(layout)
    img = canvas.image
    xmin, ymin, xmax, ymax = layout.bounds_m
    cv2.rectangle(img, canvas.px(xmin, ymax), canvas.px(xmax, ymin), _FREE, thickness=-1)
    for aisle in layout.aisles:
        cv2.line(img, canvas.px(*aisle.start_m), canvas.px(*aisle.end_m), _AISLE, 1, cv2.LINE_AA)
    for box in layout.boxes:
        c, s = math.cos(box.yaw_rad), math.sin(box.yaw_rad)
        hx, hy = box.half_size_m[0], box.half_size_m[1]
        corners = [
            canvas.px(box.center_m[0] + c * dx - s * dy, box.center_m[1] + s * dx + c * dy)
            for dx, dy in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))
        ]
        cv2.fillPoly(img, [np.array(corners, dtype=np.int32)], _COLORS.get(box.kind, (0, 0, 0)))
    for n, track in enumerate(layout.tracks):
        color = _TRACK_COLORS[n % len(_TRACK_COLORS)]
        pts = np.array([canvas.px(*p) for p in track.points_m], dtype=np.int32)
        cv2.polylines(img, [pts], isClosed=True, color=color, thickness=2, lineType=cv2.LINE_AA)
        for a, b in zip(track.points_m, track.points_m[1:] + track.points_m[:1], strict=True):
            mid = (0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]))
            ahead = (mid[0] + 0.08 * (b[0] - a[0]), mid[1] + 0.08 * (b[1] - a[1]))
            cv2.arrowedLine(img, canvas.px(*mid), canvas.px(*ahead), color, 2, cv2.LINE_AA, tipLength=0.6)
    for inter in layout.intersections:
        color = _BLIND if inter.blind else _OPEN
        cv2.circle(img, canvas.px(*inter.position_m), 4, color, 1, cv2.LINE_AA)
    for pose in layout.candidates:
        center = canvas.px(pose.x_m, pose.y_m)
        tip = canvas.px(pose.x_m + 0.6 * math.cos(pose.yaw_rad), pose.y_m + 0.6 * math.sin(pose.yaw_rad))
        cv2.circle(img, center, 4, _CANDIDATE, -1, cv2.LINE_AA)
        cv2.line(img, center, tip, _CANDIDATE, 2, cv2.LINE_AA)
    _legend(img, layout)
    return img


def _legend(img: np.ndarray, layout: Layout) -> None:
    y = img.shape[0] - 12
    x = _MARGIN_PX
    font = cv2.FONT_HERSHEY_SIMPLEX
    entries = [("rack", _COLORS["rack"]), ("station", _COLORS["conveyor"]), ("dock", _COLORS["dock"])]
    entries += [(t.name, _TRACK_COLORS[n % len(_TRACK_COLORS)]) for n, t in enumerate(layout.tracks)]
    entries += [("candidate", _CANDIDATE), ("blind crossing", _BLIND)]
    for label, color in entries:
        cv2.rectangle(img, (x, y - 9), (x + 12, y + 1), color, -1)
        cv2.putText(img, label, (x + 16, y), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
        x += 22 + 8 * len(label)
    scale_x = img.shape[1] - _MARGIN_PX - 5 * PIXELS_PER_M
    cv2.line(img, (scale_x, y - 4), (scale_x + 5 * PIXELS_PER_M, y - 4), (0, 0, 0), 2)
    cv2.putText(img, "5 m", (scale_x + 2 * PIXELS_PER_M - 8, y - 8), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)


def map_extent_m(layout: Layout) -> tuple[float, float, float, float]:
    """(left, right, bottom, top) in metres of render_map's image: imshow's extent, to draw on the map."""
    xmin, ymin, xmax, ymax = layout.bounds_m
    height = round((ymax - ymin) * PIXELS_PER_M) + 2 * _MARGIN_PX + _LEGEND_PX
    width = round((xmax - xmin) * PIXELS_PER_M) + 2 * _MARGIN_PX
    left = xmin - _MARGIN_PX / PIXELS_PER_M
    top = ymax + _MARGIN_PX / PIXELS_PER_M
    return left, left + width / PIXELS_PER_M, top - height / PIXELS_PER_M, top


def map_png(layout: Layout) -> bytes:
    """The map encoded as PNG bytes (deterministic for a given layout)."""
    ok, encoded = cv2.imencode(".png", render_map(layout))
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return encoded.tobytes()
