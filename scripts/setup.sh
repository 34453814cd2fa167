#!/usr/bin/env bash
# One-time setup on a fresh machine: system libraries for offscreen rendering, Python 3.12.1 venv, the package.
# Idempotent: a second run only checks that everything is there.
set -euo pipefail
cd "$(dirname "$0")/.."
# EGL/OSMesa: MuJoCo offscreen rendering. FFmpeg libraries: torchcodec, which LeRobot imports for datasets.
if ! ldconfig -p | grep -q libEGL.so.1 || ! ldconfig -p | grep -q libOSMesa || ! ldconfig -p | grep -q libavutil; then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libgl1 libosmesa6 ffmpeg >/dev/null
  else
    echo "warning: libEGL/libOSMesa/FFmpeg missing and not root: install libegl1 libgl1 libosmesa6 ffmpeg" >&2
  fi
fi
PY_VERSION=$(cat .python-version)
if [ ! -x .venv/bin/python ]; then
  if command -v pyenv >/dev/null 2>&1; then
    pyenv install -s "$PY_VERSION"
    PY="$(pyenv root)/versions/$PY_VERSION/bin/python"
  else
    PY=python3.12
  fi
  "$PY" -m venv .venv
fi
stamp=.venv/.impclone-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q -e ".[test]"
  touch "$stamp"
fi
