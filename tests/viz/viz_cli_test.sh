#!/usr/bin/env bash
# plot, view and export-bvh through the CLI on the pendulum and a CMU walk, then the viewer
# page in headless Chromium.
# usage: viz_cli_test.sh SWITCHDYN_BINARY SHARED_DATASETS WORK_DIR NODE_DIR
set -u
bin=$1; shared=$2; work=$3; node_dir=$4
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"; mkdir -p "$work"
failures=0; passed=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@" >"$work/last.log" 2>&1; then passed=$((passed + 1)); else echo "FAIL: $name"; cat "$work/last.log"; failures=$((failures + 1)); fi
}
png_size() {  # png_size FILE -> "WIDTH HEIGHT" from the IHDR chunk
  od -An -tu1 -j16 -N8 "$1" | awk '{print $1*16777216+$2*65536+$3*256+$4, $5*16777216+$6*65536+$7*256+$8}'
}
png_is() {  # png_is FILE WIDTH MIN_HEIGHT
  [ -s "$1" ] && [ "$(head -c 4 "$1" | tail -c 3)" = "PNG" ] || return 1
  read -r w h < <(png_size "$1")
  [ "$w" -eq "$2" ] && [ "$h" -ge "$3" ]
}

# A small deterministic data set: the simulated pendulum of the demo, fitted briefly.
check "demo data" "$bin" demo --out "$work/demo" --frames 160
check "fit with history" "$bin" fit --data "$work/demo/pendulum_train.csv" --model "$work/p.sdm" --history "$work/p_history.csv" --max-rounds 30
check "infer" "$bin" infer --model "$work/p.sdm" --data "$work/demo/pendulum_test.csv" --out "$work/p_infer"
printf 'start,end,label\n0,20,left\n20,40,right\n' > "$work/labels.csv"
check "plot all" "$bin" plot all --model "$work/p.sdm" --infer "$work/p_infer" --data "$work/demo/pendulum_test.csv" \
  --history "$work/p_history.csv" --labels "$work/labels.csv" --out "$work/p_figs"
check "segmentation png" png_is "$work/p_figs/segmentation.png" 1000 100
check "prediction png" png_is "$work/p_figs/prediction_pendulum_test.png" 1000 300
check "elbo png" png_is "$work/p_figs/elbo.png" 1000 640
check "flow png" png_is "$work/p_figs/flow.png" 1020 200
check "segmentation svg" "$bin" plot segmentation --states "$work/p_infer" --out "$work/seg.svg" --model "$work/p.sdm"
check "svg is svg" grep -q "<svg" "$work/seg.svg"
# A generate-style CSV with two sample paths and their states.
awk 'BEGIN { print "sample,state,x,y"; for (k = 0; k < 2; ++k) for (t = 0; t < 40; ++t) printf "%d,%d,%.4f,%.4f\n", k, (t >= 20), sin(t * 0.3 + k), -cos(t * 0.3 + k) }' > "$work/gen.csv"
check "plot generated" "$bin" plot generated --generated "$work/gen.csv" "$work/gen.csv" --out "$work/gen.png"
check "generated png" png_is "$work/gen.png" 1015 300
check "bad extension is exit 2" bash -c "\"$bin\" plot elbo --history \"$work/p_history.csv\" --out \"$work/x.jpg\"; [ \$? -eq 2 ]"

# The CMU walk: positions from the BVH, states made up (two halves), prediction = the data.
if [ -f "$shared/cmu/35_01.bvh" ]; then
  check "convert walk" "$bin" convert --in "$shared/cmu/35_01.bvh" --out "$work/walk.csv"
  frames=$(($(wc -l < "$work/walk.csv") - 1))
  mkdir -p "$work/w_infer/35_01"
  awk -v n="$frames" 'BEGIN { print "frame,state,p_state0,p_state1"; for (t = 0; t < n; ++t) { s = int(t / 20) % 2; printf "%d,%d,%d,%d\n", t, s, 1 - s, s } }' > "$work/w_infer/35_01/states.csv"
  cp "$work/walk.csv" "$work/w_infer/35_01/prediction.csv"
  check "view walk" "$bin" view --data "$shared/cmu/35_01.bvh" --infer "$work/w_infer/35_01" --out "$work/walk.html"
  check "export bvh" "$bin" export-bvh --positions "$work/walk.csv" --skeleton "$shared/cmu/35_01.bvh" --out "$work/walk_export.bvh"
  check "exported bvh reads back" "$bin" convert --in "$work/walk_export.bvh" --out "$work/walk_back.csv"
  check "exported bvh has every frame" test "$(wc -l < "$work/walk_back.csv")" -eq "$((frames + 1))"
  if command -v node >/dev/null 2>&1 || [ "$(id -u)" -eq 0 ]; then
    bash "$here/install_node_deps.sh" "$node_dir"; rc=$?
    if [ $rc -eq 0 ]; then
      mkdir -p "$work/shots"
      check "viewer in headless chromium" node "$here/viewer_check.cjs" "$node_dir" "$work/walk.html" "$work/shots"
      check "pendulum viewer" "$bin" view --data "$work/demo/pendulum_test.csv" --model "$work/p.sdm" --infer "$work/p_infer/pendulum_test" --generated "$work/gen.csv" --out "$work/pendulum.html"
      check "pendulum viewer in headless chromium" node "$here/viewer_check.cjs" "$node_dir" "$work/pendulum.html" "$work/shots"
      # 2-D keypoints: the pendulum as a DeepLabCut file in image pixels (y down), bob and pivot.
      awk -F, 'NR == 1 { print "scorer,d,d,d,d,d,d"; print "bodyparts,pivot,pivot,pivot,bob,bob,bob"; print "coords,x,y,likelihood,x,y,likelihood"; next }
        { printf "%d,320,100,1,%.3f,%.3f,0.99\n", NR - 2, 320 + 100 * $1, 100 - 100 * $2 }' "$work/demo/pendulum_test.csv" > "$work/bobDLC.csv"
      check "keypoint viewer" "$bin" view --data "$work/bobDLC.csv" --fps 30 --states "$work/p_infer/pendulum_test/states.csv" --out "$work/keypoints.html"
      check "keypoint viewer in headless chromium" node "$here/viewer_check.cjs" "$node_dir" "$work/keypoints.html" "$work/shots"
    elif [ $rc -eq 77 ]; then echo "browser check skipped (no chromium/npm)"; else failures=$((failures + 1)); echo "FAIL: installing the browser test's packages"; fi
  fi
fi
echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
