#!/usr/bin/env bash
# One-command setup: system library for open3d, a virtual environment in .venv, fg_drake with its dev tools.
set -euo pipefail
cd "$(dirname "$0")"
if ! ldconfig -p 2>/dev/null | grep -q libusb-1.0.so.0; then
  echo "installing the system library libusb-1.0-0 (needed by open3d)"
  if [ "$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq libusb-1.0-0; else sudo apt-get update -qq && sudo apt-get install -y -qq libusb-1.0-0; fi
fi
python3.11 -m venv .venv 2>/dev/null || python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
# torch==2.13.0 resolves to the CPU build on this machine's local index; install it first so nothing pulls CUDA.
python -m pip install -q torch==2.13.0
python -m pip install -q -e ".[dev]"
echo "fg_drake is installed in .venv: activate it with '. .venv/bin/activate'"
