#!/usr/bin/env bash
# End-to-end checks of select, fit --restarts/--init and compare-states: they run, write what
# they say, and their outputs agree with each other.
# usage: selection_test.sh SWITCHDYN_BINARY WORK_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
bin=$1; work=$2
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
source "$here/checks.sh"
"$bin" demo --out demo --frames 200 > demo.log 2>&1 || { echo "demo failed"; cat demo.log; exit 1; }
train=demo/pendulum_train.csv; test_csv=demo/pendulum_test.csv
quick="--max-rounds 15 --min-rounds 5"

# select: a small grid with 3 folds of the one sequence.
check "select runs" "$bin" select --data "$train" --states 1..2 --latent 2 --folds 3 --threads 2 $quick --out sel --quiet
cp last.log select.log
for f in selection.csv fits.csv selection.png recommendation.txt; do check "select wrote $f" test -s "sel/$f"; done
check "selection.png is a PNG" bash -c "head -c 8 sel/selection.png | od -An -c | grep -q 'P   N   G'"
check "one row per setting" test "$(tail -n +2 sel/selection.csv | wc -l)" -eq 2
check "one row per fit (2 settings x 3 folds x 3 seeds, the default)" test "$(tail -n +2 sel/fits.csv | wc -l)" -eq 18
recommended=$(sed -n 's/^recommended: S=\([0-9]*\) K=\([0-9]*\).*/\1,\2/p' sel/recommendation.txt)
check "recommendation.txt names a setting" test -n "$recommended"
check "selection.csv marks the same setting as recommended by predictive (the default)" \
  bash -c "grep -E '^$recommended,.*(,| )predictive' sel/selection.csv"
check "stdout gives the same recommendation" grep -q "^recommended: S=${recommended%,*} K=${recommended#*,}" select.log
check "select with --holdout" "$bin" select --data "$train" --states 1,2 --holdout 0.3 $quick --out sel_holdout --quiet
check "holdout: 3 fits (seeds) per setting" test "$(tail -n +2 sel_holdout/fits.csv | wc -l)" -eq 6
check "select on sequences as folds" "$bin" select --data "$train" "$test_csv" --states 2 --folds 2 $quick --out sel_seq --quiet
check "select --criterion nrmse" "$bin" select --data "$train" --states 1,2 --holdout 0.3 --criterion nrmse $quick --out sel_nrmse --quiet
check "the nrmse recommendation is marked" grep -q "nrmse" sel_nrmse/selection.csv
check "select takes the fit flags its usage names" "$bin" select --data "$train" --states 2 --holdout 0.3 \
  --advanced learn-initial-priors sampled-reconstruction $quick --out sel_flags --quiet

# fit --restarts and --init.
check "fit --restarts 3" "$bin" fit --data "$train" --restarts 3 $quick --model r.sdm --quiet
cp last.log restarts.log
check "restarts reported" grep -q "^restarts: 3 restarts (.*ELBO spread .*state agreement with the kept fit:" restarts.log
check "fit --advanced init=random" "$bin" fit --data "$train" --advanced init=random --seed 1 $quick --model random.sdm --quiet
check "the model records init=random" grep -q "init=random" random.sdm
check "fit with init=pca (default) records nothing" bash -c "! grep -q 'init=' r.sdm"

# compare-states: a model against itself agrees fully; two folders of one inference too.
check "compare-states a model with itself" "$bin" compare-states --models r.sdm r.sdm --data "$test_csv" --out same.csv
cp last.log same.log
check "self-agreement is 1" grep -q "agreement of the most likely states after matching: 1.000" same.log
check "the matching is the identity" bash -c "tail -n +2 same.csv | awk -F, '\$1 != \$2 { exit 1 }'"
check "compare-states two models" "$bin" compare-states --models r.sdm random.sdm --data "$test_csv" "$train"
cp last.log two.log
check "two models: a matching line per state" test "$(grep -cE '^ +[0-9]+ +[0-9-]+ ' two.log)" -eq 2
check "infer A" "$bin" infer --model r.sdm --data "$test_csv" --out inf_a --quiet
check "infer B" "$bin" infer --model random.sdm --data "$test_csv" --out inf_b --quiet
check "compare-states infer folders" "$bin" compare-states --infer inf_a inf_b
cp last.log folders.log
check "folders: one sequence compared" grep -q "compare-states: 1 sequences" folders.log

report_checks
