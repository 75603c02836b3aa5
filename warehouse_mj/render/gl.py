"""Which OpenGL backend MuJoCo renders with: EGL where an NVIDIA GPU is present, OSMesa otherwise.

MuJoCo's Python bindings read ``MUJOCO_GL`` once, when ``mujoco`` is first imported, and with
nothing set they try GLFW, which needs a display and fails on a headless server. So
``warehouse_mj/__init__.py`` calls ``configure_gl`` before any module imports mujoco. A value the
user set is never changed (``MUJOCO_GL=egl`` also works on CPU through Mesa's llvmpipe, and
``glfw`` on a desktop). Only the standard library is imported at module level: this runs on every
import of the package, including ``warehouse-mj --help``; the functions that inspect MuJoCo's
GL context import mujoco when called, just before rendering.
"""

from __future__ import annotations

import os
import platform
from collections.abc import MutableMapping
from pathlib import Path

# Where the NVIDIA kernel driver shows itself: EGL renders on that GPU (the fast path).
_NVIDIA_MARKERS = ("/proc/driver/nvidia/version", "/dev/nvidia0", "/dev/nvidiactl")


def nvidia_gpu_present() -> bool:
    """True when the NVIDIA driver is loaded (its /proc entry or device nodes exist)."""
    return any(Path(marker).exists() for marker in _NVIDIA_MARKERS)


def default_gl_backend() -> str | None:
    """``egl`` with an NVIDIA GPU, else ``osmesa`` (software, needs libosmesa6); None off Linux.

    On macOS and Windows MuJoCo's own default (CGL, WGL/GLFW) renders offscreen without a display.
    """
    if platform.system() != "Linux":
        return None
    return "egl" if nvidia_gpu_present() else "osmesa"


def configure_gl(environ: MutableMapping[str, str] | None = None) -> str | None:
    """Set MUJOCO_GL to the default backend unless it is set already; returns the value in effect."""
    env = os.environ if environ is None else environ
    current = env.get("MUJOCO_GL", "").strip()
    if current:
        return current
    backend = default_gl_backend()
    if backend is not None:
        env["MUJOCO_GL"] = backend
    return backend


def _display_available(environ: MutableMapping[str, str]) -> bool:
    return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))


def align_mujoco_gl(environ: MutableMapping[str, str] | None = None) -> str:
    """Make MuJoCo's offscreen context follow MUJOCO_GL even when mujoco was imported first.

    A script (or pytest's conftest) that imports mujoco before warehouse_mj leaves MuJoCo on its
    GLFW default, which fails without a display, although ``configure_gl`` has since asked for
    OSMesa or EGL. In exactly that case (MUJOCO_GL unset at mujoco's import, OSMesa or EGL asked
    for now, no display) the context class MuJoCo's Renderer uses is switched to the requested
    backend's: what MuJoCo itself would have picked had the variable been set in time. Any
    backend chosen explicitly at import is left alone. Returns the backend in use (see
    ``active_gl_backend``). Imports mujoco: call it only when about to render.
    """
    env = os.environ if environ is None else environ
    wanted = env.get("MUJOCO_GL", "").strip().lower()
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:  # another MuJoCo layout: nothing to align
        return active_gl_backend()
    chosen_at_import = str(getattr(gl_context, "_MUJOCO_GL", "")).strip().lower()
    if chosen_at_import or wanted not in ("osmesa", "egl") or _display_available(env):
        return active_gl_backend()
    import importlib

    try:
        module = importlib.import_module(f"mujoco.{wanted}")
    except ImportError:  # missing library or a conflicting PYOPENGL_PLATFORM: the render reports it
        return active_gl_backend()
    gl_context.GLContext = module.GLContext
    return active_gl_backend()


def active_gl_backend() -> str:
    """The OpenGL backend MuJoCo's Renderer will use: osmesa, egl, glfw, cgl, ... (for messages)."""
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:
        return os.environ.get("MUJOCO_GL", "") or "default"
    cls = getattr(gl_context, "GLContext", None)
    module = getattr(cls, "__module__", "") or ""
    name = module.rsplit(".", 1)[-1] if module.startswith("mujoco.") else ""
    return name or os.environ.get("MUJOCO_GL", "") or "default"
