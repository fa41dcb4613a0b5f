#!/usr/bin/env bash
# Reproduces the shipped policy (models/policy_active_grid_nt.pt, models/MANIFEST.md): trains in
# the background-safe run directory runs/train_agnt (resumable: run this script again after an
# interruption) and copies its best policy to models/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
resume=()
[[ -f runs/train_agnt/checkpoint_latest.pt ]] && resume=(--resume)
build/bin/apnav train configs/shipped/active_grid_nt.yaml --set 'policy=~' \
  --config configs/train/active_grid_nt.yaml --out runs/train_agnt "${resume[@]}" "$@"
cp runs/train_agnt/policy_best.pt models/policy_active_grid_nt.pt
echo "models/policy_active_grid_nt.pt <- runs/train_agnt/policy_best.pt"
