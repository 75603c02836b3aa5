"""OpenGL set-up for the viewer's window: GLFW instead of the offscreen default, and the display check."""

from __future__ import annotations

import os
import subprocess
import sys

from warehouse_mj.render.gl import display_available, prepare_window_gl

_GL_VARIABLES = ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")


def test_display_available_reads_x11_and_wayland():
    assert not display_available({})
    assert not display_available({"DISPLAY": ""})
    assert display_available({"DISPLAY": ":0"})
    assert display_available({"WAYLAND_DISPLAY": "wayland-0"})


def test_prepare_window_gl_switches_to_glfw_and_drops_offscreen_pyopengl():
    env = {"MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"}
    prepare_window_gl(env)
    assert env == {"MUJOCO_GL": "glfw"}
    env = {"MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "EGL"}
    prepare_window_gl(env)
    assert env == {"MUJOCO_GL": "glfw"}
    env = {"PYOPENGL_PLATFORM": "glx"}  # a window system's platform stays
    prepare_window_gl(env)
    assert env == {"MUJOCO_GL": "glfw", "PYOPENGL_PLATFORM": "glx"}


def _in_fresh_python(code: str, **environ: str) -> str:
    inherited = {k: v for k, v in os.environ.items() if k not in _GL_VARIABLES}
    env = {**inherited, **environ}
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return result.stdout.strip()


def test_opengl_bound_offscreen_once_mujoco_loaded_osmesa():
    check = "from warehouse_mj.render.gl import opengl_bound_offscreen as bound; "
    assert _in_fresh_python(check + "print(bound())", MUJOCO_GL="osmesa") == "False"  # nothing loaded yet
    assert _in_fresh_python(check + "import mujoco; print(bound())", MUJOCO_GL="osmesa") == "True"
    assert _in_fresh_python(check + "import mujoco; print(bound())", MUJOCO_GL="glfw") == "False"


def test_window_display_error_names_the_display_that_does_not_open():
    code = "from warehouse_mj.render.gl import window_display_error; print(window_display_error())"
    reason = _in_fresh_python(code, DISPLAY=":4077")  # no server there
    assert ":4077" in reason and "\n" not in reason
