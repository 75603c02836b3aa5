"""Offscreen frames of one simulation: a ``mujoco.Renderer`` set up for software rendering speed.

Choices, measured with tools/bench_render.py on a 2-core CPU with OSMesa (llvmpipe):

- No multisampling (``offsamples = 0``) in software: MuJoCo's default 4x MSAA costs about half
  the frame rate there (follow camera at 640x480: about 33 -> 80 frames/s, before the floor fix
  below); edges are a little jagged. With EGL on an NVIDIA GPU, where MSAA is free, the command
  line keeps 4x (``default_multisamples``).
- A framebuffer the size of the frame (the warehouse models declare 1920x1080 so that any size up
  to that works; clearing and resolving the large buffer cost about 20% at 640x480).
- Shadows and reflections off unless asked for (``RenderSettings``). The warehouse's sun casts
  no shadow and its floor reflects nothing, so MuJoCo's scene flags alone change nothing: turning
  them "on" here means giving the sun a shadow (a 1024 px shadow map: MuJoCo's default 4096 is
  2-2.5x slower in software for no visible gain at these sizes) and the floor a reflectance, in
  this renderer's copy of the model. Even so they cost about 3-3.5x the frame time.
- The floor drawn with 2 m grid squares instead of the model's 5 cm (a plane's third size is its
  rendering grid: 5 cm makes 356,000 quads on the medium floor, which software vertex processing
  pays for in every frame). The texture maps per metre either way: the images are the same to
  within one grey level, and the top camera renders about 2.5x faster.
- MuJoCo's own rangefinder drawing is off: it would draw all 360 beams from the model's sensor
  values, not what the robot saw; the overlays draw the robot's scan instead.

The renderer holds its own copy of the simulation's model (``Batch.get_model``), so the
per-episode fields (debris sizes) are the episode's, and one MjData that each frame refreshes
from the batch's state (``mjSTATE_INTEGRATION``, mocap obstacles included) and runs only the
kinematics and camera/light stages, not the sensors.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from warehouse_mj import assets
from warehouse_mj.errors import UserError
from warehouse_mj.render.gl import active_gl_backend, align_mujoco_gl, nvidia_gpu_present

MAX_WIDTH = 1920  # the warehouse models' offscreen buffer (layout/mjcf.py)
MAX_HEIGHT = 1080
MIN_WIDTH = 160  # below this the HUD no longer fits
MIN_HEIGHT = 120
FLOOR_REFLECTANCE = 0.25  # with reflections on: a polished concrete floor
FLOOR_RENDER_GRID_M = 2.0  # the floor plane's rendering grid in this renderer's copy
SHADOW_MAP_PX = 1024  # with shadows on: MuJoCo's 4096 default costs 2-2.5x more, looks the same at 640x480


@dataclass(frozen=True)
class RenderSettings:
    """How frames are rendered. Defaults are the fast ones (see the module docstring)."""

    width: int = 640
    height: int = 480
    camera: str = "follow"
    shadows: bool = False
    reflections: bool = False
    multisamples: int = 0

    def validate(self) -> None:
        """One-line UserError for sizes MuJoCo or H.264 cannot take."""
        w, h = self.width, self.height
        if not (MIN_WIDTH <= w <= MAX_WIDTH and MIN_HEIGHT <= h <= MAX_HEIGHT):
            raise UserError(f"frame size {w}x{h} is out of range: {MIN_WIDTH}x{MIN_HEIGHT} to {MAX_WIDTH}x{MAX_HEIGHT}")
        if w % 2 or h % 2:
            raise UserError(f"frame size {w}x{h} must have even width and height (H.264 with yuv420p)")
        if self.multisamples < 0:
            raise UserError(f"multisamples must be >= 0, got {self.multisamples}")


def gl_backend() -> str:
    """The OpenGL backend MuJoCo renders with (osmesa, egl, glfw, ...), for messages."""
    return active_gl_backend()


def default_multisamples() -> int:
    """4x MSAA where EGL renders on an NVIDIA GPU (free there), none in software (half the frame rate)."""
    return 4 if gl_backend().lower() == "egl" and nvidia_gpu_present() else 0


def coarsen_floor_grid(model: mujoco.MjModel) -> None:
    """Draw the floor plane of ``model`` (a rendering copy) with 2 m grid squares instead of 5 cm.

    Software GL pays for every quad of the floor in every frame (see the module docstring); the
    floor's texture maps per metre, so the picture is the same. Also used by the interactive viewer.
    """
    floor_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, assets.FLOOR_GEOM)
    if floor_geom >= 0 and model.geom_type[floor_geom] == mujoco.mjtGeom.mjGEOM_PLANE:
        model.geom_size[floor_geom, 2] = max(model.geom_size[floor_geom, 2], FLOOR_RENDER_GRID_M)


class FrameRenderer:
    """Renders simulation ``sim`` of a ``mujoco.batch.Batch`` from one of the model's cameras."""

    def __init__(self, model: mujoco.MjModel, settings: RenderSettings, extra_geoms: int = 0) -> None:
        settings.validate()
        self.settings = settings
        camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, settings.camera)
        if camera_id < 0:
            names = ", ".join(model.camera(i).name for i in range(model.ncam)) or "none"
            raise UserError(f"the model has no camera {settings.camera!r}; cameras: {names}")
        if settings.width > model.vis.global_.offwidth or settings.height > model.vis.global_.offheight:
            raise UserError(
                f"frame size {settings.width}x{settings.height} exceeds the model's offscreen buffer "
                f"{model.vis.global_.offwidth}x{model.vis.global_.offheight}"
            )
        self.model = model  # our own copy: the edits below touch only what renders
        model.vis.global_.offwidth = settings.width
        model.vis.global_.offheight = settings.height
        model.vis.quality.offsamples = settings.multisamples
        coarsen_floor_grid(model)
        if settings.shadows:
            model.light_castshadow[:] = True
            model.vis.quality.shadowsize = min(int(model.vis.quality.shadowsize), SHADOW_MAP_PX)
        if settings.reflections:
            floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MATERIAL, "floor")
            if floor >= 0:
                model.mat_reflectance[floor] = FLOOR_REFLECTANCE
        self.data = mujoco.MjData(model)
        align_mujoco_gl()
        try:
            self.renderer = mujoco.Renderer(
                model, settings.height, settings.width, max_geom=model.ngeom + 64 + int(extra_geoms)
            )
        except Exception as exc:  # every GL failure (missing library, no device) gets the same actionable line
            detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise UserError(
                f"offscreen rendering failed with the {gl_backend()} OpenGL backend ({detail}); without a GPU install "
                "Debian's libosmesa6 (apt-get install libosmesa6) and use MUJOCO_GL=osmesa, or try MUJOCO_GL=egl"
            ) from None
        scene = self.renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = settings.shadows
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = settings.reflections
        self.option = mujoco.MjvOption()
        self.option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = False
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.camera.fixedcamid = camera_id

    def sync(self, physics_state: np.ndarray) -> None:
        """Take an ``mjSTATE_INTEGRATION`` state (``NavBatch.physics_state``) and compute what rendering reads.

        INTEGRATION because it carries the mocap poses: people, AGVs and debris are mocap bodies,
        and a state without them (FULLPHYSICS) draws every obstacle at its parked place under the
        floor. Positions, orientations and the cameras and lights follow from mj_kinematics,
        mj_comPos and mj_camlight (no collisions, no sensors).
        """
        mujoco.mj_setState(self.model, self.data, physics_state, mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def render(self, decorate: Callable[[mujoco.MjvScene], None] | None = None) -> np.ndarray:
        """(H, W, 3) uint8 RGB of the synced state; ``decorate`` adds geoms to the scene first."""
        self.renderer.update_scene(self.data, self.camera, self.option)
        if decorate is not None:
            decorate(self.renderer.scene)
        return self.renderer.render()

    def close(self) -> None:
        """Free the GL context now (at interpreter exit OSMesa's teardown can fail noisily)."""
        renderer = getattr(self, "renderer", None)
        if renderer is not None:
            renderer.close()
            self.renderer = None

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
