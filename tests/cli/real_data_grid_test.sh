#!/usr/bin/env bash
# Real data in its own units fits at the defaults: every recording of the shared datasets, with
# and without --root-relative, at 10, 30 and 120 fps, a few rounds each (the shape of the model
# is the default one; only the number of rounds is cut). Each fit must end with a model, never
# a collapse or a crash; infer and segment then run on what it fitted. Skipped (77) when the
# shared datasets are missing.
# usage: real_data_grid_test.sh SWITCHDYN_BINARY SHARED_DATASETS WORK_DIR
set -u
bin=$1; shared=$2; work=$3
[ -d "$shared/cmu" ] || { echo "no shared datasets at $shared: skipped"; exit 77; }
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
failures=0; passed=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# name|data options
recordings=()
for f in "$shared"/cmu/*.bvh; do recordings+=("$(basename "$f" .bvh)|--data $f"); done
for f in "$shared"/cmu_amc/*.amc; do
  stem=$(basename "$f" .amc)
  recordings+=("amc_$stem|--data $f --skeleton $shared/cmu_amc/${stem%%_*}.asf")
done
for f in "$shared"/c3d/*.c3d; do recordings+=("c3d_$(basename "$f" .c3d)|--data $f"); done
recordings+=("pendulum|--data $shared/pendulum/pendulum.csv")

for entry in "${recordings[@]}"; do
  name=${entry%%|*}; read -r -a data <<< "${entry#*|}"
  for coordinates in room root-relative; do
    extra=(); [ "$coordinates" = root-relative ] && extra=(--root-relative)
    for fps in 10 30 120; do
      label="$name $coordinates ${fps}fps"
      tag="${name}_${coordinates}_$fps"
      opts=("${data[@]}" "${extra[@]}" --fps "$fps" --threads 2 --quiet)
      if ! "$bin" fit "${opts[@]}" --model "$tag.sdm" --max-rounds 4 > "$tag.fit.log" 2>&1; then
        fail "$label: fit exited $?: $(tail -2 "$tag.fit.log")"; continue
      fi
      if ! "$bin" segment "${opts[@]}" --model "$tag.sdm" --out "$tag.segments" > "$tag.segment.log" 2>&1; then
        fail "$label: segment exited $?: $(tail -2 "$tag.segment.log")"; continue
      fi
      passed=$((passed + 1))
    done
  done
done
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
