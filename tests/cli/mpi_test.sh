#!/usr/bin/env bash
# `mpirun -np N switchdyn fit`: the model of 2 and 3 ranks is byte-identical to one process's
# with the same seed; checkpoints written under MPI resume (under MPI, with another rank count)
# to the same model, so does one interrupted by SIGTERM; a rank killed mid-fit, or failing on its own input, ends every rank with a
# non-zero exit and a message, and leaves no model file.
# usage: mpi_test.sh SWITCHDYN_BINARY MPIEXEC WORK_DIR
set -u
bin=$1; mpiexec=$2; work=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1
source "$here/checks.sh"
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { passed=$((passed + 1)); }

# 2 cores here: 3 ranks oversubscribe them; root needs Open MPI's explicit consent.
mpi=("$mpiexec" --oversubscribe)
[ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)
mpi_run() { local np=$1; shift; "${mpi[@]}" -np "$np" "$@"; }

# Five sequences of unequal length, so that the ranks get unequal shares.
mkdir -p data
for spec in "a 420 0.20" "b 260 0.31" "c 330 0.26" "d 150 0.35" "e 210 0.23"; do
  set -- $spec
  awk -v n="$2" -v w="$3" 'BEGIN { print "a_x,a_y,a_z,b_x,b_y,b_z";
    for (t = 0; t < n; t++) { s = (int(t / 70) % 2) ? w * 1.6 : w;
      printf "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f\n", sin(t*s), cos(t*s), 0.1*sin(t*0.01), sin(t*s+1), cos(t*s+1), 0.2*cos(t*0.02) } }' > "data/$1.csv"
done
opts=(--data data --states 2 --latent 3 --lags 1,2 --seed 5 --threads 1 --max-rounds 14 --min-rounds 14 --advanced prefit-rounds=4 --quiet)

"$bin" fit "${opts[@]}" --model one.sdm > one.log 2>&1 || { fail "one-process fit"; cat one.log; }

# 1. The same model from 2 and 3 ranks, bit for bit.
for np in 2 3; do
  mpi_run "$np" "$bin" fit "${opts[@]}" --model "np$np.sdm" > "np$np.log" 2>&1 || { fail "fit on $np ranks"; cat "np$np.log"; }
  if cmp -s one.sdm "np$np.sdm"; then ok; else fail "the model of $np ranks differs from one process's"; fi
done
# Rank 0 alone prints the summary.
if [ "$(grep -c '^model written to' np3.log)" = 1 ]; then ok; else fail "np 3: summary printed $(grep -c '^model written to' np3.log) times"; fi

# 2. Checkpoints under MPI (written by rank 0 only) resume to the same model, on 3 ranks and on 2.
mpi_run 3 "$bin" fit "${opts[@]}" --model every.sdm --checkpoint ck.txt --checkpoint-every 6 > every.log 2>&1 ||
  { fail "checkpointed fit on 3 ranks"; cat every.log; }
if cmp -s one.sdm every.sdm && [ -s ck.txt ]; then ok; else fail "checkpointing on 3 ranks changed the model or wrote none"; fi
cp ck.txt ck_saved.txt
for np in 3 2; do
  cp ck_saved.txt "ck$np.txt"
  mpi_run "$np" "$bin" fit "${opts[@]}" --model "resumed$np.sdm" --resume "ck$np.txt" > "resumed$np.log" 2>&1 ||
    { fail "resume on $np ranks"; cat "resumed$np.log"; }
  if cmp -s one.sdm "resumed$np.sdm"; then ok; else fail "resumed on $np ranks (next_round $(sed -n 's/^next_round //p' ck_saved.txt)): model differs"; fi
done

# 3. A rank killed (SIGKILL) once the first checkpoint exists: every rank ends, mpirun exits
# non-zero naming it, no model is written, the checkpoint is whole and resumes to the same model.
long=(--data data --states 2 --latent 3 --lags 1,2 --seed 5 --threads 1 --max-rounds 60 --min-rounds 60 --advanced prefit-rounds=4 --quiet)
"$bin" fit "${long[@]}" --model long_one.sdm > long_one.log 2>&1 || fail "long one-process fit"
cat > kill_rank1.sh <<'SH'
#!/bin/sh
# Rank 1 kills itself (its pid is this shell's, kept by exec) when the checkpoint appears.
if [ "$OMPI_COMM_WORLD_RANK" = 1 ]; then
  ( while [ ! -s killed_ck.txt ]; do sleep 0.02; done; kill -9 $$ ) &
fi
exec "$@"
SH
chmod +x kill_rank1.sh
mpi_run 3 ./kill_rank1.sh "$bin" fit "${long[@]}" --model killed.sdm --checkpoint killed_ck.txt --checkpoint-every 2 > killed.log 2>&1
rc=$?
if [ "$rc" -ne 0 ] && [ ! -e killed.sdm ] && grep -qi "rank 1" killed.log && ! ls ./*.tmp* > /dev/null 2>&1; then ok;
else fail "rank 1 killed: exit $rc, model $(ls killed.sdm 2>&1), log: $(cat killed.log)"; fi
mpi_run 3 "$bin" fit "${long[@]}" --model killed.sdm --resume killed_ck.txt > killed_resumed.log 2>&1 ||
  { fail "resume after the kill"; cat killed_resumed.log; }
if cmp -s long_one.sdm killed.sdm; then ok; else fail "resumed after rank 1 was killed: model differs from one process's"; fi

# SIGTERM to mpirun (which passes it to every rank): the ranks agree to stop after the same
# round, rank 0 writes the checkpoint, and it resumes to the same model.
"${mpi[@]}" -np 3 "$bin" fit "${long[@]}" --model term.sdm --checkpoint term_ck.txt --checkpoint-every 2 > term.log 2>&1 &  # not through a function: $! must be mpirun
pid=$!
for _ in $(seq 1 1200); do [ -s term_ck.txt ] && break; kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
sleep 0.3
kill -TERM "$pid" 2>/dev/null
wait "$pid"; rc=$?
if [ "$rc" -ne 0 ] && [ "$(grep -c 'checkpoint written to term_ck.txt' term.log)" = 1 ] && [ ! -e term.sdm ]; then ok;
else fail "SIGTERM to mpirun: exit $rc, log: $(cat term.log)"; fi
mpi_run 2 "$bin" fit "${long[@]}" --model term.sdm --resume term_ck.txt > term_resumed.log 2>&1 ||
  { fail "resume after SIGTERM"; cat term_resumed.log; }
if cmp -s long_one.sdm term.sdm; then ok; else fail "resumed after SIGTERM on 2 ranks: model differs from one process's"; fi

# 4. One rank that fails on its own input (a bad file only it reads) or reads other data: every
# rank exits non-zero, the message names the rank and the cause, nothing is written.
mkdir -p bad/data other/data
cp data/*.csv bad/data/ && printf 'a_x,a_y,a_z,b_x,b_y,b_z\n1,2,3,4,5\n' > bad/data/f.csv
cp data/*.csv other/data/ && sed -i '5s/^[^,]*/0.5/' other/data/c.csv
cat > rank2_reads.sh <<'SH'
#!/bin/sh
# Rank 2 runs in the folder $RANK2_DIR (its own ./data); the others here.
if [ "$OMPI_COMM_WORLD_RANK" = 2 ]; then cd "$RANK2_DIR" || exit 1; fi
exec "$@"
SH
chmod +x rank2_reads.sh
for case in "bad:f.csv" "other:other data or options than rank 0"; do
  dir=${case%%:*}; fragment=${case#*:}
  RANK2_DIR=$dir mpi_run 3 -x RANK2_DIR ./rank2_reads.sh "$bin" fit "${opts[@]}" --model "$PWD/$dir.sdm" > "$dir.log" 2>&1
  rc=$?
  if [ "$rc" -ne 0 ] && [ ! -e "$dir.sdm" ] && grep -q "rank 2 of 3" "$dir.log" && grep -qF -- "$fragment" "$dir.log"; then ok;
  else fail "rank 2 with $dir data: exit $rc, log: $(cat "$dir.log")"; fi
done

# 5. Commands other than fit refuse to run as N copies.
mpi_run 2 "$bin" infer --model one.sdm --data data --out inferred > infer.log 2>&1; rc=$?
if [ "$rc" -ne 0 ] && grep -q "only fit is shared over MPI ranks" infer.log && [ ! -e inferred ]; then ok;
else fail "infer under mpirun: exit $rc, log: $(cat infer.log)"; fi

report_checks
