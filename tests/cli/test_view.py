"""``warehouse-mj view``: bad input gets one line, and the viewer really opens, runs and closes under Xvfb.

The display test starts a virtual X server (Debian's xvfb), runs the command there with
MUJOCO_GL=glfw (Mesa's llvmpipe draws through GLX) and with the offscreen default, which the
command must replace by glfw, finds the window and presses Space with
xdotool, screenshots the screen through Pillow's X11 grab, and closes the window the way a
window manager's close button does (a WM_DELETE_WINDOW message). tools/bootstrap.sh installs the
packages; the test is skipped only where they cannot be installed (not root, or no apt).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageGrab

from warehouse_mj.cli.view import NO_DISPLAY, RESTARTED_MARK

COMMAND = [sys.executable, "-m", "warehouse_mj.cli", "view"]
WINDOW_TITLE = "warehouse-mj view"
X_TOOLS = ("Xvfb", "xdotool")


def _run_view(*args: str, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run([*COMMAND, *args], env=env, capture_output=True, text=True, timeout=120)


def _one_line_error(result: subprocess.CompletedProcess, *fragments: str) -> None:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warehouse-mj view: error: "), result.stderr
    for fragment in fragments:
        assert fragment in lines[0]


def _headless_env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}


def test_no_display_is_one_line_and_exit_2():
    _one_line_error(_run_view("--policy", "dwa", env=_headless_env()), NO_DISPLAY)


def test_a_display_that_does_not_open_is_one_line():
    env = {**_headless_env(), "DISPLAY": ":4077"}  # no server there
    _one_line_error(_run_view("--policy", "dwa", env=env), "cannot open a window on the display")


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (("--policy", "nope"), "none of 'dwa', 'dwa_worst_case', 'tracked_dwa'"),
        (("--policy", "missing.onnx"), "no policy file"),
        (("--policy", "dwa", "--density", "thick"), "--density"),
        (("--policy", "dwa", "--episode", "-1"), "--episode"),
        (("--policy", "dwa", "--layout", "huge"), "--layout"),
        (("--policy", "dwa", "--randomization", "no_such_preset"), "no_such_preset"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(x_display, args, fragment):
    _one_line_error(_run_view(*args, env={**os.environ, "DISPLAY": x_display}), fragment)


# --- the virtual display --------------------------------------------------------------------------------------


def _x_tools_or_skip() -> None:
    missing = [tool for tool in X_TOOLS if shutil.which(tool) is None]
    if not missing:
        return
    packages = "xvfb xdotool"
    if os.geteuid() == 0 and shutil.which("apt-get"):  # CI: bootstrap could have installed them
        pytest.fail(f"{', '.join(missing)} missing: run tools/bootstrap.sh (it installs Debian's {packages})")
    pytest.skip(f"needs Debian's {packages} (sudo apt-get install -y {packages}); {', '.join(missing)} not found")


@pytest.fixture(scope="module")
def x_display():
    """A fresh Xvfb server on a free display number (``-displayfd``); its name, e.g. ":3"."""
    _x_tools_or_skip()
    read_fd, write_fd = os.pipe()
    server = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
        pass_fds=(write_fd,),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    os.close(write_fd)
    try:
        with os.fdopen(read_fd) as announced:
            number = announced.readline().strip()
        if not number:
            pytest.fail(f"Xvfb did not start: {server.stderr.read().decode(errors='replace')[-500:]}")
        yield f":{number}"
    finally:
        server.terminate()
        server.wait(timeout=10)


def _xdotool(display: str, *args: str) -> str:
    result = subprocess.run(
        ["xdotool", *args], env={**os.environ, "DISPLAY": display}, capture_output=True, text=True, timeout=10
    )
    return result.stdout.strip() if result.returncode == 0 else ""


def _wait_for_window(display: str, viewer: subprocess.Popen, deadline: float) -> int:
    while time.monotonic() < deadline:
        assert viewer.poll() is None, f"view exited early: {viewer.communicate()[1][-2000:]}"
        found = _xdotool(display, "search", "--name", WINDOW_TITLE).split()
        if found:
            return int(found[0])
        time.sleep(0.25)
    pytest.fail("the viewer's window did not appear")


def _window_shot(display: str, window: int) -> Image.Image:
    """The window's pixels, from a grab of the whole screen (no window manager: no decorations)."""
    geometry = dict(
        line.split("=", 1) for line in _xdotool(display, "getwindowgeometry", "--shell", str(window)).splitlines()
    )
    x, y, width, height = (int(geometry[key]) for key in ("X", "Y", "WIDTH", "HEIGHT"))
    return ImageGrab.grab(xdisplay=display).crop((x, y, x + width, y + height))


def _distinct_colours(image: Image.Image) -> int:
    pixels = np.asarray(image.convert("RGB")).reshape(-1, 3)
    return len(np.unique(pixels, axis=0))


def _wait_for_scene(display: str, window: int, deadline: float) -> Image.Image:
    """The window once it shows the scene: many colours, not one flat clear colour."""
    while time.monotonic() < deadline:
        shot = _window_shot(display, window)
        if _distinct_colours(shot) >= 100:
            return shot
        time.sleep(0.5)
    pytest.fail("the viewer's window stayed blank")


def _close_window(display: str, window: int) -> None:
    """Send WM_DELETE_WINDOW to ``window``, as a window manager's close button does (GLFW then closes)."""
    xlib = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XInternAtom.restype = ctypes.c_ulong
    xlib.XInternAtom.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int]
    xlib.XSendEvent.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_long, ctypes.c_void_p]
    xlib.XFlush.argtypes = [ctypes.c_void_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]

    class ClientMessage(ctypes.Structure):  # XClientMessageEvent
        _fields_ = [
            ("type", ctypes.c_int),
            ("serial", ctypes.c_ulong),
            ("send_event", ctypes.c_int),
            ("display", ctypes.c_void_p),
            ("window", ctypes.c_ulong),
            ("message_type", ctypes.c_ulong),
            ("format", ctypes.c_int),
            ("data", ctypes.c_long * 5),
        ]

    class Event(ctypes.Union):  # XEvent: 24 longs
        _fields_ = [("xclient", ClientMessage), ("pad", ctypes.c_long * 24)]

    connection = xlib.XOpenDisplay(display.encode())
    assert connection, f"cannot open {display}"
    try:
        event = Event()
        event.xclient.type = 33  # ClientMessage
        event.xclient.window = window
        event.xclient.message_type = xlib.XInternAtom(connection, b"WM_PROTOCOLS", 0)
        event.xclient.format = 32
        event.xclient.data[0] = xlib.XInternAtom(connection, b"WM_DELETE_WINDOW", 0)
        xlib.XSendEvent(connection, window, 0, 0, ctypes.byref(event))
        xlib.XFlush(connection)
    finally:
        xlib.XCloseDisplay(connection)


def _centre(image: Image.Image) -> np.ndarray:
    """The middle of the window, where the robot starts (the status panel sits bottom left)."""
    width, height = image.size
    return np.asarray(image.convert("RGB").crop((width // 4, height // 4, 3 * width // 4, 3 * height // 4)))


def _environ_of(pid: int) -> dict[str, str]:
    entries = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    return dict(entry.decode(errors="replace").split("=", 1) for entry in entries if b"=" in entry)


@pytest.mark.parametrize(
    "mujoco_gl",
    [
        "glfw",  # what the viewer draws with, set by the caller
        "osmesa",  # the offscreen default (MUJOCO_GL unset, no NVIDIA GPU): the command switches to glfw
    ],
)
def test_view_opens_runs_the_episode_and_closes(x_display, tmp_path: Path, mujoco_gl: str):
    started = time.monotonic()
    env = {**os.environ, "DISPLAY": x_display, "MUJOCO_GL": mujoco_gl}
    viewer = subprocess.Popen(
        [*COMMAND, "--policy", "dwa", "--density", "low", "--episode", "0"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        window = _wait_for_window(x_display, viewer, started + 40)
        viewer_environ = _environ_of(viewer.pid)
        # The command line imports no MuJoCo before the command, so view sets MUJOCO_GL=glfw in its own
        # process; it starts itself again (RESTARTED_MARK) only where OpenGL was already bound offscreen.
        if RESTARTED_MARK in viewer_environ:
            assert viewer_environ["MUJOCO_GL"] == "glfw"
        paused = _wait_for_scene(x_display, window, started + 45)
        paused.save(tmp_path / "paused.png")
        # Space runs the episode (the viewer opens paused); keys go to the window under the pointer.
        # A key sent while the window is still taking focus can be lost (seen once in CI on a loaded
        # machine): press again only while the picture has not changed, since Space toggles.
        _xdotool(x_display, "mousemove", "--window", str(window), "100", "100")
        for _ in range(3):
            _xdotool(x_display, "key", "space")
            time.sleep(4.0)
            running = _window_shot(x_display, window)
            moved = np.any(_centre(paused) != _centre(running), axis=-1).mean()
            if moved > 0.001:
                break
        running.save(tmp_path / "running.png")
        assert _distinct_colours(running) >= 100
        assert moved > 0.001, "the picture did not change after Space, three times: the episode did not advance"
        _close_window(x_display, window)
        out, err = viewer.communicate(timeout=20)
    finally:
        if viewer.poll() is None:
            viewer.kill()
            viewer.communicate()
    assert viewer.returncode == 0, err
    assert "Traceback" not in err, err
    assert "viewing episode 0 of seed 0 at low density, policy dwa" in out
    assert time.monotonic() - started < 75
