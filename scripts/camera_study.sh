#!/usr/bin/env bash
# The camera study of docs/LEARNING.md: variants of the fast setup trained by one recipe at one
# budget, everything else equal, each evaluated on the same 1,000 fresh episodes at 30 obstacles.
# Resumable: run it again after an interruption; finished arms are skipped.
#   warm starts of Active+Grid+n_t (the authors' n_t, 100 x the change of the known share of their box):
#     motion:  DAgger imitating the velocity and yaw-rate outputs only (the camera is the student's)
#     explore: DAgger imitating every output of an expert whose camera looks at what it has not seen
#     none:    no warm start, RL from the first step
#   controls, warm start as motion:
#     static:      the Static variant (camera fixed, no grid, no n_t)
#     active_grid: Active+Grid (no n_t)
#   the scale of n_t, warm start as motion:
#     ntS:         Active+Grid+n_t with the info-gain scale S (motion is nt100)
# Each run is set up for 1,228,800 env steps (300 iterations of 4,096) and stopped after ITERATIONS
# of them (default 200: 819,200 env steps); the snapshot of that iteration is evaluated.
#   [ITERATIONS=200] scripts/camera_study.sh [arm ...]     (default: motion explore none)
set -euo pipefail
cd "$(dirname "$0")/.."
budget=1228800
iterations=${ITERATIONS:-200}
arms=("$@")
(( ${#arms[@]} )) || arms=(motion explore none)
export OMP_WAIT_POLICY=PASSIVE
# The recipe of models/policy_active_grid_nt_fast_reference_episode_averaged.pt (the reference's
# episode, crash penalty -100, the rate capped at 1.5e-4, the action-std floor 0.25), with the
# authors' n_t where the variant has n_t: their form on their map.
episode=(--set env.success_rule=at_timeout --set env.episode_timeout_s=15.1)
common=(--set 'policy=~' "${episode[@]}" --set rewards.proximity.form=reference
        --set rewards.collision.crash_penalty=-100
        --set rewards.info_gain.form=reference --set rewards.info_gain.map=reference
        --config configs/train/active_grid_nt_fast_large_batch.yaml
        -t ppo.lr_max=1.5e-4 -t ppo.min_action_std=0.25 -t "env_steps=$budget" --snapshots 50)
motion=(-t warm_start.imitate=motion)
for arm in "${arms[@]}"; do
  scenario=configs/fast/active_grid_nt.yaml
  case $arm in
    motion) extra=("${motion[@]}") ;;
    explore) extra=(-t warm_start.expert_camera=explore) ;;
    none) extra=(-t warm_start.iterations=0) ;;
    static|active_grid) scenario=configs/fast/$arm.yaml extra=("${motion[@]}") ;;
    nt[0-9]*) extra=("${motion[@]}" --set "rewards.info_gain.scale=${arm#nt}") ;;
    *) echo "camera_study.sh: unknown arm '$arm' (motion, explore, none, static, active_grid or nt<scale>)" >&2
       exit 2 ;;
  esac
  run=runs/ws_$arm
  resume=() done=0
  if [[ -f $run/checkpoint_latest.pt ]]; then
    resume=(--resume)
    done=$(tail -n 1 "$run/metrics.csv" | cut -d, -f1)
  fi
  echo "== $arm: $scenario, $run, $done of $iterations iterations done"
  if (( done < iterations )); then
    nice build/bin/apnav train "$scenario" "${common[@]}" "${extra[@]}" --out "$run" "${resume[@]}" \
      --iterations $((iterations - done)) -q
  fi
  policy=$(printf '%s/snapshots/policy_%06d.pt' "$run" "$iterations")
  out=runs/ws_${arm}_eval
  resume=()
  [[ -f $out/eval.json ]] && resume=(--resume)
  nice build/bin/apnav eval --scenarios "$scenario" "${episode[@]}" \
    --set "policy={plugin: apnav.policy.actor_critic, model: $PWD/$policy}" --obstacles 30 \
    --episodes 1000 --seed 0 --pictures 4 --no-progress --out "$out" "${resume[@]}"
done
