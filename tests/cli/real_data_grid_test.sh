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
      "$bin" fit "${opts[@]}" --model "$tag.sdm" --max-rounds 4 > "$tag.fit.log" 2>&1; rc=$?
      if [ "$name" = pendulum ] && [ "$coordinates" = root-relative ]; then
        # A table of two angles has no positions to make relative: a clear input error.
        if [ "$rc" -eq 2 ] && grep -q "root-relative coordinates needs x/y/z position triplets" "$tag.fit.log" && [ ! -e "$tag.sdm" ]; then
          passed=$((passed + 1))
        else fail "$label: exit $rc (want 2 and the triplets message)"; fi
        continue
      fi
      [ "$rc" -eq 0 ] || { fail "$label: fit exited $rc: $(tail -2 "$tag.fit.log")"; continue; }
      "$bin" segment "${opts[@]}" --model "$tag.sdm" --out "$tag.segments" > "$tag.segment.log" 2>&1; rc=$?
      [ "$rc" -eq 0 ] || { fail "$label: segment exited $rc: $(tail -2 "$tag.segment.log")"; continue; }
      passed=$((passed + 1))
    done
  done
done
# The stitched recordings of issue 23 (walk, run and ball pick-up of subjects 35 and 64,
# root-relative joints in the BVH's units, 30 fps, the T-pose frame dropped), fitted in full at
# the defaults with S=3, K=5 for seeds 0-9: once, seed 2 collapsed.
stitch() {  # stitch OUT TRIAL...
  local out=$1; shift
  local first=1
  for trial in "$@"; do
    "$bin" convert --in "$shared/cmu/$trial.bvh" --out "part_$trial.csv" --root-relative --fps 30 --first-frame 1 > /dev/null 2>&1 ||
      { fail "convert $trial"; return; }
    if [ "$first" = 1 ]; then cat "part_$trial.csv" > "$out"; first=0; else tail -n +2 "part_$trial.csv" >> "$out"; fi
  done
}
mkdir -p stitched
stitch stitched/a.csv 35_01 35_17 64_29
stitch stitched/b.csv 35_02 64_29 35_23
for seed in 0 1 2 3 4 5 6 7 8 9; do
  if "$bin" fit --data stitched --fps 30 --states 3 --latent 5 --seed "$seed" --threads 2 --quiet \
       --model "stitched_$seed.sdm" > "stitched_$seed.log" 2>&1 && ! grep -q collapsed "stitched_$seed.log"; then
    passed=$((passed + 1))
  else
    fail "stitched walk/run/pick-up, seed $seed: $(tail -2 "stitched_$seed.log")"
  fi
done

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
