#!/usr/bin/env bash
# Test one-step NRMSE on the authors' pendulum split over seeds 0-4 for each model variant:
# the numbers of the pendulum table (docs/guide.md). usage: scripts/pendulum_table.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build}/tools/switchdyn
data=${SWITCHDYN_SHARED_DATASETS:-$root/../shared/datasets}/pendulum
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
row() {  # row LABEL PREDICTOR PROTOCOL FIT_ARGS...
  local label=$1 predictor=$2 protocol=$3; shift 3
  local scores=() start end
  start=$(date +%s.%N)
  for seed in 0 1 2 3 4; do
    "$bin" fit --data "$data/train.csv" --seed "$seed" --model "$work/m.sdm" --quiet "$@" >/dev/null
    "$bin" infer --model "$work/m.sdm" --data "$data/test.csv" --out "$work/o" --seed "$seed" \
      --predictor "$predictor" --protocol "$protocol" >/dev/null
    scores+=("$(python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['overall']['prediction_nrmse'])" "$work/o/metrics.json")")
  done
  end=$(date +%s.%N)
  printf '%s\n' "${scores[@]}" | sort -g | awk -v label="$label" -v t="$(echo "($end - $start) / 5" | bc -l)" \
    '{v[NR]=$1} END {printf "| %s | %.2f | %.2f–%.2f | %.2f s |\n", label, v[3], v[1], v[5], t}'
}
echo "| model | median | range | fit + infer (mean wall) |"
echo "|---|---|---|---|"
row "gated (default), lags {1,2}, paper's predictor" latent smoothed --lags 1,2
row "gated, lags {1,2}, residual-carry predictor" residual-carry smoothed --lags 1,2
row "gated, lags {1,2}, corrected predictor (infer's default)" corrected smoothed --lags 1,2
row "gated, lags {1,2}, filtered protocol" latent filtered --lags 1,2
row "Table 1 network (mlp), lags {1,2}" latent smoothed --transition mlp --lags 1,2
row "linear switching dynamics (rSLDS-like), lags {1,2}" latent smoothed --transition linear --lags 1,2
row "linear, non-recurrent (SLDS-like), lags {1,2}" latent smoothed --transition linear --advanced switching=nonrecurrent --lags 1,2
row "gated, S=1 (no switching), lags {1,2}" latent smoothed --states 1 --lags 1,2
row "gated, lags {1}" latent smoothed --lags 1
row "Table 1 network (mlp), lags {1}" latent smoothed --transition mlp --lags 1
