#!/usr/bin/env bash
# Reproduces a shipped policy (models/MANIFEST.md): trains in the run directory runs/train_agnt_fast
# (the default, models/policy_active_grid_nt_fast.pt) or runs/train_agnt (`first`,
# models/policy_active_grid_nt.pt), resumable: run this script again after an interruption. Copies
# the run's best policy to models/. Extra arguments go to `apnav train` (e.g. --iterations 340).
set -euo pipefail
cd "$(dirname "$0")/.."
which=fast
if [[ "${1:-}" == fast || "${1:-}" == first ]]; then which=$1; shift; fi
if [[ $which == fast ]]; then
  scenario=configs/shipped/active_grid_nt_fast.yaml train=configs/train/active_grid_nt_fast.yaml
  run=runs/train_agnt_fast model=models/policy_active_grid_nt_fast.pt
else
  scenario=configs/shipped/active_grid_nt.yaml train=configs/train/active_grid_nt.yaml
  run=runs/train_agnt model=models/policy_active_grid_nt.pt
fi
bash scripts/build.sh
resume=()
[[ -f $run/checkpoint_latest.pt ]] && resume=(--resume)
build/bin/apnav train "$scenario" --set 'policy=~' --config "$train" --out "$run" "${resume[@]}" "$@"
cp "$run/policy_best.pt" "$model"
echo "$model <- $run/policy_best.pt"
