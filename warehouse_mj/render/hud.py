"""The heads-up display drawn on each frame: what a person debugging a policy reads at a glance.

Top left, on a translucent panel: episode time, speed and yaw rate, ground-truth clearance (the
quantity near-miss events are counted from), the monitor's MSD, and the near-miss count. A red
border and a NEAR MISS tag while a near-miss is on. Top right: policy, seed, episode, density.
On the last frame of a finished episode a banner with the outcome. Text is sized to the frame
height (Hershey fonts through OpenCV: no font files, anti-aliased, about 0.3 ms a frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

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
    widths = [cv2.getTextSize(r, _FONT, scale, thick)[0][0] for r in rows]
    panel_w = max(widths) + 2 * pad
    _panel(frame, 0, 0, panel_w, pad + line * len(rows) + pad // 2)
    for k, row in enumerate(rows):
        _text(frame, row, (pad, pad + line * (k + 1) - line // 4), scale, TEXT_RGB, thick)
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
    return frame
