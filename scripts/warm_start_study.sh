#!/usr/bin/env bash
# The warm-start study of docs/LEARNING.md ("A warm start that does not teach a fixed camera"):
# Active+Grid+n_t trained three ways at one budget, everything else equal, then each evaluated on
# the same 1,000 fresh episodes at 30 obstacles. Resumable: run it again after an interruption.
#   motion:  DAgger imitating the velocity and yaw-rate outputs only (the camera is the student's)
#   explore: DAgger imitating every output of an expert whose camera looks at what it has not seen
#   none:    no warm start, RL from the first step
# Each run is set up for 1,228,800 env steps (300 iterations of 4,096) and stopped after ITERATIONS
# of them (default 200: 819,200 env steps); the snapshot of that iteration is evaluated.
#   [ITERATIONS=200] scripts/warm_start_study.sh [which ...]
set -euo pipefail
cd "$(dirname "$0")/.."
budget=1228800
iterations=${ITERATIONS:-200}
which=("$@")
(( ${#which[@]} )) || which=(motion explore none)
export OMP_WAIT_POLICY=PASSIVE
scenario=configs/shipped/active_grid_nt_fast.yaml
# The recipe of models/policy_active_grid_nt_fast_reference_episode_averaged.pt (the reference's
# episode, crash penalty -100, the rate capped at 1.5e-4, the action-std floor 0.25), with the
# authors' n_t: their form on their map.
common=(--set 'policy=~' --set env.success_rule=at_timeout --set rewards.proximity.form=reference
        --set env.episode_timeout_s=15.1 --set rewards.collision.crash_penalty=-100
        --set rewards.info_gain.form=reference --set rewards.info_gain.map=reference
        --config configs/train/active_grid_nt_fast_large_batch.yaml
        -t ppo.lr_max=1.5e-4 -t ppo.min_action_std=0.25 -t "env_steps=$budget" --snapshots 50)
for w in "${which[@]}"; do
  case $w in
    motion) extra=(-t warm_start.imitate=motion) ;;
    explore) extra=(-t warm_start.expert_camera=explore) ;;
    none) extra=(-t warm_start.iterations=0) ;;
    *) echo "warm_start_study.sh: unknown variant '$w' (motion, explore or none)" >&2; exit 2 ;;
  esac
  run=runs/ws_$w
  resume=() done=0
  if [[ -f $run/checkpoint_latest.pt ]]; then
    resume=(--resume)
    done=$(tail -n 1 "$run/metrics.csv" | cut -d, -f1)
  fi
  echo "== $w: $run, $done of $iterations iterations done"
  if (( done < iterations )); then
    nice build/bin/apnav train "$scenario" "${common[@]}" "${extra[@]}" --out "$run" "${resume[@]}" \
      --iterations $((iterations - done)) -q
  fi
  policy=$(printf '%s/snapshots/policy_%06d.pt' "$run" "$iterations")
  out=runs/ws_${w}_eval
  resume=()
  [[ -f $out/eval.json ]] && resume=(--resume)
  nice build/bin/apnav eval --scenarios configs/shipped/active_grid_nt_fast_reference_episode.yaml \
    --set "policy.model=$PWD/$policy" --obstacles 30 --episodes 1000 --seed 0 --pictures 4 --no-progress \
    --out "$out" "${resume[@]}"
done
