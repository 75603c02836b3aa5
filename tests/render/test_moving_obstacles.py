"""Frames draw the people and AGVs where the simulation has them (issue 20: videos showed none).

People, AGVs and debris are mocap bodies: a frame rebuilt from a state without mocap poses draws
them parked under the floor. Here a top-camera frame is rendered through the renderer's own
path (``FrameRenderer.sync(physics_state)``), and each obstacle's expected pixel is computed
independently: the obstacle simulation's xy (``people.xy``, ``agvs.xy``), the configured body
heights, and a pinhole projection through the fixed top camera's pose and field of view. The
frame is lit flat (ambient light 1, no diffuse or specular light) so that a surface's pixel is its
material's RGBA exactly, and the obstacle's own colour can be asked for at its pixel.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from warehouse_mj.env import EnvConfig
from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.obstacles import AGVConfig
from warehouse_mj.render.frames import FrameRenderer, RenderSettings
from warehouse_mj.scene import AGV_RGBA, PERSON_RGBA

W, H = 640, 480  # a person's head is about 10 px across from the top camera here
CONFIG = EnvConfig(layout_preset="small", layout_seeds=(3,), people=6, agvs=2, debris=0, seed=11, threads=1)
STEPS = 5  # the obstacles have left their reset poses
COLOUR_TOLERANCE = 3  # grey levels: 8-bit rounding of the material's colour under flat light
MARGIN_PX = 8  # obstacles this close to the frame's edge are not checked


def _light_flat(model: mujoco.MjModel) -> None:
    """Ambient light 1 and nothing else: every unlit-by-texture surface renders as its RGBA."""
    model.light_ambient[:] = 0.0
    model.light_diffuse[:] = 0.0
    model.light_specular[:] = 0.0
    model.vis.headlight.active = 1
    model.vis.headlight.ambient[:] = 1.0
    model.vis.headlight.diffuse[:] = 0.0
    model.vis.headlight.specular[:] = 0.0


def _assert_colour_at(image: np.ndarray, pixel: tuple[int, int], rgba: tuple[float, ...], what: str) -> None:
    expected = np.round(255.0 * np.array(rgba[:3]))
    found = image[pixel].astype(np.float64)
    assert np.abs(found - expected).max() <= COLOUR_TOLERANCE, f"no {what} at pixel {pixel}: {found} != {expected}"


def _top_camera_projection(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray, float]:
    """(position, rotation, focal length in px) of the world-fixed top camera, from MuJoCo's kinematics."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    cam = model.camera("top").id
    assert model.cam_projection[cam] == mujoco.mjtProjection.mjPROJ_PERSPECTIVE
    focal_px = 0.5 * H / np.tan(np.radians(0.5 * model.cam_fovy[cam]))
    return data.cam_xpos[cam].copy(), data.cam_xmat[cam].reshape(3, 3).copy(), float(focal_px)


def _pixel(point_m: np.ndarray, camera: tuple[np.ndarray, np.ndarray, float]) -> tuple[int, int]:
    """(row, column) of a world point: MuJoCo cameras look along their -z, x right and y up."""
    position, rotation, focal_px = camera
    local = rotation.T @ (np.asarray(point_m) - position)
    column = 0.5 * W + focal_px * local[0] / -local[2]
    row = 0.5 * H - focal_px * local[1] / -local[2]
    return round(float(row)), round(float(column))


def _in_view(pixel: tuple[int, int]) -> bool:
    row, column = pixel
    return MARGIN_PX <= row < H - MARGIN_PX and MARGIN_PX <= column < W - MARGIN_PX


@pytest.fixture(scope="module")
def rendered():
    env = WarehouseNavBatch(CONFIG, 1, auto_reset=False)
    env.reset_envs(np.array([0]), np.array([0]))
    for _ in range(STEPS):
        env.step(np.array([[0.3, 0.0]]))
    model = env.physics_model(0)
    _light_flat(model)
    camera = _top_camera_projection(model)
    with FrameRenderer(model, RenderSettings(W, H, "top")) as renderer:
        renderer.sync(env.physics_state(0))
        image = renderer.render()
    world = env.worlds[0]
    truth = {"people": world.people.xy[0].copy(), "agvs": world.agvs.xy[0].copy()}
    yield image, camera, truth
    env.close()


def test_every_person_in_view_is_drawn_in_the_person_colour_where_the_simulation_has_them(rendered):
    image, camera, truth = rendered
    people = CONFIG.people_config()
    # the centre of the capsule's top hemisphere: from above, its pixel is on the person's head
    head_z_m = people.height_m - people.radius_m
    pixels = [_pixel([x, y, head_z_m], camera) for x, y in truth["people"]]
    in_view = [p for p in pixels if _in_view(p)]
    assert len(in_view) >= 3, "too few people in the top camera's view to check"
    for pixel in in_view:
        _assert_colour_at(image, pixel, PERSON_RGBA, "person")


def test_every_agv_in_view_is_drawn_in_the_agv_colour_where_the_simulation_has_them(rendered):
    image, camera, truth = rendered
    top_z_m = AGVConfig().height_m  # the AGV box's top face
    pixels = [_pixel([x, y, top_z_m], camera) for x, y in truth["agvs"]]
    in_view = [p for p in pixels if _in_view(p)]
    assert in_view, "no AGV in the top camera's view to check"
    for pixel in in_view:
        _assert_colour_at(image, pixel, AGV_RGBA, "AGV")
