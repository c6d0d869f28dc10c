#!/usr/bin/env bash
# segment --labels end to end: a two-regime CSV, fitted briefly, segmented and scored against
# (a) its true regimes and (b) the segment command's own states, which must score exactly 1.
# usage: labels_test.sh SWITCHDYN_BINARY WORK_DIR
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
bin=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
source "$here/checks.sh"
cd "$work" || exit 1

# Regimes of 60 frames: a slow wide swing ("slow") and a fast small one ("fast"); 240 frames.
awk 'BEGIN { print "x,y"; for (t = 0; t < 240; t++) { fast = int(t / 60) % 2;
  w = fast ? 0.9 : 0.15; a = fast ? 0.3 : 1.5; printf "%.5f,%.5f\n", a*sin(w*t), a*cos(w*t) } }' > walk.csv
awk 'BEGIN { print "label"; for (t = 0; t < 240; t++) print (int(t / 60) % 2 ? "fast" : "slow") }' > truth.csv
check "fit" "$bin" fit --data walk.csv --states 2 --latent 2 --lags 1,2 --max-rounds 15 --seed 0 --quiet --model m.sdm
check "segment --labels" bash -c "'$bin' segment --model m.sdm --data walk.csv --out seg --labels truth.csv --boundary-tolerance-frames 5 > seg.log"
check "label_scores.json written" test -s seg/label_scores.json
check "matched accuracy in [0, 1]" awk -v a="$(json_value seg/label_scores.json overall.matched_accuracy)" 'BEGIN { exit !(a != "" && a >= 0 && a <= 1) }'
check "confusion.csv: a header and one row per state, a column per label" bash -c \
  "test \"\$(head -1 seg/confusion.csv)\" = 'state,slow,fast' && test \$(wc -l < seg/confusion.csv) -eq 3 &&
   awk -F, 'NR > 1 && NF != 3 { exit 1 }' seg/confusion.csv"
check "confusion counts every frame once" test "$(awk -F, 'NR > 1 { s += $2 + $3 } END { print s }' seg/confusion.csv)" -eq 240
check "printed scores and the confusion table" grep -q '^labels (2) on 240 frames: matched accuracy [0-9.]*, NMI [0-9.]*, boundary F1' seg.log
check "state table with median lengths" grep -q 'median frames' seg.log
check "state_summary.csv has the median columns" grep -q '^state,share,mean_duration,visits,median_duration,median_duration_s$' seg/state_summary.csv

# The segmentation's own states, renamed (0 -> b, 1 -> a), with a few frames unlabelled: a
# perfect score, whatever the fit found.
awk -F, 'BEGIN { print "label" } NR > 1 { print ($1 % 17 == 3) ? "" : ($2 == 0 ? "b" : "a") }' seg/walk/states.csv > own.csv
check "segment scored against its own states" bash -c "'$bin' segment --model m.sdm --data walk.csv --out own --labels own.csv > own.log"
check "own states: 226 frames scored" test "$(json_value own/label_scores.json overall.scored_frames)" = 226
check "own states: matched accuracy exactly 1" test "$(json_value own/label_scores.json overall.matched_accuracy)" = 1.0
check "own states: NMI 1 (to rounding)" awk -v v="$(json_value own/label_scores.json overall.nmi)" 'BEGIN { exit !(v > 1 - 1e-12 && v < 1 + 1e-12) }'
check "own states: boundary F1 1 at zero tolerance" test "$(json_value own/label_scores.json overall.boundary_f1)" = 1.0
check "own states: the diagonal of the confusion holds every labelled frame" \
  test "$(awk -F, 'NR > 1 { m = 0; for (i = 2; i <= NF; i++) if ($i > m) m = $i; s += m } END { print s }' own/confusion.csv)" -eq 226
# The states in a folder of NAME.csv: the same scores.
mkdir -p by_name && cp own.csv by_name/walk.csv
check "--labels DIR" bash -c "'$bin' segment --model m.sdm --data walk.csv --out own_dir --labels by_name > /dev/null"
check "--labels DIR scores as FILE" cmp own/label_scores.json own_dir/label_scores.json
report_checks
