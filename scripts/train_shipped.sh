#!/usr/bin/env bash
# Reproduces a shipped policy (models/MANIFEST.md), resumable: run this script again after an
# interruption. Copies the run's best policy to models/. Extra arguments go to `apnav train`
# (e.g. --iterations 113).
#   (no argument) or large_batch: models/policy_active_grid_nt_fast_large_batch.pt, the shipped policy
#                                 (runs/train_agnt_fast_lb)
#   fast:                         models/policy_active_grid_nt_fast.pt, the previous one (runs/train_agnt_fast)
#   first:                        models/policy_active_grid_nt.pt, the first trained policy (runs/train_agnt)
set -euo pipefail
cd "$(dirname "$0")/.."
which=large_batch
if [[ "${1:-}" == large_batch || "${1:-}" == fast || "${1:-}" == first ]]; then which=$1; shift; fi
sets=(--set 'policy=~')
case $which in
  large_batch)
    scenario=configs/shipped/active_grid_nt_fast.yaml train=configs/train/active_grid_nt_fast_large_batch.yaml
    run=runs/train_agnt_fast_lb model=models/policy_active_grid_nt_fast_large_batch.pt
    sets+=(--set env.success_rule=at_timeout) ;;  # the reference's rule while training (docs/LEARNING.md)
  fast)
    scenario=configs/shipped/active_grid_nt_fast.yaml train=configs/train/active_grid_nt_fast.yaml
    run=runs/train_agnt_fast model=models/policy_active_grid_nt_fast.pt ;;
  first)
    scenario=configs/shipped/active_grid_nt.yaml train=configs/train/active_grid_nt.yaml
    run=runs/train_agnt model=models/policy_active_grid_nt.pt ;;
esac
bash scripts/build.sh
resume=()
[[ -f $run/checkpoint_latest.pt ]] && resume=(--resume)
build/bin/apnav train "$scenario" "${sets[@]}" --config "$train" --out "$run" "${resume[@]}" "$@"
cp "$run/policy_best.pt" "$model"
echo "$model <- $run/policy_best.pt"
