#!/usr/bin/env bash
# Kill-and-resume: a fit killed (SIGTERM) after a checkpoint exists and resumed from it writes a
# model byte-identical to an uninterrupted fit with the same seed and one thread; so does a fit
# resumed from a scheduled checkpoint; a validated fit interrupted in its checks says that it wrote
# nothing; and bad checkpoints are refused clearly.
# usage: resume_test.sh SWITCHDYN_BINARY WORK_DIR
set -u
bin=$1; work=$2
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
failures=0; passed=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { passed=$((passed + 1)); }

# Long enough that a round takes a noticeable time, short enough for CI.
awk 'BEGIN { print "a_x,a_y,a_z,b_x,b_y,b_z";
  for (t = 0; t < 2000; t++) { s = (int(t / 150) % 2) ? 0.35 : 0.2;
    printf "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", sin(t*s), cos(t*s), 0.1*sin(t*0.01), sin(t*s+1), cos(t*s+1), 0.2*cos(t*0.02) } }' > walk.csv
opts=(--data walk.csv --states 2 --latent 3 --lags 1,2 --seed 7 --threads 1 --max-rounds 40 --min-rounds 40 --quiet)

"$bin" fit "${opts[@]}" --model straight.sdm > straight.log 2>&1 || { fail "uninterrupted fit"; cat straight.log; }

# 1. A checkpoint every round; SIGTERM once the first exists; resume.
"$bin" fit "${opts[@]}" --model killed.sdm --checkpoint ck.txt --checkpoint-every 1 > killed.log 2>&1 &
pid=$!
for _ in $(seq 1 2400); do [ -s ck.txt ] && break; kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
sleep 0.3
kill -TERM "$pid" 2>/dev/null
wait "$pid"; rc=$?
if [ "$rc" -eq 143 ] && grep -q "checkpoint written to ck.txt" killed.log && [ ! -e killed.sdm ]; then ok;
else fail "SIGTERM: exit $rc (want 143), log: $(cat killed.log)"; fi
round=$(sed -n 's/^next_round //p' ck.txt)
"$bin" fit "${opts[@]}" --model killed.sdm --resume ck.txt > resumed.log 2>&1 || { fail "resume"; cat resumed.log; }
if cmp -s straight.sdm killed.sdm; then ok; else fail "the resumed model (from round $round) differs from the uninterrupted one"; fi

# 2. Resume from a scheduled checkpoint of a fit that ran to the end (15 rounds of pre-fit,
# which writes none, then 40: checkpoints after rounds 30 and 45 of the fit).
"$bin" fit "${opts[@]}" --model every.sdm --checkpoint every.txt --checkpoint-every 15 > every.log 2>&1 || fail "checkpointed fit"
if cmp -s straight.sdm every.sdm; then ok; else fail "checkpointing changed the model"; fi
# (read before resuming: the resumed fit goes on checkpointing to the same file, every 10 rounds
# by default, so it rewrites it after round 40 unless it converged in that round)
next_round=$(sed -n 's/^next_round //p' every.txt)
"$bin" fit "${opts[@]}" --model from45.sdm --resume every.txt > from45.log 2>&1 || { fail "resume from round 45"; cat from45.log; }
if [ "$next_round" = 46 ] && cmp -s straight.sdm from45.sdm; then ok;
else fail "resumed from the round-45 checkpoint (next_round $next_round): model differs"; fi

# 3. Reproducibility: the same seed and thread count give the same bytes, models and outputs.
two=(--data walk.csv --states 2 --latent 3 --lags 1,2 --seed 7 --threads 2 --max-rounds 8 --min-rounds 8 --quiet)
"$bin" fit "${two[@]}" --model two_a.sdm > /dev/null 2>&1 && "$bin" fit "${two[@]}" --model two_b.sdm > /dev/null 2>&1
if cmp -s two_a.sdm two_b.sdm && grep -q '^seed 7$' two_a.sdm && grep -q 'threads=2' two_a.sdm && grep -q '^library_version ' two_a.sdm; then ok;
else fail "two fits with --threads 2 and one seed differ, or the model lacks its seed/options/version"; fi
"$bin" infer --model straight.sdm --data walk.csv --out infer_a --seed 3 --quiet > /dev/null 2>&1
"$bin" infer --model straight.sdm --data walk.csv --out infer_b --seed 3 --quiet > /dev/null 2>&1
if [ -s infer_a/walk/prediction.csv ] && diff -r -x metrics.json infer_a infer_b > /dev/null; then ok; else fail "two infer runs differ"; fi

# 4. --stop validation: its checks write no checkpoint, so SIGTERM during them ends the fit at
# the end of the round with nothing written and says so. (Uninterrupted, the same fit completes:
# on this data with seed 7 rounds 5 and 6 of the checks' fit are rolled back, which once made it
# skip every check.)
"$bin" fit "${opts[@]}" --stop validation --model validated.sdm > validated.log 2>&1
if [ -s validated.sdm ] && grep -q "rounds chosen by held-out one-step NRMSE" validated.log; then ok;
else fail "validated fit: $(cat validated.log)"; fi
"$bin" fit "${opts[@]}" --stop validation --model stopped.sdm --checkpoint vck.txt > stopped.log 2>&1 &
pid=$!
sleep 1
kill -TERM "$pid" 2>/dev/null
wait "$pid"; rc=$?
if [ "$rc" -eq 143 ] && grep -q "interrupted during the validation checks" stopped.log && grep -q "no checkpoint written" stopped.log &&
   [ ! -e stopped.sdm ] && [ ! -e vck.txt ]; then ok;
else fail "SIGTERM during the validation checks: exit $rc (want 143), log: $(cat stopped.log)"; fi

# 5. Bad checkpoints and mismatched resumes: exit 2 and a clear message.
expect() {  # expect NAME FRAGMENT ARGS...
  local name=$1 fragment=$2; shift 2
  "$bin" fit "$@" > out.log 2> err.log; local rc=$?
  if [ "$rc" -eq 2 ] && grep -qF -- "$fragment" err.log; then ok; else fail "$name: exit $rc, stderr: $(cat err.log)"; fi
}
head -c 2000 every.txt > truncated.txt
awk 'NR == 8 { sub(/[0-9]/, "5") } { print }' every.txt > corrupted.txt
sed '1s/ [0-9]*$/ 9/' every.txt > future.txt
expect "truncated checkpoint" "the checkpoint is truncated" "${opts[@]}" --model bad.sdm --resume truncated.txt
expect "corrupted checkpoint" "checksum mismatch: the checkpoint is corrupted" "${opts[@]}" --model bad.sdm --resume corrupted.txt
expect "future checkpoint" "checkpoint format version 9 is newer" "${opts[@]}" --model bad.sdm --resume future.txt
expect "missing checkpoint" "nope.txt: no such checkpoint file" "${opts[@]}" --model bad.sdm --resume nope.txt
expect "other options" "--resume: the checkpoint is of another fit: its options are" "${opts[@]}" --advanced kl-weight=0.5 --model bad.sdm --resume every.txt
expect "other states" "--resume: the checkpoint is of another fit: it has S=2" --data walk.csv --states 3 --latent 3 --lags 1,2 --seed 7 --max-rounds 40 --min-rounds 40 --quiet --model bad.sdm --resume every.txt
expect "checkpoint-every alone" "--checkpoint-every needs --checkpoint FILE" "${opts[@]}" --model bad.sdm --checkpoint-every 3
[ -e bad.sdm ] && fail "a refused resume wrote a model"

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
