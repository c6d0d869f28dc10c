#!/usr/bin/env bash
# The table of docs/scaling.md: `switchdyn fit` on the CMU recordings of ../shared/datasets/cmu
# (6 sequences, root-relative, 30 fps: 888 frames x 60 channels; S = 3, K = 5, lags {1,2}, one
# thread per rank, the defaults otherwise) on 1..4 MPI ranks; the median wall time of REPS runs,
# whether each model is byte-identical to one process's, and one --verbose run's per-rank solve
# times.
#   scripts/measure_scaling.sh BIN DATA_DIR WORK_DIR [REPS]
#   e.g. scripts/measure_scaling.sh build/tools/switchdyn ../shared/datasets/cmu /tmp/scaling 3
set -euo pipefail
bin=$(realpath "$1"); data=$(realpath "$2"); work=$3; reps=${4:-3}
mkdir -p "$work"; cd "$work"
mpi=(mpirun --oversubscribe)
[ "$(id -u)" = 0 ] && mpi+=(--allow-run-as-root)
opts=(fit --data "$data" --root-relative --states 3 --latent 5 --lags 1,2 --seed 1 --threads 1)
run() {  # run NP MODEL [extra...]
  local np=$1 model=$2; shift 2
  if [ "$np" = 1 ]; then "$bin" "${opts[@]}" --model "$model" "$@"; else "${mpi[@]}" -np "$np" "$bin" "${opts[@]}" --model "$model" "$@"; fi
}
echo "| ranks | wall s (median of $reps) | each run | model = 1 process | load average before |"
echo "|---:|---:|---|---|---|"
for np in 1 2 3 4; do
  load=$(cut -d' ' -f1-3 /proc/loadavg)
  times=()
  for rep in $(seq 1 "$reps"); do
    start=$(date +%s.%N)
    run "$np" "np$np.sdm" --quiet > "np$np.log" 2>&1
    times+=("$(echo "$(date +%s.%N) - $start" | bc)")
  done
  median=$(printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}')
  same=no; cmp -s np1.sdm "np$np.sdm" && same=yes
  printf '| %d | %.2f | %s | %s | %s |\n' "$np" "$median" "$(printf '%.2f ' "${times[@]}")" "$same" "$load"
done
echo
echo "per-rank solve times (one --verbose run each):"
for np in 1 2 3 4; do
  run "$np" "verbose$np.sdm" --verbose 2>&1 >/dev/null | grep -E '^(rank|one process)' | sort
done
