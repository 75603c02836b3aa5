"""Render one evaluation episode: the policy drives, every control step becomes a frame.

The episode is exactly the one ``warehouse-mj eval`` runs for (seed, density, episode number):
the same ``episode_set`` entry, the same ``episode_config`` (its layout seed, density and seed),
one environment without auto-reset, reset to that entry's episode index. Every random stream is
keyed by the episode, and attentive people react to the robot by the same compiled rules here as
in the evaluation, so the same policy gives the same trajectory here as there. People are painted
by state (``render.people``): unaware, noticed the robot, distracted.

One frame per control step (10 Hz), encoded at 10 frames/s: the video runs in real time and
each frame shows exactly what the policy acted on (the physics' 10 ms substeps run inside one
``Batch.rollout`` call and are not kept). Frame 0 is the state after the reset, frame k the state
after k steps, at episode time k x 0.1 s; the last frame of a finished episode carries its outcome.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.errors import UserError
from warehouse_mj.evaluation.episode_set import EvalEpisode, episode_config, episode_set
from warehouse_mj.interface import NavBatch, NavState
from warehouse_mj.nearmiss import minimum_safe_distance_m
from warehouse_mj.policies import Policy
from warehouse_mj.render.frames import FrameRenderer, RenderSettings
from warehouse_mj.render.hud import HudState, collision_detail, draw_hud
from warehouse_mj.render.overlays import OverlayState, SceneOverlays
from warehouse_mj.render.people import PeopleCounts, PeoplePainter
from warehouse_mj.render.sheet import ContactSheet
from warehouse_mj.render.video import Mp4Writer, write_png_atomic
from warehouse_mj.scene import SceneOptions

DEFAULT_RAY_STRIDE = 2  # 180 of the 360 beams: see overlays.py and tools/bench_render.py
CLEARANCE_CUTOFF_M = next(f.default for f in fields(SceneOptions) if f.name == "clearance_cutoff_m")


def eval_episode(seed: int, density: str, episode: int) -> EvalEpisode:
    """Entry ``episode`` of the evaluation set for (seed, density); one-line UserError if impossible."""
    if isinstance(episode, bool) or not isinstance(episode, int) or episode < 0:
        raise UserError(f"--episode must be a non-negative integer, got {episode!r}")
    return episode_set(seed, density, episode + 1)[episode]


def eval_episode_env(seed: int, density: str, episode: int, base: EnvConfig | None = None) -> WarehouseNavBatch:
    """One environment, no auto-reset, at the start of the evaluation's episode ``episode``."""
    ep = eval_episode(seed, density, episode)
    config = episode_config(base or EnvConfig(), ep, seed)
    env = WarehouseNavBatch(config, 1, auto_reset=False)
    env.reset_envs(np.array([0]), np.array([ep.episode_index]))
    return env


def sheet_path_for(video: Path) -> Path:
    """FILE_sheet.png beside FILE.mp4."""
    return video.with_name(f"{video.stem}_sheet.png")


def frames_for_seconds(seconds: float, control_hz: float) -> int:
    """Frames in a video capped at ``seconds``: ceil(seconds x rate), at least 1."""
    return max(1, math.ceil(seconds * control_hz - 1e-9))


class EpisodeRecorder:
    """Steps a policy through the environment's current episode and renders each state.

    Reads the environment through the ``NavBatch`` interface alone (any batch of one environment
    without auto-reset): its state record, route, and the physics model and state of env 0.
    """

    def __init__(
        self,
        env: NavBatch,
        policy: Policy,
        settings: RenderSettings,
        title: str = "",
        ray_stride: int = DEFAULT_RAY_STRIDE,
    ) -> None:
        if env.num_envs != 1 or env.auto_reset:
            raise ValueError("EpisodeRecorder needs one environment without auto-reset")
        self.env = env
        self.policy = policy
        self.title = title
        route = env.route_m(0)  # raises unless the environment was reset
        self.state: NavState = env.state()
        cfg = env.near_miss_config
        self.event_clearance_m = cfg.event_clearance_m
        self.overlays = SceneOverlays(
            env.robot,
            route,
            tuple(self.state.goal_xy_m[0]),
            env.config.goal_tolerance_m,
            ray_stride=ray_stride,
            near_miss_radius_m=cfg.event_clearance_m,
        )
        # the model after the reset: the copy carries this episode's debris sizes
        self.renderer = FrameRenderer(env.physics_model(0), settings, extra_geoms=self.overlays.max_geoms)
        self.people = PeoplePainter(self.renderer.model)
        self._people_counts: PeopleCounts | None = None
        self.policy.reset(np.ones(1, dtype=bool))
        self.obs = env.observation()
        self._msd_m = float(minimum_safe_distance_m(0.0, 0.0, env.robot.max_decel_mps2, cfg))
        self._in_danger = False
        self._nearest = -1
        self.done = False
        self.steps = 0
        self.summary: dict | None = None  # the environment's episode summary once it ended
        self.render_s = 0.0  # time spent rendering and drawing (not stepping)
        self._line_width = max(1.0, 2.0 * settings.height / 480.0)  # lines are in pixels: keep their look

    @property
    def outcome(self) -> str | None:
        """success, collision, timeout or fault once the episode ended; None while it runs."""
        return None if self.summary is None else str(self.summary["outcome"])

    def step(self) -> bool:
        """One control step of the policy; True when the episode ended."""
        if self.done:
            return True
        actions = np.asarray(self.policy.act(self.obs, self.state), dtype=np.float64).reshape(1, 2)
        self.obs, _, terminated, truncated, info = self.env.step(actions)
        self.state = self.env.state()
        self.steps += 1
        near = self.state.near_miss
        self._msd_m = float(near.msd_m[0])
        self._in_danger = bool(near.in_danger[0])
        self._nearest = int(near.nearest_beam[0])
        if terminated[0] or truncated[0]:
            self.done = True
            self.summary = info["episodes"][0]
        return self.done

    def overlay_state(self) -> OverlayState:
        """What the scene overlays show now."""
        state = self.state
        return OverlayState(
            xy=(float(state.xy_m[0, 0]), float(state.xy_m[0, 1])),
            yaw_rad=float(state.yaw_rad[0]),
            ranges_m=state.ranges_m[0],
            nearest_beam=self._nearest,
            msd_m=self._msd_m,
            in_danger=self._in_danger,
            near_miss=self.near_miss_on,
            subgoal_xy=None if self.done else (float(state.subgoal_xy_m[0, 0]), float(state.subgoal_xy_m[0, 1])),
        )

    @property
    def near_miss_on(self) -> bool:
        """Ground-truth clearance in the near-miss zone (the event counter's zone, or under its threshold)."""
        state = self.state
        return bool(state.in_near_miss_zone[0]) or float(state.clearance_m[0]) < self.event_clearance_m

    def hud_state(self) -> HudState:
        """What the HUD shows now."""
        state = self.state
        near_misses = int(self.summary["near_misses"]) if self.summary else int(state.near_misses[0])
        return HudState(
            time_s=float(state.episode_time_s[0]),
            speed_mps=float(state.speed_mps[0]),
            yaw_rate_radps=float(state.yaw_rate_radps[0]),
            clearance_m=float(state.clearance_m[0]),
            msd_m=self._msd_m,
            near_misses=near_misses,
            near_miss=self.near_miss_on,
            in_danger=self._in_danger,
            outcome=self.outcome,
            outcome_detail=collision_detail(self.summary.get("collision")) if self.summary else "",
            people=self._people_counts,
        )

    def frame(self, overlays: bool = True, hud: bool = True) -> np.ndarray:
        """(H, W, 3) uint8 RGB of the current state, with overlays and HUD unless turned off."""
        start = time.perf_counter()
        self.renderer.sync(self.env.physics_state(0))
        if len(self.people.geom_ids):
            self._people_counts = self.people.paint(self.env.people_awareness(0))
        decorate = None
        if overlays:
            state = self.overlay_state()

            def decorate(scene) -> None:
                self.overlays.add(scene, state, self._line_width)

        image = self.renderer.render(decorate)
        if hud:
            draw_hud(image, self.hud_state(), self.title, CLEARANCE_CUTOFF_M)
        self.render_s += time.perf_counter() - start
        return image

    def frames(self, max_frames: int | None = None) -> Iterator[np.ndarray]:
        """Frame 0 (the reset state), then one per step until the episode ends or max_frames."""
        if max_frames is not None and max_frames < 1:
            raise ValueError(f"max_frames must be >= 1, got {max_frames}")
        count = 1
        yield self.frame()
        while not self.done and (max_frames is None or count < max_frames):
            self.step()
            count += 1
            yield self.frame()

    def close(self) -> None:
        """Free the renderer (the environment belongs to the caller)."""
        self.renderer.close()


@dataclass(frozen=True)
class RenderResult:
    """What ``record_episode`` wrote and what happened in the episode."""

    video: Path
    sheet: Path
    frames: int
    width: int
    height: int
    fps: float
    outcome: str | None  # None: cut by max_frames before the episode ended
    episode_time_s: float
    near_misses: int
    min_clearance_m: float
    render_s: float  # rendering + overlays + HUD
    total_s: float  # everything: stepping, policy, encoding

    @property
    def render_fps(self) -> float:
        """Frames per second of rendering alone."""
        return self.frames / self.render_s if self.render_s > 0 else float("inf")


def record_episode(recorder: EpisodeRecorder, out: Path, max_frames: int | None = None) -> RenderResult:
    """Render the recorder's episode to ``out`` (MP4) and ``FILE_sheet.png``; both atomic."""
    start = time.perf_counter()
    settings = recorder.renderer.settings
    sheet = ContactSheet()
    fps = recorder.env.config.control_hz
    out = Path(out)
    sheet_path = sheet_path_for(out)
    with Mp4Writer(out, settings.width, settings.height, fps) as writer:
        for image in recorder.frames(max_frames):
            writer.write(image)
            sheet.add(image)
        sheet_image = sheet.image()
    write_png_atomic(sheet_path, sheet_image)
    state = recorder.state
    summary = recorder.summary
    return RenderResult(
        video=out,
        sheet=sheet_path,
        frames=writer.frames,
        width=settings.width,
        height=settings.height,
        fps=fps,
        outcome=recorder.outcome,
        episode_time_s=float(summary["time_s"]) if summary else float(state.episode_time_s[0]),
        near_misses=int(summary["near_misses"]) if summary else int(state.near_misses[0]),
        min_clearance_m=float(summary["min_clearance_m"]) if summary else float(state.min_clearance_m[0]),
        render_s=recorder.render_s,
        total_s=time.perf_counter() - start,
    )
