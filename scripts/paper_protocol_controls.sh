#!/usr/bin/env bash
# Issue 20's controls at the shipped policy's full recipe and budget, under the paper's protocol:
# Static (camera fixed, no grid, no n_t) and Active+Grid (no n_t) trained exactly as the shipped
# Active+Grid+n_t (`scripts/train_shipped.sh paper_protocol_floor_static|_active_grid`, each the mean
# of its snapshots 1280-1920 as the shipped policy is), all three evaluated on the same 1,000 fresh
# episodes at 30 obstacles (seed 0), then the table of docs/LEARNING.md (scripts/study_table.py).
# `motion` adds the shipped recipe with the warm start imitating the motion outputs only
# (`train_shipped.sh paper_protocol_floor_motion`: the camera is left to RL); `projected` the shipped
# recipe with the maps' free space found by projection while training to the paper's budget (`..._projected`,
# the shipped policy), `projected_static` and `projected_active_grid` its controls at that budget.
# The controls committed in models/ (Static, Active+Grid, both at either budget) are evaluated as they are
# unless RETRAIN=1.
# Resumable: finished trainings and evaluations are skipped. Hours: each training is ~1.5-2.7 h.
#   scripts/paper_protocol_controls.sh [static] [active_grid] [motion] [projected] [projected_static] [projected_active_grid]
#   (default: static active_grid); the table's last row is always Active+Grid+n_t at 7.86 M env steps
set -euo pipefail
cd "$(dirname "$0")/.."
controls=("$@")
(( ${#controls[@]} )) || controls=(static active_grid)
evaluate() {  # scenario, policy file or '' (the scenario's own), output directory
  local resume=() policy=()
  [[ -f $3/eval.json ]] && resume=(--resume)
  [[ -n $2 ]] && policy=(--set "policy={plugin: apnav.policy.actor_critic, model: $PWD/$2}")
  build/bin/apnav eval --scenarios "$1" "${policy[@]}" --obstacles 30 --episodes 1000 --seed 0 --no-progress \
    --out "$3" "${resume[@]}"
}
bash scripts/build.sh > /dev/null
rows=()
for c in "${controls[@]}"; do
  scenario=configs/fast/$c.yaml shipped=
  case $c in
    static) label=Static shipped=models/policy_static_fast_paper_protocol.pt ;;
    active_grid) label=Active+Grid shipped=models/policy_active_grid_fast_paper_protocol.pt ;;
    motion) label="Active+Grid+n_t, motion-only warm start" scenario=configs/shipped/active_grid_nt_fast.yaml ;;
    projected) label="Active+Grid+n_t, free space by projection while training, 20.6 M env steps (the shipped policy)"
      scenario=configs/shipped/active_grid_nt_fast.yaml shipped=models/policy_active_grid_nt_fast_paper_protocol_full_budget.pt ;;
    projected_static) label="Static, projection, 20.6 M env steps" scenario=configs/fast/static.yaml
      shipped=models/policy_static_fast_full_budget.pt ;;
    projected_active_grid) label="Active+Grid, projection, 20.6 M env steps" scenario=configs/fast/active_grid.yaml
      shipped=models/policy_active_grid_fast_full_budget.pt ;;
    *) echo "paper_protocol_controls.sh: unknown control '$c' (static, active_grid, motion, projected, projected_static or projected_active_grid)" >&2; exit 2 ;;
  esac
  run=runs/paper_protocol_floor_$c policy=runs/paper_protocol_floor_$c/policy_averaged.pt
  if [[ ! -f $policy && -n $shipped && -f $shipped && -z ${RETRAIN:-} ]]; then
    # A committed control is that run's policy_averaged.pt (models/MANIFEST.md): evaluated, not retrained.
    echo "paper_protocol_controls.sh: $label: $shipped (RETRAIN=1 trains it again)" >&2
    policy=$shipped
  fi
  [[ -f $policy ]] || bash scripts/train_shipped.sh "paper_protocol_floor_$c"
  evaluate "$scenario" "$policy" "${run}_eval"
  rows+=("$run=$label")
done
rows+=("runs/paper_protocol_floor=Active+Grid+n_t, 7.86 M env steps")
evaluate configs/shipped/active_grid_nt_fast_paper_protocol.yaml "" runs/paper_protocol_floor_eval
python3 scripts/study_table.py "${rows[@]}"
