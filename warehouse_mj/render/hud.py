"""The heads-up display drawn on each frame: what a person debugging a policy reads at a glance.

Top left, on a translucent panel: episode time, speed and yaw rate, ground-truth clearance (the
quantity near-miss events are counted from), the monitor's MSD, the near-miss count, and the
people in their colours (unaware, noticed the robot, distracted). A red
border and a NEAR MISS tag while a near-miss is on. Top right: policy, seed, episode, density.
On the last frame of a finished episode a banner with the outcome (for a collision, what was
hit and whether the robot was standing). Text is sized to the frame
height (Hershey fonts through OpenCV: no font files, anti-aliased, about 0.3 ms a frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from warehouse_mj.render.people import PeopleCounts
from warehouse_mj.scene import DISTRACTED_PERSON_RGBA, NOTICED_PERSON_RGBA, PERSON_RGBA

OUTCOME_COLORS = {  # RGB
    "success": (60, 220, 90),
    "collision": (235, 40, 40),
    "timeout": (240, 190, 40),
    "fault": (200, 120, 255),
}
NEAR_MISS_RGB = (235, 30, 30)
DANGER_RGB = (255, 180, 0)
TEXT_RGB = (245, 245, 245)
_FONT = cv2.FONT_HERSHEY_SIMPLEX


@dataclass(frozen=True)
class HudState:
    """The numbers the HUD shows for one frame."""

    time_s: float
    speed_mps: float
    yaw_rate_radps: float
    clearance_m: float  # ground truth (MuJoCo distance sensors), capped at their cutoff
    msd_m: float
    near_misses: int
    near_miss: bool
    in_danger: bool
    outcome: str | None = None  # set on the last frame of a finished episode
    outcome_detail: str = ""  # under the outcome banner: what a collision hit and who moved
    people: PeopleCounts | None = None  # the people legend; None in a scene without people


def _panel(frame: np.ndarray, x0: int, y0: int, x1: int, y1: int, alpha: float = 0.55) -> None:
    """Darken a rectangle in place (translucent background for text)."""
    h, w = frame.shape[:2]
    x0, x1 = max(0, x0), min(w, x1)
    y0, y1 = max(0, y0), min(h, y1)
    if x1 > x0 and y1 > y0:
        roi = frame[y0:y1, x0:x1]
        roi[:] = (roi.astype(np.float32) * (1.0 - alpha)).astype(np.uint8)


def _text(frame: np.ndarray, text: str, org: tuple[int, int], scale: float, rgb, thickness: int) -> None:
    cv2.putText(frame, text, org, _FONT, scale, rgb, thickness, cv2.LINE_AA)


def _signed(value: float, sign: str) -> str:
    """Two decimals without the "-0.00" of a robot at rest (odometry noise around zero)."""
    if abs(value) < 0.005:
        value = 0.0
    return f"{value:{sign}4.2f}"


def _clearance_text(clearance_m: float, cutoff_m: float) -> str:
    if not math.isfinite(clearance_m) or clearance_m >= cutoff_m - 1e-6:
        return f">{cutoff_m:.0f} m"
    return f"{max(clearance_m, 0.0):.2f} m"


def draw_hud(frame: np.ndarray, state: HudState, title: str, clearance_cutoff_m: float = 5.0) -> np.ndarray:
    """Draw the HUD on ``frame`` ((H, W, 3) uint8 RGB) in place and return it."""
    h, w = frame.shape[:2]
    scale = 0.45 * h / 480.0 * (1.0 if w >= h else w / h)
    thick = max(1, round(h / 480.0))
    line = max(10, round(22 * h / 480.0))
    pad = max(4, round(8 * h / 480.0))
    rows = [
        f"t {state.time_s:5.1f} s",
        f"v {_signed(state.speed_mps, '')} m/s  w {_signed(state.yaw_rate_radps, '+')} rad/s",
        f"clearance {_clearance_text(state.clearance_m, clearance_cutoff_m)}  MSD {state.msd_m:.2f} m",
        f"near-misses {state.near_misses}",
    ]
    legend = _people_legend(state.people)
    if legend:
        rows.append("".join(text for text, _ in legend))
    widths = [cv2.getTextSize(r, _FONT, scale, thick)[0][0] for r in rows]
    panel_w = max(widths) + 2 * pad
    _panel(frame, 0, 0, panel_w, pad + line * len(rows) + pad // 2)
    for k, row in enumerate(rows[: len(rows) - bool(legend)]):
        _text(frame, row, (pad, pad + line * (k + 1) - line // 4), scale, TEXT_RGB, thick)
    if legend:
        x, y = pad, pad + line * len(rows) - line // 4
        for text, rgb in legend:
            _text(frame, text, (x, y), scale, rgb, thick)
            x += cv2.getTextSize(text, _FONT, scale, thick)[0][0]
    if state.near_miss or state.in_danger:
        tag, rgb = ("NEAR MISS", NEAR_MISS_RGB) if state.near_miss else ("INSIDE MSD", DANGER_RGB)
        tw = cv2.getTextSize(tag, _FONT, scale, thick + 1)[0][0]
        y = pad + line * len(rows) + pad + line
        _panel(frame, 0, y - line, tw + 2 * pad, y + pad // 2)
        _text(frame, tag, (pad, y - line // 4), scale, rgb, thick + 1)
    if title:
        tw = cv2.getTextSize(title, _FONT, scale * 0.9, thick)[0][0]
        _panel(frame, w - tw - 2 * pad, 0, w, line + pad)
        _text(frame, title, (w - tw - pad, line), scale * 0.9, TEXT_RGB, thick)
    if state.near_miss:
        border = max(3, round(6 * h / 480.0))
        cv2.rectangle(frame, (0, 0), (w - 1, h - 1), NEAR_MISS_RGB, border)
    if state.outcome is not None:
        label = f"{state.outcome.upper()} at {state.time_s:.1f} s"
        big = 2.2 * scale
        (tw, th), _ = cv2.getTextSize(label, _FONT, big, 2 * thick)
        x, y = (w - tw) // 2, (h + th) // 2
        _panel(frame, x - 2 * pad, y - th - 2 * pad, x + tw + 2 * pad, y + 2 * pad, alpha=0.6)
        _text(frame, label, (x, y), big, OUTCOME_COLORS.get(state.outcome, TEXT_RGB), 2 * thick)
        if state.outcome_detail:
            (dw, dh), _ = cv2.getTextSize(state.outcome_detail, _FONT, scale, thick)
            dx, dy = (w - dw) // 2, y + 3 * pad + dh
            _panel(frame, dx - pad, dy - dh - pad, dx + dw + pad, dy + pad, alpha=0.6)
            _text(frame, state.outcome_detail, (dx, dy), scale, TEXT_RGB, thick)
    return frame


def _rgb255(rgba: tuple[float, ...]) -> tuple[int, int, int]:
    return tuple(round(255 * c) for c in rgba[:3])  # type: ignore[return-value]


def _people_legend(people: PeopleCounts | None) -> list[tuple[str, tuple[int, int, int]]]:
    """The people row in the people's own colours: unaware, noticed, distracted (empty without people)."""
    if people is None or people.unaware + people.noticed + people.distracted == 0:
        return []
    return [
        ("people ", TEXT_RGB),
        (f"{people.unaware} unaware ", _rgb255(PERSON_RGBA)),
        (f"{people.noticed} noticed ", _rgb255(NOTICED_PERSON_RGBA)),
        (f"{people.distracted} distracted", _rgb255(DISTRACTED_PERSON_RGBA)),
    ]


def collision_detail(collision: dict | None) -> str:
    """What the outcome banner says under COLLISION: what was hit, and whether the robot was standing."""
    if not collision:
        return ""
    kind = collision.get("with", "unknown")
    if collision.get("robot_standing"):
        return f"{kind} hit the standing robot at {collision.get('closing_speed_mps', 0.0):.1f} m/s"
    return f"robot hit {kind} at {collision.get('closing_speed_mps', 0.0):.1f} m/s closing"
