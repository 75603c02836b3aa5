"""Which OpenGL backend MuJoCo renders with: EGL where an NVIDIA GPU is present, OSMesa otherwise.

MuJoCo's Python bindings read ``MUJOCO_GL`` once, when ``mujoco`` is first imported, and with
nothing set they try GLFW, which needs a display and fails on a headless server. So
``warehouse_mj/__init__.py`` calls ``configure_gl`` before any module imports mujoco. A value the
user set is never changed (``MUJOCO_GL=egl`` also works on CPU through Mesa's llvmpipe, and
``glfw`` on a desktop). Only the standard library is imported at module level: this runs on every
import of the package, including ``warehouse-mj --help``; the functions that inspect MuJoCo's
GL context import mujoco when called, just before rendering.

The interactive viewer (``warehouse-mj view``) is the exception to offscreen rendering: dm_control
draws it into a GLFW window, so ``prepare_window_gl`` switches MUJOCO_GL to ``glfw`` for that
command alone and ``window_display_error`` checks that the display opens before anything loads.
A process whose PyOpenGL was already loaded for offscreen rendering (``opengl_bound_offscreen``)
cannot open the window; the command then starts itself again with MUJOCO_GL=glfw.
"""

from __future__ import annotations

import os
import platform
import sys
import warnings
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


WINDOW_GL_BACKEND = "glfw"  # dm_control's viewer draws only through GLFW
_OFFSCREEN_PYOPENGL_PLATFORMS = ("osmesa", "egl")


def _display_available(environ: MutableMapping[str, str]) -> bool:
    return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"))


def display_available(environ: MutableMapping[str, str] | None = None) -> bool:
    """True when DISPLAY (X11) or WAYLAND_DISPLAY names a display (whether it opens is another matter)."""
    return _display_available(os.environ if environ is None else environ)


def prepare_window_gl(environ: MutableMapping[str, str] | None = None) -> None:
    """Set up OpenGL for an on-screen window: MUJOCO_GL=glfw, no offscreen PYOPENGL_PLATFORM.

    dm_control reads MUJOCO_GL when it is first imported and refuses to open its viewer with any
    backend but GLFW, so this must run before dm_control is imported; it overrides the offscreen
    default ``configure_gl`` chose. A PYOPENGL_PLATFORM of ``osmesa`` or ``egl`` (the Makefile
    exports ``osmesa`` for the tests) is dropped so that PyOpenGL, if not imported yet, takes the
    window system's platform.
    """
    env = os.environ if environ is None else environ
    env["MUJOCO_GL"] = WINDOW_GL_BACKEND
    if env.get("PYOPENGL_PLATFORM", "").strip().lower() in _OFFSCREEN_PYOPENGL_PLATFORMS:
        del env["PYOPENGL_PLATFORM"]


def opengl_bound_offscreen() -> bool:
    """True when PyOpenGL is already loaded for an offscreen platform (OSMesa or EGL).

    PyOpenGL picks its platform once per process, when first imported, and importing mujoco with
    MUJOCO_GL=osmesa or egl imports it for that platform. A GLFW window is then drawn through the
    wrong platform: with EGL the viewer crashes (with OSMesa it happens to work where Mesa draws
    both), so a process in that state must start afresh.
    """
    opengl_platform = sys.modules.get("OpenGL.platform")
    name = type(getattr(opengl_platform, "PLATFORM", None)).__name__.lower()
    return "osmesa" in name or "egl" in name


def window_display_error() -> str | None:
    """None when GLFW can open the display; otherwise GLFW's reason, in one line.

    Imports the glfw package (a dependency of dm_control) and initialises it, as dm_control would.
    """
    try:
        import glfw
    except (ImportError, OSError) as exc:  # the package, or the GLFW library it loads
        return f"GLFW cannot be loaded ({exc})"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glfw.GLFWError)  # glfw warns as well as failing: the reason comes below
        if glfw.init():
            return None
    _, description = glfw.get_error()
    reason = description.decode(errors="replace") if isinstance(description, bytes) else str(description or "")
    return " ".join(reason.split()) or "glfw.init() failed"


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
