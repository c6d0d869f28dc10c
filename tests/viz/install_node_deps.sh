#!/usr/bin/env bash
# Installs what the browser test needs: Debian's chromium (as root, when missing) and the npm
# package playwright-core into DIR/node_modules (local, never global). Exit 77 when neither a
# browser nor a way to install one is there.
# usage: install_node_deps.sh DIR
set -euo pipefail
dir=$1
version=1.66.0
if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq --no-install-recommends chromium >/dev/null
  else
    echo "no chromium and no root to install it (apt-get install chromium)"; exit 77
  fi
fi
if ! command -v npm >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
  else
    echo "no npm to install playwright-core with"; exit 77
  fi
fi
if [ ! -f "$dir/node_modules/playwright-core/package.json" ] ||
   ! grep -q "\"version\": \"$version\"" "$dir/node_modules/playwright-core/package.json"; then
  mkdir -p "$dir"
  [ -f "$dir/package.json" ] || echo '{"name": "switchdyn-viz-test", "private": true}' > "$dir/package.json"
  # playwright-core ships no browser and downloads none: it drives Debian's chromium.
  (cd "$dir" && npm install --no-audit --no-fund --loglevel=error "playwright-core@$version" >/dev/null)
fi
