#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install dependencies, build, and run the built-in
# pendulum example (no downloads): fit its first half, predict its second half.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install_deps.sh"
bash "$root/scripts/build.sh"
"$root/build/tools/switchdyn" demo --out "$root/demo_out" "$@"
