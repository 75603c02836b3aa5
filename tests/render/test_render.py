"""Offscreen rendering of episodes: frames, overlays, HUD, the MP4, the contact sheet and the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import cv2
import imageio_ffmpeg
import mujoco
import numpy as np
import pytest

from warehouse_mj.bench import pursuit_actions
from warehouse_mj.env import EnvConfig
from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.evaluation.episode_set import episode_set
from warehouse_mj.render.frames import RenderSettings
from warehouse_mj.render.gl import configure_gl, default_gl_backend
from warehouse_mj.render.overlays import (
    NEAR_MISS_DISC_RGBA,
    OverlayState,
    SceneOverlays,
    envelope_outline,
    range_colors,
    simplify_polyline,
)
from warehouse_mj.render.recorder import (
    EpisodeRecorder,
    eval_episode_env,
    frames_for_seconds,
    record_episode,
    sheet_path_for,
)
from warehouse_mj.render.sheet import ContactSheet

W, H = 320, 240  # small frames: every behaviour shows, at a fraction of the cost of 640x480
BASE = EnvConfig(layout_preset="small", threads=1)


class PursuitPolicy:
    """Steer to the route's subgoal (warehouse_mj.bench.pursuit_actions): the robot moves."""

    name = "pursuit"

    def __init__(self, env: WarehouseNavBatch) -> None:
        self.env = env

    def reset(self, done: np.ndarray) -> None:
        """Stateless."""

    def act(self, obs: dict[str, np.ndarray], state=None) -> np.ndarray:
        """Commands for every environment."""
        return pursuit_actions(obs, self.env.robot)


class TurnInPlace:
    """Stand still and turn: the episode lasts until its timeout, never a collision."""

    name = "turn"

    def reset(self, done: np.ndarray) -> None:
        """Stateless."""

    def act(self, obs: dict[str, np.ndarray], state=None) -> np.ndarray:
        """Turn at 0.5 rad/s."""
        return np.tile([0.0, 0.5], (obs["proprio"].shape[0], 1))


class FullSpeed:
    """Straight ahead at top speed: the episode ends early (collision, or success by luck)."""

    name = "full_speed"

    def reset(self, done: np.ndarray) -> None:
        """Stateless."""

    def act(self, obs: dict[str, np.ndarray], state=None) -> np.ndarray:
        """1.5 m/s, no turn."""
        return np.tile([1.5, 0.0], (obs["proprio"].shape[0], 1))


def decode(path: Path) -> tuple[dict, list[np.ndarray]]:
    """Meta data and RGB frames of a video, through imageio-ffmpeg's ffmpeg."""
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    frames = [np.frombuffer(buf, np.uint8).reshape(h, w, 3) for buf in reader]
    return meta, frames


@pytest.fixture(scope="module")
def follow_recorder():
    env = eval_episode_env(0, "high", 0, BASE)
    recorder = EpisodeRecorder(env, PursuitPolicy(env), RenderSettings(W, H, "follow"), title="pursuit | test")
    yield recorder
    recorder.close()
    env.close()


# ----- frames -------------------------------------------------------------------------------------


def test_frames_are_not_blank_and_change_as_the_robot_moves(follow_recorder):
    rec = follow_recorder
    start_xy = rec.env.xy[0].copy()
    frames = list(rec.frames(max_frames=6))
    assert len(frames) == 6 or rec.done
    for frame in frames:
        assert frame.shape == (H, W, 3) and frame.dtype == np.uint8
        assert frame.std() > 20.0, "a blank or flat frame"
    assert np.hypot(*(rec.env.xy[0] - start_xy)) > 0.05, "the robot did not move"
    change = np.abs(frames[-1].astype(int) - frames[0].astype(int)).max(axis=2)
    assert (change > 20).mean() > 0.05, "the frames do not change over time"


def test_overlays_show_around_the_robot_and_the_hud_in_its_corner(follow_recorder):
    rec = follow_recorder
    plain = rec.frame(overlays=False, hud=False).astype(int)
    overlaid = rec.frame(overlays=True, hud=False).astype(int)
    with_hud = rec.frame(overlays=True, hud=True).astype(int)
    changed = np.abs(overlaid - plain).max(axis=2) > 20
    # the follow camera looks over the robot: it is in the middle third, lower half of the frame
    around_robot = changed[H // 2 :, W // 3 : 2 * W // 3]
    assert around_robot.mean() > 0.05, "no overlays drawn around the robot"
    hud = np.abs(with_hud - overlaid).max(axis=2) > 20
    assert hud[: H // 5, : W // 3].mean() > 0.02, "no HUD text in the top-left corner"
    assert hud[H // 2 :, :].mean() < 0.01, "the HUD covers the scene"


def test_top_camera_frames_differ_from_follow_camera(follow_recorder):
    env = follow_recorder.env
    top = EpisodeRecorder(env, TurnInPlace(), RenderSettings(W, H, "top"))
    try:
        image = top.frame()
    finally:
        top.close()
    assert image.std() > 20.0
    assert np.abs(image.astype(int) - follow_recorder.frame().astype(int)).mean() > 10.0


def test_near_miss_adds_a_red_disc_and_turns_the_envelope_red(robot):
    overlays = SceneOverlays(robot, np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]]), (5.0, 5.0), 0.3)
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
    ranges = np.full(robot.lidar_beams, 2.0, dtype=np.float32)

    def geoms(near_miss: bool) -> list[tuple[int, tuple[float, ...]]]:
        scene = mujoco.MjvScene(model, maxgeom=overlays.max_geoms)
        state = OverlayState((0.0, 0.0), 0.0, ranges, 10, 0.6, False, near_miss, (1.0, 0.0))
        overlays.add(scene, state)
        return [(int(g.type), tuple(np.round(g.rgba, 2))) for g in scene.geoms[: scene.ngeom]]

    calm, alarm = geoms(False), geoms(True)
    disc = (int(mujoco.mjtGeom.mjGEOM_CYLINDER), tuple(np.round(np.float32(NEAR_MISS_DISC_RGBA), 2)))
    assert disc in alarm and disc not in calm
    red_lines = [g for g in alarm if g[0] == mujoco.mjtGeom.mjGEOM_LINE and g[1][:3] == (1.0, 0.05, 0.05)]
    assert len(red_lines) >= 4 * 6, "the envelope is not drawn red"
    rays = [g for g in calm if g[0] == mujoco.mjtGeom.mjGEOM_LINE]
    assert len(rays) > robot.lidar_beams // 2, "rays, route and envelope missing"


def test_overlay_geometry_helpers():
    colors = range_colors(np.array([0.1, 1.0, 10.0]))
    assert colors[0, 0] > 0.9 and colors[0, 1] < 0.3  # close: red
    assert colors[2, 1] > 0.8 and colors[2, 0] < 0.3  # far: green
    dense = np.column_stack([np.linspace(0, 4, 41), np.zeros(41)])
    route = np.concatenate([dense, np.column_stack([np.full(30, 4.0), np.linspace(0.1, 3, 30)])])
    corners = simplify_polyline(route)
    np.testing.assert_allclose(corners, [[0, 0], [4, 0], [4, 3]], atol=1e-9)
    outline = envelope_outline(0.35, 0.25, 0.5)
    # every outline point is 0.5 m from the rectangle
    dx = np.maximum(np.abs(outline[:, 0]) - 0.35, 0.0)
    dy = np.maximum(np.abs(outline[:, 1]) - 0.25, 0.0)
    np.testing.assert_allclose(np.hypot(dx, dy), 0.5, atol=1e-9)


# ----- video and contact sheet ---------------------------------------------------------------------


def test_mp4_decodes_with_the_expected_frames_size_and_codec_and_the_sheet_is_a_png(tmp_path):
    env = eval_episode_env(0, "medium", 1, BASE)
    recorder = EpisodeRecorder(env, TurnInPlace(), RenderSettings(W, H, "follow"))
    out = tmp_path / "clip.mp4"
    try:
        result = record_episode(recorder, out, max_frames=frames_for_seconds(0.8, env.config.control_hz))
    finally:
        recorder.close()
        env.close()
    assert result.frames == 8 and result.outcome is None  # cut by --seconds, not finished
    meta, frames = decode(out)
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p")
    assert meta["size"] == (W, H) and meta["fps"] == pytest.approx(10.0)
    assert len(frames) == 8
    assert all(f.std() > 20.0 for f in frames)
    sheet = sheet_path_for(out)
    assert sheet == tmp_path / "clip_sheet.png"
    assert sheet.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = cv2.imread(str(sheet))
    assert image.shape[:2] == ContactSheet.expected_shape(W, H)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clip.mp4", "clip_sheet.png"], "temporary files left"


def test_a_finished_episode_ends_the_video_with_its_outcome(tmp_path):
    env = eval_episode_env(0, "high", 0, BASE)
    recorder = EpisodeRecorder(env, FullSpeed(), RenderSettings(160, 120, "top"))
    try:
        result = record_episode(recorder, tmp_path / "crash.mp4")
    finally:
        recorder.close()
        env.close()
    assert result.outcome in ("collision", "success", "timeout")
    assert result.frames == recorder.steps + 1  # the reset state, then one frame per control step
    _, frames = decode(tmp_path / "crash.mp4")
    assert len(frames) == result.frames


def test_contact_sheet_keeps_bounded_memory_and_spans_the_episode():
    sheet = ContactSheet(capacity=16)
    for k in range(1000):
        sheet.add(np.full((20, 40, 3), k % 256, np.uint8))
        assert len(sheet._tiles) <= 17
    picks = sheet.picks()
    assert picks[0] == 0 and picks[-1] == 999 and len(picks) == 6
    gaps = np.diff(picks)
    assert gaps.min() > 0.6 * gaps.max(), f"tiles not evenly spread: {picks}"
    assert sheet.image().shape == (*ContactSheet.expected_shape(40, 20), 3)


def test_the_rendered_episode_is_the_evaluations(robot):
    ep = episode_set(3, "low", 13)[12]
    env = eval_episode_env(3, "low", 12, BASE)
    try:
        assert env.episode_index[0] == ep.episode_index
        assert env.worlds[0].layout.seed == ep.layout_seed
        assert env.config.density == "low" and env.config.seed == 3
    finally:
        env.close()
    assert frames_for_seconds(1.0, 10.0) == 10
    assert frames_for_seconds(0.01, 10.0) == 1
    assert frames_for_seconds(0.25, 10.0) == 3


# ----- the OpenGL backend ---------------------------------------------------------------------------


def test_mujoco_gl_is_chosen_when_unset_and_kept_when_set():
    env: dict[str, str] = {}
    assert configure_gl(env) == default_gl_backend() == env["MUJOCO_GL"]
    env = {"MUJOCO_GL": "egl"}
    assert configure_gl(env) == "egl"
    clean = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    code = "import os, warehouse_mj, mujoco; print(os.environ['MUJOCO_GL'])"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=clean)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == default_gl_backend()
    # mujoco imported first (GLFW default, no display): the renderer still gets the asked-for backend
    clean.pop("DISPLAY", None)
    clean.pop("WAYLAND_DISPLAY", None)
    code = (
        "import mujoco, warehouse_mj; from warehouse_mj.render.gl import align_mujoco_gl; "
        'm = mujoco.MjModel.from_xml_string(\'<mujoco><worldbody><geom type="box" size=".5 .5 .5"/>'
        "</worldbody></mujoco>'); d = mujoco.MjData(m); mujoco.mj_forward(m, d); "
        "backend = align_mujoco_gl(); r = mujoco.Renderer(m, 48, 64); r.update_scene(d); "
        "print(backend, r.render().std() > 0); r.close()"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=clean)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == [default_gl_backend(), "True"]


# ----- the command line -----------------------------------------------------------------------------


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "warehouse_mj.cli", *args], capture_output=True, text=True)


@pytest.mark.parametrize(
    "extra",
    [
        ["--size", "640x"],
        ["--size", "0x480"],
        ["--size", "abc"],
        ["--size", "641x480"],
        ["--size", "3840x2160"],
        ["--camera", "side"],
        ["--seconds", "-2"],
        ["--seconds", "0"],
        ["--density", "extreme"],
        ["--episode", "-1"],
        ["--policy", "no_such_policy.pt"],
        ["--policy", "random"],
        ["--out-name", "video.avi"],
        ["--out-name", "folder"],
        ["--seed", "-1"],
        ["--randomization", "no_such_preset"],
    ],
)
def test_bad_arguments_give_one_line_exit_2_and_write_nothing(tmp_path, extra):
    args = {"--policy": "dwa", "--seed": "0", "--layout": "small"}
    out = tmp_path / "v.mp4"
    if extra[0] == "--out-name":
        out = tmp_path / extra[1]
    else:
        args[extra[0]] = extra[1]
    result = run_cli("render", *[x for kv in args.items() for x in kv], "--out", str(out))
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "error" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_out_in_a_folder_that_cannot_be_written_is_refused(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    for out in (blocker / "v.mp4", Path("/proc/warehouse_mj_render_test/v.mp4")):
        result = run_cli("render", "--policy", "dwa", "--seed", "0", "--out", str(out))
        assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "cannot write" in result.stderr
    folder = tmp_path / "taken.mp4"
    folder.mkdir()
    result = run_cli("render", "--policy", "dwa", "--seed", "0", "--out", str(folder))
    assert result.returncode == 2 and "is a folder" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "taken.mp4"]
    assert list(folder.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_out_in_a_read_only_folder_is_refused(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        result = run_cli("render", "--policy", "dwa", "--seed", "0", "--out", str(locked / "v.mp4"))
    finally:
        locked.chmod(0o700)
    assert result.returncode == 2 and "cannot write" in result.stderr
    assert list(locked.iterdir()) == []


def test_cli_renders_a_dwa_episode(tmp_path):
    pytest.importorskip("warehouse_mj.planners.dwa")
    out = tmp_path / "sub" / "dwa.mp4"
    result = run_cli(
        "render", "--policy", "dwa", "--seed", "0", "--layout", "small", "--seconds", "0.5",
        "--size", "320x240", "--camera", "top", "--out", str(out),
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "wrote" in result.stdout and "frames/s" in result.stdout
    meta, frames = decode(out)
    assert meta["size"] == (320, 240) and len(frames) == 5
    assert (tmp_path / "sub" / "dwa_sheet.png").is_file()


def test_a_shipped_policy_is_titled_by_its_folder_not_its_file(tmp_path):
    """training/policies/<name>/policy.onnx renders as <name>, as eval's tables name it."""
    pytest.importorskip("onnxruntime")
    shipped = Path(__file__).resolve().parents[2] / "training" / "policies" / "near_miss" / "policy.onnx"
    out = tmp_path / "near_miss.mp4"
    result = run_cli(
        "render", "--policy", str(shipped), "--seed", "0", "--layout", "small", "--seconds", "0.3",
        "--size", "160x120", "--camera", "top", "--out", str(out),
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "density, policy near_miss:" in result.stdout


class FailsOnThirdStep(TurnInPlace):
    """A policy that crashes mid-episode."""

    def __init__(self) -> None:
        self.calls = 0

    def act(self, obs: dict[str, np.ndarray], state=None) -> np.ndarray:
        """Turn, then fail."""
        self.calls += 1
        if self.calls == 3:
            raise RuntimeError("policy crashed")
        return super().act(obs, state)


def test_a_render_that_fails_midway_leaves_no_file_and_no_folder(tmp_path):
    env = eval_episode_env(0, "none", 0, BASE)
    recorder = EpisodeRecorder(env, FailsOnThirdStep(), RenderSettings(160, 120, "top"))
    try:
        with pytest.raises(RuntimeError, match="policy crashed"):
            record_episode(recorder, tmp_path / "new" / "deeper" / "x.mp4")
    finally:
        recorder.close()
        env.close()
    assert list(tmp_path.iterdir()) == []
