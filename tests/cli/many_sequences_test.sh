#!/usr/bin/env bash
# A folder of 500 small sequences: fit (a few rounds) and infer, one output folder each.
# usage: many_sequences_test.sh SWITCHDYN_BINARY WORK_DIR
set -u
bin=$1; work=$2
rm -rf "$work"; mkdir -p "$work/seqs"; cd "$work" || exit 1
awk 'BEGIN { for (n = 0; n < 500; n++) { f = sprintf("seqs/s%03d.csv", n); print "a_x,a_y" > f;
  for (t = 0; t < 30; t++) printf "%.5f,%.5f\n", sin(0.2*t + n), cos(0.3*t + n) > f; close(f) } }'
failures=0
"$bin" fit --data seqs --states 2 --latent 2 --lags 1,2 --max-rounds 3 --min-rounds 1 --quiet --model m.sdm > fit.log 2>&1 ||
  { echo "FAIL: fit on 500 sequences"; cat fit.log; failures=1; }
grep -q "fit: 500 sequences, 15000 frames" fit.log || { echo "FAIL: fit did not read 500 sequences"; cat fit.log; failures=1; }
"$bin" segment --model m.sdm --data seqs --out out > segment.log 2>&1 || { echo "FAIL: segment"; tail -3 segment.log; failures=1; }
folders=$(find out -mindepth 1 -maxdepth 1 -type d | wc -l)
[ "$folders" -eq 500 ] || { echo "FAIL: $folders output folders, want 500"; failures=1; }
[ "$failures" -eq 0 ] && echo "500 sequences: fit and segment passed"
[ "$failures" -eq 0 ]
