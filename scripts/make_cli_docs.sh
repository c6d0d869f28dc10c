#!/usr/bin/env bash
# Writes the command-line reference, docs/cli.md, from what the binary prints:
# `switchdyn --help`, then `switchdyn COMMAND --help` for every command that the overview lists.
#   scripts/make_cli_docs.sh BIN OUT      e.g. scripts/make_cli_docs.sh build/tools/switchdyn docs/cli.md
# Fails (and writes nothing) when a command's --help exits non-zero, prints nothing, or prints
# the overview instead of its own usage.
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 BIN OUT" >&2
  exit 2
fi
bin=$1
out=$2

overview=$("$bin" --help)
# The commands, in the overview's order: every line "  switchdyn COMMAND ...", each name once.
mapfile -t commands < <(printf '%s\n' "$overview" | sed -n 's/^  switchdyn \([a-z][a-z-]*\).*/\1/p' | awk '!seen[$0]++')
if [ ${#commands[@]} -eq 0 ]; then
  echo "$0: no command found in '$bin --help'" >&2
  exit 1
fi

tmp=$(mktemp "${out}.XXXXXX")
trap 'rm -f "$tmp"' EXIT
{
  echo "# Command-line reference"
  echo
  echo "Generated from the binary's own help by \`scripts/make_cli_docs.sh build/tools/switchdyn docs/cli.md\`:"
  echo "\`switchdyn --help\` first, then \`switchdyn COMMAND --help\` for each of the ${#commands[@]} commands it lists,"
  echo "each with its options (and their defaults where the help gives them). Do not edit it by hand: the CTest"
  echo "test \`cli_docs\` regenerates it and fails with the difference when this file no longer matches"
  echo "the binary."
  echo
  echo "## switchdyn --help"
  echo
  echo '```text'
  printf '%s\n' "$overview"
  echo '```'
  for command in "${commands[@]}"; do
    if ! usage=$("$bin" "$command" --help); then
      echo "$0: '$bin $command --help' failed" >&2
      exit 1
    fi
    if [ -z "$usage" ] || [ "$usage" = "$overview" ]; then
      echo "$0: '$bin $command --help' does not print the usage of $command alone" >&2
      exit 1
    fi
    echo
    echo "## switchdyn $command"
    echo
    echo '```text'
    printf '%s\n' "$usage"
    echo '```'
  done
} > "$tmp"
mv "$tmp" "$out"
trap - EXIT
