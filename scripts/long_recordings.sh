#!/usr/bin/env bash
# One-step prediction on long real recordings split in time (first 70% to fit, last 30% to
# predict): the case where a model meets poses and latents it never saw. For each recording, in
# world coordinates and root-relative (markers: relative to their centroid), fits S = 2, K = 8
# with seeds 0-2 and prints the median test NRMSE % of each predictor beside the baselines, and
# the combined predictor's mean weights. usage: scripts/long_recordings.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build}/tools/switchdyn
data=${SWITCHDYN_SHARED_DATASETS:-$root/../shared/datasets}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
field() {  # field KEY[.KEY...] FILE: a value of metrics.json (overall.X, sequences.NAME.X)
  python3 -c "import json, sys; v = json.load(open(sys.argv[2]))
for k in sys.argv[1].split('.'): v = v[k]
print(v)" "$1" "$2"
}
median3() { printf '%s\n' "$@" | sort -g | sed -n 2p; }
recording() {  # recording LABEL COORDINATES FILE [CONVERT_ARGS...]
  local label=$1 coords=$2 file=$3; shift 3
  local extra=(); [ "$coords" = root-relative ] && extra=(--root-relative)
  "$bin" convert --in "$data/$file" "$@" "${extra[@]}" --out "$work/all.csv" >/dev/null 2>&1
  local frames train
  frames=$(($(wc -l < "$work/all.csv") - 1)); train=$((frames * 7 / 10))
  head -n $((train + 1)) "$work/all.csv" > "$work/train.csv"
  { head -n 1 "$work/all.csv"; tail -n +$((train + 2)) "$work/all.csv"; } > "$work/test.csv"
  local corrected=() combined=() carry=() recon=() w_model=() w_persist=() w_velocity=() m
  for seed in 0 1 2; do
    "$bin" fit --data "$work/train.csv" --states 2 --latent 8 --seed "$seed" --model "$work/m.sdm" --quiet >/dev/null
    "$bin" infer --model "$work/m.sdm" --data "$work/test.csv" --out "$work/o" --seed "$seed" --quiet >/dev/null
    m=$work/o/metrics.json
    corrected+=("$(field overall.corrected_prediction_nrmse "$m")"); combined+=("$(field overall.combined_prediction_nrmse "$m")")
    carry+=("$(field overall.residual_carry_prediction_nrmse "$m")"); recon+=("$(field overall.reconstruction_nrmse "$m")")
    w_model+=("$(field sequences.test.combined_weights.corrected "$m")")
    w_persist+=("$(field sequences.test.combined_weights.persistence "$m")")
    w_velocity+=("$(field sequences.test.combined_weights.constant_velocity "$m")")
  done
  printf '| %s | %s | %d / %d | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f / %.2f / %.2f |\n' "$label" "$coords" \
    "$train" "$((frames - train))" "$(median3 "${corrected[@]}")" "$(median3 "${combined[@]}")" "$(median3 "${carry[@]}")" \
    "$(field overall.persistence_nrmse "$m")" "$(field overall.constant_velocity_nrmse "$m")" "$(median3 "${recon[@]}")" \
    "$(median3 "${w_model[@]}")" "$(median3 "${w_persist[@]}")" "$(median3 "${w_velocity[@]}")"
}
echo "| recording | coordinates | frames fit / predicted | corrected (default) | combined | residual-carry | persistence | constant velocity | reconstruction | combined's weights: model / persistence / velocity |"
echo "|---|---|---|---:|---:|---:|---:|---:|---:|---|"
for coords in world root-relative; do
  recording "CMU 85_02 (c3d, 41 markers)" $coords c3d/85_02.c3d
  recording "CMU 135_02 (c3d, 41 markers)" $coords c3d/135_02.c3d
  recording "HDM05 bd_05-01_01 (c3d, 44 markers)" $coords c3d/HDM_bd_05-01_01_120.c3d
  recording "CMU 49_18 (AMC)" $coords cmu_amc/49_18.amc --skeleton "$data/cmu_amc/49.asf"
  recording "CMU 49_19 (AMC)" $coords cmu_amc/49_19.amc --skeleton "$data/cmu_amc/49.asf"
done
