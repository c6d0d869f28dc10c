#!/usr/bin/env bash
# The latent size default measured: K = 2 (the default before) against K from the data (fit
# without --latent), on three real recordings split in time (first 70% fitted, the rest predicted
# under the filtered protocol), seeds 0-2. Prints one line per fit: K, fit seconds, and the test
# one-step NRMSE % beside persistence and constant velocity.
# usage: scripts/latent_default.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build}/tools/switchdyn
data=${SWITCHDYN_SHARED_DATASETS:-$root/../shared/datasets}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cd "$work"
split() {  # split NAME FILE [CONVERT_ARGS...]: NAME_train.csv (first 70%), NAME_test.csv (the rest)
  local name=$1 file=$2; shift 2
  "$bin" convert --in "$data/$file" "$@" --out "$name.csv" --quiet >/dev/null
  local frames train
  frames=$(($(wc -l < "$name.csv") - 1)); train=$((frames * 7 / 10))
  head -n $((train + 1)) "$name.csv" > "${name}_train.csv"
  { head -n 1 "$name.csv"; tail -n +$((train + 2)) "$name.csv"; } > "${name}_test.csv"
}
split markers_135_02 c3d/135_02.c3d
split golf_64_29 cmu/64_29.bvh --root-relative
split walk_35_01 cmu/35_01.bvh --root-relative
for name in markers_135_02 golf_64_29 walk_35_01; do
  states=4; [ "$name" = walk_35_01 ] && states=2
  for latent in 2 data; do
    for seed in 0 1 2; do
      shape=(); [ "$latent" = 2 ] && shape=(--latent 2)
      start=$(date +%s%N)
      "$bin" fit --data "${name}_train.csv" --fps 30 --states "$states" "${shape[@]}" --seed "$seed" --model m.sdm --quiet > fit.log
      ms=$((($(date +%s%N) - start) / 1000000)); seconds=$((ms / 1000)).$(printf %03d $((ms % 1000)))
      "$bin" infer --model m.sdm --data "${name}_test.csv" --fps 30 --out o --protocol filtered --quiet > /dev/null
      scores=$(python3 -c "import json; d = json.load(open('o/metrics.json'))['overall']; print('%.3f %.3f %.3f' % (d['prediction_nrmse'], d['persistence_nrmse'], d['constant_velocity_nrmse']))")
      echo "$name S=$states latent=$latent seed=$seed $(grep -o 'K=[0-9]*' fit.log | tail -1) fit_s=$seconds NRMSE(model persistence velocity)=$scores"
    done
  done
done
