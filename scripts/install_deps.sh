#!/usr/bin/env bash
# Installs switchdyn's build and test dependencies from Debian's packages (run as root on
# Debian 12). Skips apt entirely when everything is already there.
set -euo pipefail
packages=(
  build-essential cmake
  libceres-dev libeigen3-dev libgoogle-glog-dev libgflags-dev libgtest-dev libbenchmark-dev
  clang-14 libclang-rt-14-dev   # libFuzzer targets of the readers
)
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
