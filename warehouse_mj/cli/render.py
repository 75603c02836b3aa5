"""``warehouse-mj render``: an H.264 MP4 of one evaluation episode, with near-miss overlays.

The episode is the one ``warehouse-mj eval`` runs for the same --seed, --density and --episode
(see warehouse_mj/render/recorder.py). --seed is required, as for ``layout``: a video is only
worth sharing if it can be reproduced, and the seed is what names the episode. Rendering is
offscreen (MUJOCO_GL=osmesa by default, EGL where an NVIDIA GPU is present; set MUJOCO_GL to
override). Every argument is checked before anything is rendered: a bad one gives one line on
stderr, exit code 2, and no file.
"""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

from warehouse_mj.cli.argtypes import positive_int, positive_seconds
from warehouse_mj.cli.episode_args import add_episode_arguments, episode_base_config, episode_policy

CAMERAS = ("follow", "top")
_SIZE = re.compile(r"^\s*(\d{1,5})\s*[xX]\s*(\d{1,5})\s*$")
# Kept in step with warehouse_mj.render.frames (not imported: --help must stay light).
MAX_SIZE = (1920, 1080)
MIN_SIZE = (160, 120)


def parse_size(text: str) -> tuple[int, int]:
    """WIDTHxHEIGHT, both even, between 160x120 and 1920x1080 (the models' offscreen buffer)."""
    match = _SIZE.match(text)
    if match is None:
        raise argparse.ArgumentTypeError(f"invalid size {text!r}: expected WIDTHxHEIGHT such as 640x480")
    width, height = int(match.group(1)), int(match.group(2))
    if not (MIN_SIZE[0] <= width <= MAX_SIZE[0] and MIN_SIZE[1] <= height <= MAX_SIZE[1]):
        raise argparse.ArgumentTypeError(
            f"size {width}x{height} is out of range: {MIN_SIZE[0]}x{MIN_SIZE[1]} to {MAX_SIZE[0]}x{MAX_SIZE[1]}"
        )
    if width % 2 or height % 2:
        raise argparse.ArgumentTypeError(f"size {width}x{height} must be even in both (H.264 with yuv420p)")
    return width, height


def _mp4(text: str) -> Path:
    path = Path(text)
    if path.suffix.lower() != ".mp4" or not path.stem:
        raise argparse.ArgumentTypeError(f"{text!r} is not an .mp4 file name")
    return path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``warehouse-mj render``."""
    add_episode_arguments(parser, seed_required=True)
    parser.add_argument(
        "--seconds",
        type=positive_seconds,
        default=None,
        metavar="T",
        help="cap the video at T s (default: the whole episode)",
    )
    parser.add_argument(
        "--camera", choices=CAMERAS, default="follow", help="behind the robot or over the floor (default: follow)"
    )
    parser.add_argument(
        "--size", type=parse_size, default=(640, 480), metavar="WxH", help="frame size, even (default: 640x480)"
    )
    parser.add_argument(
        "--out", type=_mp4, required=True, metavar="FILE.mp4", help="the video; FILE_sheet.png beside it"
    )
    parser.add_argument(
        "--shadows",
        action="store_true",
        help="shadows and floor reflections (about 3x slower in software; off by default)",
    )
    parser.add_argument(
        "--ray-stride",
        type=positive_int,
        default=2,
        metavar="N",
        help="draw every Nth lidar beam (default: 2, 180 of 360 rays; 1 draws all at a cost)",
    )


def _check_out(out: Path) -> None:
    """One-line UserError unless ``out`` and its contact sheet can be created; writes nothing."""
    from warehouse_mj.errors import UserError
    from warehouse_mj.fileio import check_output_file
    from warehouse_mj.render.recorder import sheet_path_for

    for target in (out, sheet_path_for(out)):
        if target.is_dir():
            raise UserError(f"--out {target} is a folder")
    check_output_file(out, option="")


def run(args: argparse.Namespace) -> int:
    """Check every argument, run the episode under the policy, write the video and the sheet."""
    from warehouse_mj.errors import UserError
    from warehouse_mj.policies import policy_display_name
    from warehouse_mj.render.frames import RenderSettings, default_multisamples, gl_backend
    from warehouse_mj.render.recorder import (
        EpisodeRecorder,
        eval_episode,
        eval_episode_env,
        frames_for_seconds,
        record_episode,
    )

    out: Path = args.out
    _check_out(out)
    width, height = args.size
    settings = RenderSettings(
        width,
        height,
        args.camera,
        shadows=args.shadows,
        reflections=args.shadows,
        multisamples=default_multisamples(),
    )
    settings.validate()
    eval_episode(args.seed, args.density, args.episode)  # seed, density and number, before the heavy work
    base = episode_base_config(args)
    policy, base = episode_policy(args, base)
    env = eval_episode_env(args.seed, args.density, args.episode, base)
    name = policy_display_name(args.policy)
    title = f"{name} | seed {args.seed} ep {args.episode} | {args.density}"
    recorder = EpisodeRecorder(env, policy, settings, title=title, ray_stride=args.ray_stride)
    max_frames = None if args.seconds is None else frames_for_seconds(args.seconds, base.control_hz)
    try:
        result = record_episode(recorder, out, max_frames)
    except OSError as exc:
        raise UserError(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        recorder.close()
        env.close()
    if result.outcome is None:
        ending = f"cut at {result.episode_time_s:.1f} s by --seconds"
    else:
        ending = f"{result.outcome} at {result.episode_time_s:.1f} s"
    clearance = result.min_clearance_m
    clearance_text = f"{max(clearance, 0.0):.2f} m" if math.isfinite(clearance) else "n/a"
    print(
        f"wrote {result.video} ({result.frames} frames, {result.width}x{result.height}, "
        f"{result.fps:g} fps, H.264) and {result.sheet}"
    )
    print(
        f"  episode {args.episode} of seed {args.seed} at {args.density} density, policy {name}: {ending}, "
        f"{result.near_misses} near-miss{'es' if result.near_misses != 1 else ''}, min clearance {clearance_text}"
    )
    print(
        f"  {result.frames / result.total_s:.0f} frames/s end to end, rendering alone {result.render_fps:.0f} "
        f"frames/s ({gl_backend()} OpenGL, {args.camera} camera"
        f"{', shadows and reflections' if args.shadows else ''})"
    )
    return 0
