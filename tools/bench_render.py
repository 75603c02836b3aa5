"""Render rate of `warehouse-mj render` frames: frames/s for each camera, overlays on/off, shadows on/off.

Usage: MUJOCO_GL=osmesa .venv/bin/python tools/bench_render.py [--size 640x480] [--rounds 5] [--frames 20]

Prints one JSON document. Every configuration renders the same episode (the evaluation's
seed 0, episode 0, high density) on one shared environment; the robot turns slowly in place so
that the scan, the envelope and the moving people change from frame to frame. Only the frame
(sync, scene update, overlays, rasterisation, read-back, HUD) is timed, not the stepping. The
machines are shared and noisy: configurations are timed in alternating rounds and the medians
are reported, and the ray-subset variants show what drawing all 360 beams costs. "shadows" means
shadows and reflections both on (the sun given a shadow, the floor a reflectance; see
warehouse_mj/render/frames.py). The end-to-end rate records a video with the default settings
(policy, physics, rendering and H.264 encoding together).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

# the package import sets MUJOCO_GL (osmesa without an NVIDIA GPU) before mujoco is imported
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.render.frames import RenderSettings, gl_backend
from warehouse_mj.render.recorder import EpisodeRecorder, eval_episode_env, record_episode


class TurnInPlace:
    """A stand-in policy: turn slowly on the spot (the scene changes, the episode lasts)."""

    name = "turn"

    def reset(self, done: np.ndarray) -> None:
        """Nothing to forget."""

    def act(self, obs: dict[str, np.ndarray], state=None) -> np.ndarray:
        """(N, 2): stand still, turn at 0.6 rad/s."""
        n = obs["proprio"].shape[0]
        return np.tile([0.0, 0.6], (n, 1))


def _size(text: str) -> tuple[int, int]:
    width, _, height = text.partition("x")
    return int(width), int(height)


def main() -> int:
    """Run the benchmark and print its JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="640x480", help="frame size WxH (default: %(default)s)")
    parser.add_argument("--layout", default="medium", help="layout preset (default: %(default)s)")
    parser.add_argument("--rounds", type=int, default=5, help="alternating timing rounds (default: %(default)s)")
    parser.add_argument("--frames", type=int, default=20, help="frames per configuration and round")
    parser.add_argument("--video-frames", type=int, default=100, help="frames of the end-to-end video")
    args = parser.parse_args()
    width, height = _size(args.size)

    env = eval_episode_env(0, "high", 0, EnvConfig(layout_preset=args.layout, threads=1))
    policy = TurnInPlace()
    configs: dict[str, tuple[EpisodeRecorder, bool]] = {}
    for camera in ("follow", "top"):
        for shadows in (False, True):
            for overlays in (False, True):
                settings = RenderSettings(width, height, camera, shadows=shadows, reflections=shadows)
                key = f"{camera}/{'overlays' if overlays else 'plain'}/{'shadows_on' if shadows else 'shadows_off'}"
                configs[key] = (EpisodeRecorder(env, policy, settings), overlays)
        for stride in (1, 4):
            settings = RenderSettings(width, height, camera)
            key = f"{camera}/overlays_rays_every_{stride}/shadows_off"
            configs[key] = (EpisodeRecorder(env, policy, settings, ray_stride=stride), True)
    stepper = next(iter(configs.values()))[0]
    fps: dict[str, list[float]] = {key: [] for key in configs}
    for recorder, overlays in configs.values():  # warm-up: first frames compile shaders
        recorder.frame(overlays=overlays)
    for _ in range(args.rounds):
        for key, (recorder, overlays) in configs.items():
            elapsed = 0.0
            for _ in range(args.frames):
                if stepper.step():  # untimed; a finished episode starts the next one
                    env.reset_envs(np.array([0]), np.array([int(env.episode_index[0]) + 1]))
                    stepper.done = False
                    stepper.summary = None
                start = time.perf_counter()
                recorder.frame(overlays=overlays)
                elapsed += time.perf_counter() - start
            fps[key].append(args.frames / elapsed)
    for recorder, _ in configs.values():
        recorder.close()
    env.close()

    medians = {key: round(statistics.median(values), 1) for key, values in fps.items()}
    table: dict[str, dict[str, dict[str, float]]] = {}
    for key, value in medians.items():
        camera, variant, shadows = key.split("/")
        table.setdefault(camera, {}).setdefault(variant, {})[shadows] = value

    env = eval_episode_env(0, "high", 0, EnvConfig(layout_preset=args.layout, threads=1))
    recorder = EpisodeRecorder(env, TurnInPlace(), RenderSettings(width, height, "follow"))
    with tempfile.TemporaryDirectory() as folder:
        result = record_episode(recorder, Path(folder) / "bench.mp4", max_frames=args.video_frames)
    recorder.close()
    env.close()

    document = {
        "frames_per_s": table,
        "end_to_end_follow_frames_per_s": round(result.frames / result.total_s, 1),
        "end_to_end_render_share": round(result.render_s / result.total_s, 3),
        "settings": {
            "size": f"{width}x{height}",
            "layout_preset": args.layout,
            "rounds": args.rounds,
            "frames_per_round": args.frames,
            "statistic": "median over rounds",
            "mujoco_gl": gl_backend(),
            "cpus": os.cpu_count(),
            "machine": platform.machine(),
        },
    }
    print(json.dumps(document, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
