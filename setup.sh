#!/usr/bin/env bash
# One-command setup: system library for open3d, a virtual environment in .venv, fg_drake with its dev tools.
set -euo pipefail
cd "$(dirname "$0")"
# System packages: libusb-1.0-0 (open3d needs it), chromium (the meshcat page test opens it headless).
missing=()
ldconfig -p 2>/dev/null | grep -q libusb-1.0.so.0 || missing+=(libusb-1.0-0)
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing system packages: ${missing[*]}"
  sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
  $sudo apt-get update -qq && $sudo apt-get install -y -qq "${missing[@]}"
fi
python3.11 -m venv .venv 2>/dev/null || python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
# torch==2.13.0 resolves to the CPU build on this machine's local index; install it first so nothing pulls CUDA.
python -m pip install -q torch==2.13.0
# constraints.txt: the versions docs/results.md was measured with, so that trials rerun elsewhere repeat them.
python -m pip install -q -c constraints.txt -e ".[dev]"
echo "fg_drake is installed in .venv: activate it with '. .venv/bin/activate'"
