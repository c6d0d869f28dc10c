#!/usr/bin/env bash
# Installs switchdyn's build and test dependencies from Debian's packages (run as root on
# Debian 12). Skips apt entirely when everything is already there.
set -euo pipefail
packages=(
  build-essential cmake
  libceres-dev libeigen3-dev libgoogle-glog-dev libgflags-dev libgtest-dev libbenchmark-dev
  nlohmann-json3-dev            # the JSON files the commands write
  clang-14 libclang-rt-14-dev   # libFuzzer targets of the readers
  pkg-config libcairo2-dev zlib1g-dev   # figures of `switchdyn plot` (PNG/SVG) and their tests
  chromium chromium-driver      # the viewer's browser test (headless)
  python3 python3-dev pybind11-dev python3-numpy python3-pytest   # the Python module and its tests
  python3-matplotlib            # docs/python.md's plotting example
  libopenmpi-dev openmpi-bin    # `mpirun -np N switchdyn fit` (optional to the build, tested here)
  libhdf5-dev                   # SLEAP and DeepLabCut .h5 files (optional to the build, tested here)
  python3-h5py python3-pandas python3-tables   # the tracker tests' .h5 files, written as SLEAP and DeepLabCut do
)
# Node for the browser test (playwright-core is installed by tests/viz/install_node_deps.sh into
# the build folder). A Node that came with npm from elsewhere is kept as it is.
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
