#!/usr/bin/env bash
# End-to-end checks of the CLI contract: outputs, their shapes, exit codes and messages.
# usage: cli_test.sh SWITCHDYN_BINARY SHARED_DATASETS WORK_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
bin=$1; shared=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
source "$here/checks.sh"
expect_error() {  # expect_error NAME CODE PATTERN COMMAND... : exit code CODE and stderr matching PATTERN
  local name=$1 code=$2 pattern=$3; shift 3
  "$@" >"$work/out.log" 2>"$work/err.log"; local rc=$?
  if [ "$rc" -eq "$code" ] && grep -q -- "$pattern" "$work/err.log"; then passed=$((passed + 1));
  else echo "FAIL: $name (exit $rc, want $code; stderr: $(cat "$work/err.log"))"; failures=$((failures + 1)); fi
}

# The default example runs without any download.
check "demo" "$bin" demo --out "$work/demo"
check "demo wrote a model" test -s "$work/demo/model.sdm"
check "demo wrote smoothed metrics" grep -q '"protocol": "smoothed"' "$work/demo/smoothed/metrics.json"

# fit / infer on CSV files written by the demo.
train="$work/demo/pendulum_train.csv"; test_csv="$work/demo/pendulum_test.csv"
check "fit" "$bin" fit --data "$train" --states 2 --latent 2 --lags 1,2 --seed 0 --model "$work/m.sdm"
check "infer" "$bin" infer --model "$work/m.sdm" --data "$test_csv" --out "$work/out"
for f in prediction prediction_sd reconstruction states latents; do
  check "infer wrote $f.csv" test -s "$work/out/pendulum_test/$f.csv"
done
rows_in=$(wc -l < "$test_csv"); rows_out=$(wc -l < "$work/out/pendulum_test/prediction.csv")
check "prediction has the input's rows" test "$rows_in" -eq "$rows_out"
check "prediction has the input's header" test "$(head -1 "$test_csv")" = "$(head -1 "$work/out/pendulum_test/prediction.csv")"
check "states header" grep -q '^frame,state,p_state0,p_state1$' "$work/out/pendulum_test/states.csv"
check "metrics.json" grep -q '"prediction_nrmse"' "$work/out/metrics.json"
nrmse_of() { json_value "$1" "overall.$2_nrmse"; }
check "metrics.json reports the constant-velocity baseline, better than persistence on a smooth swing" awk \
  -v v="$(nrmse_of "$work/out/metrics.json" constant_velocity)" -v p="$(nrmse_of "$work/out/metrics.json" persistence)" \
  'BEGIN { exit !(v != "" && v + 0 < p + 0) }'
is_number() { awk -v x="$1" 'BEGIN { exit !(x != "" && x == x + 0) }'; }
numbers() {  # numbers FILE KEY...: every key of the JSON file holds a number
  local file=$1 key; shift
  for key in "$@"; do is_number "$(json_value "$file" "$key")" || { echo "$file: $key is not a number"; return 1; }; done
}
check "metrics.json names the corrected predictor's rho" is_number "$(json_value "$work/out/metrics.json" error_autocorrelation)"
check "metrics.json reports the predictive sd's calibration" \
  numbers "$work/out/metrics.json" overall.prediction_coverage_95 overall.prediction_z_rms
check "metrics.json reports the ELBO per frame" numbers "$work/out/metrics.json" overall.elbo_per_frame
check "the smoothed protocol reports no predictive density" bash -c \
  "! grep -q '\"predictive_log_density_per_frame\": ' '$work/out/metrics.json' && test ! -e '$work/out/pendulum_test/log_density.csv'"
check "forecast --holdout" "$bin" forecast --model "$work/m.sdm" --data "$test_csv" --out "$work/fc" --holdout 10 --samples 50
check "forecast scores its sd" numbers "$work/fc/metrics.json" forecast_coverage_95 forecast_z_rms
check "forecast reports the constant-velocity baseline" is_number "$(json_value "$work/fc/metrics.json" constant_velocity_nrmse)"
check "filtered protocol" "$bin" infer --model "$work/m.sdm" --data "$test_csv" --out "$work/outf" --protocol filtered
check "filtered named in metrics" grep -q '"protocol": "filtered"' "$work/outf/metrics.json"
check "filtered protocol writes each frame's log density, empty before max(lags)" bash -c \
  "head -4 '$work/outf/pendulum_test/log_density.csv' | tr '\n' ' ' | grep -Eq '^frame,log_density 0, 1, 2,-?[0-9]' && test \$(wc -l < '$work/outf/pendulum_test/log_density.csv') -eq $rows_in"
check "filtered metrics report the mean predictive log density" is_number "$(json_value "$work/outf/metrics.json" overall.predictive_log_density_per_frame)"

# impute fills by default with the combined imputer (the residual spline and the baselines
# averaged by gap length), and scores every imputer beside the baselines on hidden entries.
check "impute (default imputer)" "$bin" impute --model "$work/m.sdm" --data "$test_csv" --out "$work/imp" \
  --hide 0.15 --hide-gap-frames 2,6 --hide-seed 3
check "impute names the default imputer" grep -q '"imputer": "combined"' "$work/imp/metrics.json"
check "impute scores imputed_sd on the hidden entries" numbers "$work/imp/metrics.json" sd_coverage_95 sd_z_rms
rmse_of() { json_value "$1" "rmse.$2"; }
check "imputed.csv is the combined fill" \
  test "$(rmse_of "$work/imp/metrics.json" model)" = "$(rmse_of "$work/imp/metrics.json" combined)"
check "impute scores the PCA-regression baseline" is_number "$(rmse_of "$work/imp/metrics.json" pca_regression)"
check "default imputer beats linear interpolation" awk -v a="$(rmse_of "$work/imp/metrics.json" combined)" \
  -v b="$(rmse_of "$work/imp/metrics.json" linear_interpolation)" 'BEGIN { exit !(a < b) }'
check "imputed.csv has no gaps left" bash -c "! tail -n +2 '$work/imp/pendulum_test/imputed.csv' | grep -q -e ',,' -e '^,' -e ',\$' -e nan"
check "impute --imputer posterior-mean" "$bin" impute --model "$work/m.sdm" --data "$test_csv" --out "$work/imp_pm" \
  --hide 0.15 --hide-gap-frames 2,6 --hide-seed 3 --imputer posterior-mean
check "posterior-mean imputer named" grep -q '"imputer": "posterior-mean"' "$work/imp_pm/metrics.json"
check "imputed.csv is the posterior-mean fill" \
  test "$(rmse_of "$work/imp_pm/metrics.json" model)" = "$(rmse_of "$work/imp_pm/metrics.json" posterior_mean)"

# A folder of CSVs is a set of sequences.
mkdir -p "$work/folder"; cp "$train" "$work/folder/a.csv"; cp "$test_csv" "$work/folder/b.csv"
check "fit on a folder" "$bin" fit --data "$work/folder" --model "$work/mf.sdm" --max-rounds 10
cp "$check_log" "$work/fit_folder.log"
check "without --latent, fit says which K the data gave and why" \
  grep -q "^fit: K=2 from the data: [0-9]* principal components* explains* 95% of the variance" "$work/fit_folder.log"
check "the model has that K" grep -q "^latent 2$" "$work/mf.sdm"
check "infer on a folder" "$bin" infer --model "$work/mf.sdm" --data "$work/folder" --out "$work/outfolder"
check "one output folder per sequence" test -d "$work/outfolder/a" -a -d "$work/outfolder/b"

# The reference split, when present.
if [ -f "$shared/pendulum/train.csv" ]; then
  check "fit on the shared pendulum" "$bin" fit --data "$shared/pendulum/train.csv" --model "$work/ms.sdm"
  check "infer on the shared pendulum" "$bin" infer --model "$work/ms.sdm" --data "$shared/pendulum/test.csv" --out "$work/outs"
fi

# Errors: exit code 2, a message naming the file, line or option, and no output written.
printf 'x,y\n1,2\n3\n' > "$work/short.csv"
expect_error "row too short" 2 "short.csv:3: expected 2 values" "$bin" fit --data "$work/short.csv" --model "$work/bad.sdm"
check "no model written on error" test ! -e "$work/bad.sdm"
printf 'x,y\n1,2\n3,abc\n' > "$work/word.csv"
expect_error "non-numeric cell" 2 "word.csv:3: column 'y'" "$bin" fit --data "$work/word.csv" --model "$work/bad.sdm"
expect_error "missing file" 2 "nope.csv: no such file" "$bin" fit --data "$work/nope.csv" --model "$work/bad.sdm"
expect_error "lag 0" 2 "\-\-lags" "$bin" fit --data "$train" --lags 0,1 --model "$work/bad.sdm"
expect_error "duplicate lag" 2 "listed twice" "$bin" fit --data "$train" --lags 1,1 --model "$work/bad.sdm"
expect_error "states not a number" 2 "\-\-states: expected an integer" "$bin" fit --data "$train" --states two --model "$work/bad.sdm"
expect_error "unknown option" 2 "unknown option --bogus" "$bin" fit --data "$train" --bogus 1 --model "$work/bad.sdm"
expect_error "missing --model" 2 "missing required option --model" "$bin" fit --data "$train"
expect_error "unknown command" 2 "unknown command" "$bin" frobnicate
printf 'a,b,c\n1,2,3\n4,5,6\n7,8,9\n' > "$work/three.csv"
expect_error "columns differ from the model" 2 "channels do not match the model" "$bin" infer --model "$work/m.sdm" --data "$work/three.csv" --out "$work/bad_out"
check "no outputs on error" test ! -e "$work/bad_out"
printf 'garbage\n' > "$work/garbage.sdm"
expect_error "not a model" 2 "not a switchdyn model" "$bin" infer --model "$work/garbage.sdm" --data "$test_csv" --out "$work/bad_out"
head -c 300 "$work/m.sdm" > "$work/truncated.sdm"
expect_error "truncated model" 2 "truncated" "$bin" infer --model "$work/truncated.sdm" --data "$test_csv" --out "$work/bad_out"

# COMMAND --help: that command's usage only; --quiet on every command that infers.
"$bin" impute --help > "$work/impute_help.txt"
check "impute --help shows impute" grep -q "^  switchdyn impute " "$work/impute_help.txt"
check "impute --help shows the data options" grep -q -- "--hide-gap" "$work/impute_help.txt"
check "impute --help shows no other command" test "$(grep -c "^  switchdyn " "$work/impute_help.txt")" -eq 1
for command in segment forecast impute; do
  "$bin" "$command" --model "$work/m.sdm" --data "$test_csv" --out "$work/quiet_$command" --quiet > "$work/quiet.log" 2>&1
  check "$command --quiet succeeds and prints nothing" test ! -s "$work/quiet.log" -a -d "$work/quiet_$command"
done

report_checks
