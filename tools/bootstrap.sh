#!/usr/bin/env bash
# Make .venv hold the pinned stack, idempotently; install the Debian packages rendering and its tests
# need (libosmesa6; xvfb, xdotool and GLFW's X libraries for the viewer test) if they are missing.
# Called by `make test` and `make demo`. A stamp named after the hash of pyproject.toml and
# requirements.lock skips the install when nothing changed.
set -euo pipefail
cd "$(dirname "$0")/.."

VENV=.venv
PYTHON=${PYTHON:-python3}

if ! "$PYTHON" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else 1)' 2>/dev/null; then
  echo "error: warehouse-mj needs Python >= 3.11 (set PYTHON=/path/to/python3.11)" >&2
  exit 1
fi

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
can_apt() { [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; }

# Offscreen rendering (MUJOCO_GL=osmesa) needs Mesa's OSMesa library.
# The viewer test (tests/cli/test_view.py) runs `warehouse-mj view` on a virtual X display:
# xvfb is the X server (it brings libgl1 and Mesa's GLX with llvmpipe), xdotool finds the window
# and presses Space, and libxrandr2, libxinerama1, libxcursor1 and libxi6 are the X libraries
# GLFW (the window behind dm_control's viewer) loads at run time.
VIEWER_TEST_PACKAGES="xvfb xdotool libxrandr2 libxinerama1 libxcursor1 libxi6"
missing=""
for package in libosmesa6 $VIEWER_TEST_PACKAGES; do
  installed "$package" || missing="$missing $package"
done
if [ -n "$missing" ]; then
  if can_apt; then
    echo "installing Debian packages:$missing (offscreen rendering, the viewer test)"
    apt-get update -qq
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $missing >/dev/null
  elif ! installed libosmesa6; then
    echo "error: offscreen rendering needs Debian's libosmesa6; install it with: sudo apt-get install -y libosmesa6" >&2
    exit 1
  else
    echo "note: the viewer test is skipped without Debian's$missing; install them with: sudo apt-get install -y$missing" >&2
  fi
fi

stamp="$VENV/.bootstrap-$(cat pyproject.toml requirements.lock | sha256sum | cut -c1-16)"
if [ -f "$stamp" ] && [ -x "$VENV/bin/warehouse-mj" ]; then
  exit 0
fi

[ -x "$VENV/bin/python" ] || "$PYTHON" -m venv "$VENV"
# torch first and alone, with the exact pin from pyproject.toml: it takes the CPU wheel on disk.
torch_pin=$(grep -o '"torch==[^"]*"' pyproject.toml | tr -d '"')
"$VENV/bin/pip" install -q --disable-pip-version-check "$torch_pin"
"$VENV/bin/pip" install -q --disable-pip-version-check -c requirements.lock -e '.[dev]'
rm -f "$VENV"/.bootstrap-*
touch "$stamp"
echo "environment ready: $VENV"
