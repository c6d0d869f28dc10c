#!/usr/bin/env bash
# docs/cli.md and docs/advanced.md must be what scripts/make_cli_docs.sh writes from this
# binary's help: regenerates
# it into WORK and fails with the difference when the committed file has drifted.
#   cli_docs_test.sh BIN WORK DOCS
set -euo pipefail

bin=$1
work=$2
docs=$3
script="$(cd "$(dirname "$0")/../.." && pwd)/scripts/make_cli_docs.sh"

mkdir -p "$work"
generated="$work/cli.md"
bash "$script" "$bin" "$generated"
advanced_docs="$(dirname "$docs")/advanced.md"
if diff -u "$docs" "$generated" > "$work/cli.diff" && diff -u "$advanced_docs" "$work/advanced.md" >> "$work/cli.diff"; then
  echo "$docs matches '$bin --help' and every 'COMMAND --help'; $advanced_docs matches 'fit --advanced help'"
  exit 0
fi
echo "FAIL: $docs is out of date; regenerate it with: scripts/make_cli_docs.sh BIN $docs" >&2
cat "$work/cli.diff" >&2
exit 1
