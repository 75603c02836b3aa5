#!/usr/bin/env bash
# Make .venv hold the pinned stack, idempotently; install Debian's libosmesa6 if it is missing.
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

# Offscreen rendering (MUJOCO_GL=osmesa) needs Mesa's OSMesa library.
if ! dpkg-query -W -f='${Status}' libosmesa6 2>/dev/null | grep -q "install ok installed"; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "installing Debian package libosmesa6 (offscreen rendering)"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libosmesa6 >/dev/null
  else
    echo "error: offscreen rendering needs Debian's libosmesa6; install it with: sudo apt-get install -y libosmesa6" >&2
    exit 1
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
