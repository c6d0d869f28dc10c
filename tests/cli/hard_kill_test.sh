#!/usr/bin/env bash
# Hard kills: a fit that checkpoints every round is killed with SIGKILL 20 times at seeded random
# moments, half of them the instant a checkpoint write has begun, and each time resumed from
# whatever is on disk. After every kill the checkpoint is absent or complete (the resume loads
# it: a torn file would fail its checksum) and no model file exists; the final model is
# byte-identical to an uninterrupted fit's. A kill inside a write leaves at most the hidden
# temporary file the write goes through, never a visible partial one, and the next write of the
# same file removes it.
# usage: hard_kill_test.sh SWITCHDYN_BINARY WORK_DIR [KILLS]
set -u
bin=$1; work=$2; kills=${3:-20}
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
RANDOM=2026  # the kill moments are seeded

awk 'BEGIN { print "a_x,a_y,a_z,b_x,b_y,b_z";
  for (t = 0; t < 2000; t++) { s = (int(t / 150) % 2) ? 0.35 : 0.2;
    printf "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", sin(t*s), cos(t*s), 0.1*sin(t*0.01), sin(t*s+1), cos(t*s+1), 0.2*cos(t*0.02) } }' > walk.csv
opts=(--data walk.csv --states 2 --latent 3 --lags 1,2 --seed 7 --threads 1 --max-rounds 40 --min-rounds 40 --quiet)

start=$(date +%s.%N)
"$bin" fit "${opts[@]}" --model straight.sdm > straight.log 2>&1 || { fail "uninterrupted fit"; cat straight.log; exit 1; }
fit_seconds=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }')

# One attempt: start (or resume) the fit, kill it after DELAY seconds or, when DELAY is
# "write", inside a checkpoint write; prints what the kill hit.
attempt() {
  local delay=$1 resume=() pid
  [ -e ck.txt ] && resume=(--resume ck.txt)
  "$bin" fit "${opts[@]}" "${resume[@]}" --model killed.sdm --checkpoint ck.txt --checkpoint-every 1 >> killed.log 2>&1 &
  pid=$!
  if [ "$delay" = write ]; then
    # The instant the checkpoint's temporary file exists, i.e. inside write_file_atomically.
    local temporary=".ck.txt.tmp$pid"
    while [ ! -e "$temporary" ] && kill -0 "$pid" 2>/dev/null; do :; done
  else
    sleep "$delay"
  fi
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  local rc=$?
  if [ "$rc" -eq 0 ]; then echo finished; return; fi
  [ "$rc" -eq 137 ] || { echo "exit $rc"; return; }
  if [ -e killed.sdm ]; then echo "model written by a killed fit"; return; fi
  if [ -e ".ck.txt.tmp$pid" ]; then echo "in-write"; else echo killed; fi
}

in_write=0; done_early=0; killed=0
for i in $(seq 1 "$kills"); do
  # Odd kills: anywhere in the first 15% of an uninterrupted fit's time (start-up and pre-fit
  # included); even ones inside a write. (Drawn here: $RANDOM does not advance in a subshell.)
  delay=$(awk -v f="$fit_seconds" -v r=$RANDOM 'BEGIN { printf "%.3f", f * 0.15 * r / 32768 }')
  [ $((i % 2)) -eq 0 ] && delay=write
  result=$(attempt "$delay")
  case "$result" in
    in-write) in_write=$((in_write + 1)); killed=$((killed + 1)) ;;
    killed) killed=$((killed + 1)) ;;
    finished) done_early=1; break ;;
    *) fail "kill $i: $result"; cat killed.log ;;
  esac
  # What is on disk loads: the next attempt resumes from it; a torn checkpoint would exit 2.
  if [ -e ck.txt ] && ! grep -q '^next_round ' ck.txt; then fail "kill $i left a checkpoint without its round"; fi
done
# Until one kill has landed inside a checkpoint write (each try is one more resume).
tries=0
while [ "$in_write" -eq 0 ] && [ "$done_early" -eq 0 ] && [ "$tries" -lt 20 ]; do
  result=$(attempt write); tries=$((tries + 1))
  case "$result" in in-write) in_write=1 ;; finished) done_early=1 ;; killed) ;; *) fail "targeted kill: $result" ;; esac
done
[ "$done_early" -eq 1 ] || "$bin" fit "${opts[@]}" $([ -e ck.txt ] && echo --resume ck.txt) --model killed.sdm \
    --checkpoint ck.txt >> killed.log 2>&1 || { fail "the last resume failed"; tail -5 killed.log; }
grep -i "error\|corrupt\|truncated" killed.log && fail "a resume reported a bad checkpoint"
# A kill inside a write leaves a hidden temporary; the next write removes it, so at most the
# last one is left.
leftovers=$(ls -A | grep -c '^\.ck\.txt\.tmp[0-9]*$')
[ "$leftovers" -le 1 ] || fail "$leftovers temporaries of killed writes left (the next write should remove them)"
cmp -s straight.sdm killed.sdm || fail "the model after $kills hard kills differs from the uninterrupted fit's"
[ "$in_write" -gt 0 ] || [ "$done_early" -eq 1 ] || fail "no kill landed inside a checkpoint write"
ls -A | grep -v -x -E 'walk.csv|straight.sdm|straight.log|killed.sdm|killed.log|ck.txt|\.ck\.txt\.tmp[0-9]+' &&
  fail "files left beside the outputs"

echo "hard kills: $killed of $kills planned (+$tries targeted), $in_write inside a checkpoint write; uninterrupted fit ${fit_seconds}s"
echo "$((failures == 0)) passed, $failures failed"
[ "$failures" -eq 0 ]
