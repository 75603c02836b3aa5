"""H.264 MP4 output that browsers play, written atomically.

OpenCV's bundled ffmpeg has no libx264 (only ``mp4v``, which browsers do not play), so frames go
to the ffmpeg binary that imageio-ffmpeg ships, through a pipe: libx264, yuv420p (the pixel
format every browser decodes; it needs even frame sizes), ``+faststart`` (the index at the front,
so a browser starts playing before the whole file arrives), CRF 23 with the ``veryfast`` preset.
ffmpeg encodes in its own process, on the other core, while the next frame renders.

The video is written to a temporary file in the destination folder and renamed over the target
only once ffmpeg has finished, so an interrupted or failed render leaves no half-written MP4 (and
no folder: the ones created for it are removed again).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from types import TracebackType

import cv2
import numpy as np

from warehouse_mj.errors import UserError
from warehouse_mj.fileio import write_bytes_atomic

CRF = 23  # x264's default quality: sharp HUD text at a few hundred kB per minute at 640x480
PRESET = "veryfast"  # encoding keeps up with rendering on one core


def _default_mode() -> int:
    """Permissions a plain open() would give a new file under the current umask (mkstemp uses 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _make_folders(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; returns those created, deepest first."""
    missing = []
    current = folder
    while not current.exists() and current.parent != current:
        missing.append(current)
        current = current.parent
    folder.mkdir(parents=True, exist_ok=True)
    return missing


class Mp4Writer:
    """Streams RGB frames into ``path`` (H.264, yuv420p) through a temporary file and a rename."""

    def __init__(self, path: Path, width: int, height: int, fps: float) -> None:
        import imageio_ffmpeg

        if width % 2 or height % 2:
            raise UserError(f"H.264 with yuv420p needs even frame sizes, got {width}x{height}")
        self.path = Path(path)
        self.size = (int(width), int(height))
        self.frames = 0
        self._created = _make_folders(self.path.parent)
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp.mp4", dir=self.path.parent)
        except BaseException:
            self._remove_created()
            raise
        os.close(fd)
        self._tmp = Path(tmp)
        self._writer = imageio_ffmpeg.write_frames(
            str(self._tmp),
            self.size,
            fps=fps,
            codec="libx264",
            pix_fmt_in="rgb24",
            pix_fmt_out="yuv420p",
            quality=None,
            macro_block_size=2,  # sizes are even; the default 16 would rescale e.g. 1080-line frames
            ffmpeg_log_level="error",
            output_params=["-preset", PRESET, "-crf", str(CRF), "-movflags", "+faststart", "-f", "mp4"],
        )
        try:
            self._writer.send(None)  # start ffmpeg
        except BaseException:
            self._discard()
            raise
        self._open = True

    def _remove_created(self) -> None:
        """Remove the folders this writer created, deepest first, where they are still empty."""
        for folder in self._created:
            try:
                folder.rmdir()
            except OSError:
                break

    def _discard(self) -> None:
        self._tmp.unlink(missing_ok=True)
        self._remove_created()

    def write(self, frame: np.ndarray) -> None:
        """Append one (H, W, 3) uint8 RGB frame."""
        w, h = self.size
        if frame.shape != (h, w, 3) or frame.dtype != np.uint8:
            raise ValueError(f"expected a ({h}, {w}, 3) uint8 frame, got {frame.shape} {frame.dtype}")
        self._writer.send(np.ascontiguousarray(frame))
        self.frames += 1

    def close(self) -> Path:
        """Finish the file and move it into place; returns its path."""
        if not self._open:
            return self.path
        self._open = False
        try:
            self._writer.close()  # waits for ffmpeg to write the trailer
            if self.frames == 0:
                raise UserError("no frames to write")
            os.chmod(self._tmp, _default_mode())
            os.replace(self._tmp, self.path)
        except BaseException:
            self._discard()
            raise
        return self.path

    def abort(self) -> None:
        """Stop ffmpeg and delete the temporary file: nothing is left at the destination."""
        if self._open:
            self._open = False
            try:
                self._writer.close()
            finally:
                self._discard()

    def __enter__(self) -> Mp4Writer:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, traceback: TracebackType | None
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def encode_png(rgb: np.ndarray) -> bytes:
    """PNG bytes of an (H, W, 3) uint8 RGB image."""
    ok, data = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return data.tobytes()


def write_png_atomic(path: Path, rgb: np.ndarray) -> Path:
    """Write an RGB image as PNG through a temporary file and a rename."""
    write_bytes_atomic(Path(path), encode_png(rgb))
    return Path(path)
