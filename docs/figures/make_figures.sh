#!/usr/bin/env bash
# Remakes the pictures of docs/visualisation.md: for the pendulum and for a CMU walking trial,
# fit (with --history), infer, generate one path per state, then ONE `switchdyn plot all`
# command writes every figure and the viewer page. The viewer's screenshot needs chromium.
# usage: docs/figures/make_figures.sh [SWITCHDYN_BINARY] [WORK_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${1:-$root/build/tools/switchdyn}
work=${2:-$(mktemp -d)}
shared=$root/../shared/datasets
out=$root/docs/figures
mkdir -p "$work"

# --- Pendulum (the paper's Fig. 2 / Fig. 9 setting: S=2, K=2, lags {1,2}) ---
"$bin" fit --data "$shared/pendulum/train.csv" --model "$work/pendulum.sdm" --history "$work/pendulum_history.csv" --seed 0
"$bin" infer --model "$work/pendulum.sdm" --data "$shared/pendulum/test.csv" --out "$work/pendulum_infer"
for s in 0 1; do
  "$bin" generate --model "$work/pendulum.sdm" --data "$shared/pendulum/test.csv" --state $s --steps 60 --out "$work/pendulum_state$s.csv"
done
"$bin" plot all --model "$work/pendulum.sdm" --infer "$work/pendulum_infer" --data "$shared/pendulum/test.csv" \
  --history "$work/pendulum_history.csv" --generated "$work/pendulum_state0.csv" "$work/pendulum_state1.csv" \
  --out "$work/pendulum_figures"

# --- CMU subject 35, walking trial 01 (BVH; S=3 states, K=6) ---
"$bin" fit --data "$shared/cmu/35_01.bvh" --model "$work/walk.sdm" --history "$work/walk_history.csv" --states 3 --latent 6 --seed 0 --max-rounds 60
"$bin" infer --model "$work/walk.sdm" --data "$shared/cmu/35_01.bvh" --out "$work/walk_infer"
for s in 0 1 2; do
  "$bin" generate --model "$work/walk.sdm" --data "$shared/cmu/35_01.bvh" --state $s --steps 30 --out "$work/walk_state$s.csv"
done
"$bin" plot all --model "$work/walk.sdm" --infer "$work/walk_infer" --data "$shared/cmu/35_01.bvh" \
  --history "$work/walk_history.csv" --generated "$work/walk_state0.csv" "$work/walk_state1.csv" "$work/walk_state2.csv" \
  --out "$work/walk_figures"
"$bin" export-bvh --positions "$work/walk_infer/35_01/prediction.csv" --skeleton "$shared/cmu/35_01.bvh" --out "$work/walk_prediction.bvh"

# --- Stitched CMU trials (walking, running, picking up a ball; 30 fps, root-relative): the
# states at the defaults against the activity labels ---
stitched=$work/stitched
mkdir -p "$stitched"
echo label > "$stitched/labels.csv"
first=1
for trial in 35_01:walk 35_17:run 64_29:pickup; do
  "$bin" convert --in "$shared/cmu/${trial%%:*}.bvh" --root-relative --fps 30 --first-frame 1 --out "$stitched/${trial%%:*}.csv"
  if [ $first = 1 ]; then cp "$stitched/${trial%%:*}.csv" "$stitched/walk_run_pickup.csv"; first=0
  else tail -n +2 "$stitched/${trial%%:*}.csv" >> "$stitched/walk_run_pickup.csv"; fi
  tail -n +2 "$stitched/${trial%%:*}.csv" | sed "s/.*/${trial##*:}/" >> "$stitched/labels.csv"
done
"$bin" fit --data "$stitched/walk_run_pickup.csv" --fps 30 --states 3 --latent 5 --seed 0 --model "$work/stitched.sdm"
"$bin" infer --model "$work/stitched.sdm" --data "$stitched/walk_run_pickup.csv" --fps 30 --out "$work/stitched_infer"
"$bin" segment --model "$work/stitched.sdm" --data "$stitched/walk_run_pickup.csv" --fps 30 --out "$work/stitched_segments" \
  --labels "$stitched/labels.csv"
awk -F, 'NR == 1 { print "frame,label"; next } { print NR - 2 "," $1 }' "$stitched/labels.csv" > "$stitched/frame_labels.csv"
"$bin" plot segmentation --states "$work/stitched_infer" --labels "$stitched/frame_labels.csv" --model "$work/stitched.sdm" \
  --out "$out/stitched_segmentation.png"

# Copy the pictures the page shows.
cp "$work/pendulum_figures/segmentation.png" "$out/pendulum_segmentation.png"
cp "$work/pendulum_figures/prediction_test.png" "$out/pendulum_prediction.png"
cp "$work/pendulum_figures/elbo.png" "$out/pendulum_elbo.png"
cp "$work/pendulum_figures/flow.png" "$out/pendulum_flow.png"
cp "$work/pendulum_figures/generated.png" "$out/pendulum_generated.png"
cp "$work/walk_figures/segmentation.png" "$out/walk_segmentation.png"
cp "$work/walk_figures/prediction_35_01.png" "$out/walk_prediction.png"
cp "$work/walk_figures/elbo.png" "$out/walk_elbo.png"
cp "$work/walk_figures/generated.png" "$out/walk_generated.png"

# The viewer page, screenshot at frame 0 by headless Chromium.
if command -v chromium >/dev/null 2>&1; then
  profile=$(mktemp -d)
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking \
    --disable-component-update --disable-sync --user-data-dir="$profile" --hide-scrollbars --window-size=1300,720 \
    --screenshot="$out/walk_viewer.png" "file://$work/walk_figures/viewer_35_01.html" 2>/dev/null
  rm -rf "$profile"
fi
echo "figures in $out; work files (models, infer outputs, viewer pages) in $work"
