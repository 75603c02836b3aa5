"""The contact sheet: a grid of frames spread evenly over the episode, one PNG beside the video.

The episode's length is not known until it ends (collision, success or timeout), and keeping
every frame of a minute-long episode would hold 600 full frames. So the collector keeps
half-size tiles of every ``stride``-th frame and, when more than ``capacity`` are held, drops
every other one and doubles the stride: memory stays bounded (at most ``capacity + 1`` tiles, a
few MB) and the kept frames stay evenly spaced. The first and the last frame are always on the
sheet: how the episode began and how it ended.
"""

from __future__ import annotations

import cv2
import numpy as np

ROWS = 2
COLS = 3
GAP_PX = 2  # dark lines between tiles


class ContactSheet:
    """Collects tiles while frames stream past; ``image()`` lays out ROWS x COLS of them."""

    def __init__(self, rows: int = ROWS, cols: int = COLS, tile_scale: float = 0.5, capacity: int = 64) -> None:
        if rows < 1 or cols < 1 or not 0.0 < tile_scale <= 1.0 or capacity < rows * cols:
            raise ValueError("bad contact sheet layout")
        self.rows, self.cols = rows, cols
        self.tile_scale = tile_scale
        self.capacity = capacity
        self.stride = 1
        self._tiles: dict[int, np.ndarray] = {}
        self._last: tuple[int, np.ndarray] | None = None
        self.count = 0
        self.tile_size: tuple[int, int] | None = None  # (width, height)

    def _tile(self, frame: np.ndarray) -> np.ndarray:
        h, w = frame.shape[:2]
        if self.tile_size is None:
            self.tile_size = (max(2, round(w * self.tile_scale)), max(2, round(h * self.tile_scale)))
        if self.tile_size == (w, h):
            return frame.copy()
        return cv2.resize(frame, self.tile_size, interpolation=cv2.INTER_AREA)

    def add(self, frame: np.ndarray) -> None:
        """Offer the next frame of the video."""
        index = self.count
        self.count += 1
        self._last = (index, frame)  # a reference: tiled only if it turns out to be the last
        if index % self.stride:
            return
        self._tiles[index] = self._tile(frame)
        if len(self._tiles) > self.capacity:
            self.stride *= 2
            self._tiles = {k: t for k, t in self._tiles.items() if k % self.stride == 0}

    def picks(self) -> list[int]:
        """Frame indices on the sheet: evenly spaced from the first to the last frame."""
        if self.count == 0:
            return []
        wanted = np.linspace(0, self.count - 1, self.rows * self.cols)
        kept = np.array([*sorted(self._tiles), self.count - 1])
        return [int(kept[np.argmin(np.abs(kept - t))]) for t in wanted]

    def image(self) -> np.ndarray:
        """(rows x tile height + gaps, cols x tile width + gaps, 3) uint8 RGB."""
        if self._last is None or self.tile_size is None:
            raise ValueError("no frames on the contact sheet")
        last_index, last_frame = self._last
        tiles = dict(self._tiles)
        tiles.setdefault(last_index, self._tile(last_frame))
        tw, th = self.tile_size
        sheet = np.full(
            (self.rows * th + (self.rows - 1) * GAP_PX, self.cols * tw + (self.cols - 1) * GAP_PX, 3), 24, np.uint8
        )
        for k, index in enumerate(self.picks()):
            r, c = divmod(k, self.cols)
            y, x = r * (th + GAP_PX), c * (tw + GAP_PX)
            sheet[y : y + th, x : x + tw] = tiles[index]
        return sheet

    @staticmethod
    def expected_shape(
        width: int, height: int, rows: int = ROWS, cols: int = COLS, tile_scale: float = 0.5
    ) -> tuple[int, int]:
        """(height, width) of the sheet for frames of width x height."""
        tw, th = max(2, round(width * tile_scale)), max(2, round(height * tile_scale))
        return rows * th + (rows - 1) * GAP_PX, cols * tw + (cols - 1) * GAP_PX
