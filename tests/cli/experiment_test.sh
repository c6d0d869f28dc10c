#!/usr/bin/env bash
# End-to-end check of `switchdyn experiment`: it runs a small config, writes one table row per
# model and baseline, and its numbers are what `fit` + `infer` give for the same seed.
# usage: experiment_test.sh SWITCHDYN_BINARY WORK_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
bin=$1; work=$2
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
source "$here/checks.sh"
"$bin" demo --out demo --frames 200 > demo.log 2>&1 || { echo "demo failed"; cat demo.log; exit 1; }
cat > small.cfg <<'CFG'
seeds 0
[demo pendulum]
train demo/pendulum_train.csv
test demo/pendulum_test.csv
states 2
latent 2
lags 1,2
[simulated pendulum]
simulate pendulum
frames 160
states 2
latent 2
lags 1,2
[stitched]
sequence first demo/pendulum_train.csv second demo/pendulum_test.csv
sequence second demo/pendulum_test.csv
states 2
latent 2
CFG
check "experiment runs" "$bin" experiment --config small.cfg --out small.md --quiet
check "it wrote the table" test -s small.md
# The rows of one dataset's table: "| label | ..." between its heading and the next.
rows() { awk -v want="### $1" '/^### /{on = ($0 == want)} on && /^\| / && !/^\| (model|method) / && !/^\|---/' small.md; }
check "one row per model and baseline (10 + 3 with --stop validation + 2)" test "$(rows "demo pendulum" | wc -l)" -eq 15
for label in "full model (gated, recurrent)" "w/o switching (S=1)" "lags {1}" "Table 1 network (mlp)" \
  "linear, recurrent (rSLDS-like)" "linear, non-recurrent (SLDS-like)" "linear, one state (LDS-like)" \
  "persistence" "constant velocity"; do
  check "a row for $label" bash -c "grep -qF '| $label' small.md"
done
# A row's first number (the corrected NRMSE, or the baseline's).
first_number() { rows "demo pendulum" | grep -F "| $1" | head -1 | awk -F'|' '{print $3}' | awk '{print $1}'; }
# The second (the combined predictor's, the default).
second_number() { rows "demo pendulum" | grep -F "| $1" | head -1 | awk -F'|' '{print $4}' | awk '{print $1}'; }
# What fit + infer give for the same data, seed and options, to the table's two decimals.
cli_nrmse() {  # cli_nrmse KEY FIT_ARGS...
  local key=$1; shift
  "$bin" fit --data demo/pendulum_train.csv --seed 0 --model m.sdm --quiet "$@" >/dev/null 2>&1 &&
    "$bin" infer --model m.sdm --data demo/pendulum_test.csv --out inf --seed 0 >/dev/null 2>&1 &&
    json_value inf/metrics.json "overall.$key" | awk '{printf "%.2f", $1}'
}
check "the full model's row is fit + infer's" test "$(first_number 'full model (gated')" = "$(cli_nrmse corrected_prediction_nrmse)"
check "the full model's combined column is infer's default" \
  test "$(second_number 'full model (gated')" = "$(cli_nrmse prediction_nrmse)"
check "the paper's states' row is fit --advanced states-from=dynamics'" \
  test "$(first_number "full model, the paper's states")" = "$(cli_nrmse corrected_prediction_nrmse --advanced states-from=dynamics)"
check "the S = 1 row is fit --states 1's" test "$(first_number 'w/o switching')" = "$(cli_nrmse corrected_prediction_nrmse --states 1)"
check "the LDS row is fit --states 1 --transition linear's" \
  test "$(first_number 'linear, one state')" = "$(cli_nrmse corrected_prediction_nrmse --states 1 --transition linear)"
check "the validated full model's row is fit --stop validation's" \
  test "$(first_number 'full model (gated, recurrent), --stop validation')" = "$(cli_nrmse corrected_prediction_nrmse --stop validation)"
check "persistence is infer's" test "$(first_number persistence)" = "$(cli_nrmse persistence_nrmse)"
check "constant velocity is infer's" test "$(first_number 'constant velocity')" = "$(cli_nrmse constant_velocity_nrmse)"
# The simulated block knows its states: a state-accuracy column with values in [0.5, 1].
check "the simulated block reports state accuracy" bash -c "grep -q 'state accuracy' small.md"
accuracy=$(rows "simulated pendulum" | grep -F "| full model (gated" | awk -F'|' '{print $9}' | awk '{print $1}')
check "its accuracy is a share in [0.5, 1]" awk -v a="$accuracy" 'BEGIN { exit !(a >= 0.5 && a <= 1) }'
# A labelled block of stitched files: switchdyn's two rows and the three baseline segmenters'.
check "the stitched block has its own table" bash -c "grep -q '^### stitched (segmentation)' small.md"
check "five rows: switchdyn, the paper's states, three baselines" test "$(rows "stitched (segmentation)" | wc -l)" -eq 5
seg_accuracy=$(rows "stitched (segmentation)" | grep -F "| switchdyn, full model" | awk -F'|' '{print $3}' | awk '{print $1}')
check "its accuracy is a share in [0.5, 1]" awk -v a="$seg_accuracy" 'BEGIN { exit !(a >= 0.5 && a <= 1) }'
check "--only runs one block" "$bin" experiment --config small.cfg --only "simulated pendulum" --out only.md --quiet
check "--only's table has that block alone" bash -c "grep -q '^### simulated pendulum' only.md && ! grep -q '^### demo pendulum' only.md"
# A forecast block: a recording split in time, predicted under the filtered protocol; its row is
# what fit on the first 70% and infer --protocol filtered on the rest give.
cat > forecast.cfg <<'CFG'
[split in time]
seeds 0
recording demo/pendulum_train.csv
holdout 0.3
states 2
latent 2
CFG
check "a forecast block runs" "$bin" experiment --config forecast.cfg --out forecast.md --quiet
forecast_row() { awk '/^### split in time \(forecast\)/{on = 1} on && /^\| pendulum_train/' forecast.md; }
check "one row for the recording" test "$(forecast_row | wc -l)" -eq 1
frames=$(($(wc -l < demo/pendulum_train.csv) - 1)); held=$((frames * 3 / 10))
head -n $((frames - held + 1)) demo/pendulum_train.csv > split_train.csv
{ head -n 1 demo/pendulum_train.csv; tail -n "$held" demo/pendulum_train.csv; } > split_test.csv
"$bin" fit --data split_train.csv --states 2 --latent 2 --seed 0 --model split.sdm --quiet >/dev/null 2>&1
"$bin" infer --model split.sdm --data split_test.csv --out split_inf --protocol filtered --seed 0 --quiet >/dev/null 2>&1
cell() { forecast_row | awk -F'|' -v c="$1" '{print $c}' | tr -d '*' | awk '{print $1}'; }
filtered() { json_value split_inf/metrics.json "overall.$1" | awk '{printf "%.3f", $1}'; }
check "its frames are the split's" test "$(cell 4 | tr -d ' ')" = "$((frames - held))"
check "its corrected column is infer --protocol filtered's" test "$(cell 6)" = "$(filtered corrected_prediction_nrmse)"
check "its adaptive column is infer's" test "$(cell 7)" = "$(filtered adaptive_prediction_nrmse)"
check "its combined column is infer's default" test "$(cell 8)" = "$(filtered prediction_nrmse)"
check "its constant-velocity column is infer's" test "$(cell 12)" = "$(filtered constant_velocity_nrmse)"
check "it counts the rows each forecast wins" grep -q "on 1 rows: by the fitted dynamics (corrected) on [01], by the adaptive forecast on [01], by the combined predictor on [01]" forecast.md
printf '[bad]\nrecording a.csv b.asf c\n' > bad_recording.cfg
check_fails_with "a recording line of three words" "bad_recording.cfg:2: 'recording' expects PATH [SKELETON]" \
  "$bin" experiment --config bad_recording.cfg --out bad.md
printf '[bad]\nrecording demo/pendulum_train.csv\ncoordinates room\n' > bad_coordinates.cfg
check_fails_with "unknown coordinates" "coordinates: expected world or root-relative, got 'room'" \
  "$bin" experiment --config bad_coordinates.cfg --out bad.md
check "no output after an error" test ! -e bad.md

# A results file with prose above the marker: a rerun replaces its own sections only.
{ echo "# Results"; echo "prose kept"; grep -F "<!-- switchdyn experiment" "$here/../../docs/results.md";
  echo "### other block"; echo "other kept"; echo "### simulated pendulum"; echo "stale table"; } > results.md
check "the marker is in docs/results.md" grep -q "^<!-- switchdyn experiment" results.md
check "--only into a results file" "$bin" experiment --config small.cfg --only "simulated pendulum" --out results.md --quiet
check "the prose is kept" grep -q "^prose kept" results.md
check "the other block's section is kept" grep -q "^other kept" results.md
check "the stale section is replaced" bash -c "! grep -q 'stale table' results.md && grep -q '| full model (gated' results.md"
check "one section of that name" test "$(grep -c '^### simulated pendulum' results.md)" -eq 1
report_checks
