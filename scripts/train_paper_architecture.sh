#!/usr/bin/env bash
# The paper's architecture on the CPU, from nothing (issue 21 item 2; docs/LEARNING.md, "The paper's
# architecture as a recipe"): the shipped recipe, with the paper's networks in place of the fast
# setup's, in three resumable stages, each skipped when its product exists:
#   1. the depth encoder's dataset (apnav dce dataset, the data of models/dce_cpu_v1.pt);
#   2. the 270 x 480 Deep Collision Encoder (apnav dce train --architecture paper, Adam at its 3e-4),
#      its encoder alone (apnav dce encoder) -> $DCE;
#   3. the policy: Active+Grid+n_t on the full 240 x 135 camera, the DCE frozen in int8, the 3-D ResNet
#      grid encoder (configs/train/active_grid_nt_paper_architecture.yaml), the shipped recipe's rewards,
#      protocol and two MPI ranks -> $RUN/policy, then the mean of its last 640 iterations' snapshots.
# A killed run goes on with the same command (stages 2 and 3 resume from their checkpoints, stage 1
# starts over). More apnav train arguments after the command apply to stage 3.
#   bash scripts/train_paper_architecture.sh                        # the whole recipe
#   RUN=/tmp/pa DCE=/tmp/pa/dce.pt IMAGES=24 EPOCHS=1 ENV_STEPS=8192 \
#     bash scripts/train_paper_architecture.sh -t warm_start.iterations=1   # a two-iteration check of it all
# Environment: RUN (runs/paper_architecture), DCE (models/dce_paper_v1.pt), IMAGES (9000), EPOCHS (3),
# ENV_STEPS (20,643,840: the paper's budget and the shipped policy's, 5,040 iterations of 4,096 env steps;
# about 26 h on 2 Zen 5 cores: 20 min of DCE, 1.5 h of DAgger, 24 h of RL iterations at ~236 env steps/s,
# docs/PERFORMANCE.md).
set -euo pipefail
cd "$(dirname "$0")/.."
run=${RUN:-runs/paper_architecture}
dce=${DCE:-models/dce_paper_v1.pt}
images=${IMAGES:-9000}
epochs=${EPOCHS:-3}
env_steps=${ENV_STEPS:-20643840}
scenario=configs/variants/active_grid_nt.yaml
[[ $env_steps =~ ^[1-9][0-9]*$ ]] && (( env_steps % 4096 == 0 )) || { echo "train_paper_architecture.sh: ENV_STEPS=$env_steps: expected a positive multiple of 4096 (the env steps of one iteration: 2 ranks x 64 envs x 32 steps)" >&2; exit 2; }
command -v mpirun > /dev/null || { echo "train_paper_architecture.sh: stage 3 runs as two MPI ranks: install openmpi-bin" >&2; exit 2; }
bash scripts/build.sh
mkdir -p "$run"

if [[ ! -f $dce ]]; then
  data=$run/dce_data
  if [[ ! -f $data/meta.json ]]; then  # meta.json is written last: without it the dataset is partial
    rm -rf "$data"
    build/bin/apnav dce dataset "$scenario" --images "$images" --images-per-world 20 --voxel 0.1 --seed 1 \
      --worlds worlds/t_corridor.yaml,worlds/cluttered_corridor.yaml,worlds/station_hall.yaml --out "$data"
  fi
  dce_resume=()
  [[ -f $run/dce/checkpoint_latest.pt ]] && dce_resume=(--resume)  # written after every epoch
  build/bin/apnav dce train "$data" --architecture paper --out "$run/dce" --epochs "$epochs" --batch 32 --seed 0 \
    --threads 2 --kl-weight 0.5 "${dce_resume[@]}"
  build/bin/apnav dce encoder "$run/dce/dce_vae.pt" --out "$dce"  # the encoder alone: the decoder serves training only
fi

policy=$run/policy
resume=()
[[ -f $policy/checkpoint_latest.pt ]] && resume=(--resume)
[[ $(id -u) == 0 ]] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMP_WAIT_POLICY=PASSIVE  # read by libgomp before main (docs/PERFORMANCE.md)
mpirun --bind-to none -np 2 build/bin/apnav train "$scenario" --set 'policy=~' \
  --set "encoder={plugin: apnav.encoder.dce, weights: $dce, precision: int8}" \
  --set rewards.proximity.form=reference --set rewards.collision.crash_penalty=-100 \
  --config configs/train/active_grid_nt_paper_architecture.yaml --out "$policy" "${resume[@]}" \
  -t num_envs=64 -t ppo.lr_max=1.5e-4 -t ppo.min_action_std=0.25 -t ppo.bootstrap=time_limit_and_arrival \
  -t env_steps="$env_steps" --snapshots 80 "$@"

last=$((env_steps / 4096))
last=$((last - last % 80))
if (( last < 80 )) || [[ ! -f $policy/snapshots/$(printf 'policy_%06d.pt' "$last") ]]; then
  (( last < 80 )) && echo "$policy: a budget of $((env_steps / 4096)) iterations has no snapshot mean (snapshots every 80); $policy/policy.pt is the last policy"
  (( last >= 80 )) && echo "$policy: stopped before iteration $last (the budget's last snapshot); run the same command to go on"
  exit 0
fi
snapshots=()
first=$((last > 640 ? last - 640 : 80))
for ((i = first; i <= last; i += 80)); do snapshots+=("$(printf '%s/snapshots/policy_%06d.pt' "$policy" "$i")"); done
build/bin/apnav policy average "${snapshots[@]}" --out "$policy/policy_averaged.pt"
echo "$policy/policy_averaged.pt: evaluate with apnav eval --scenarios $scenario --set 'encoder={plugin: apnav.encoder.dce, weights: $dce, precision: int8}' --set policy.plugin=apnav.policy.actor_critic --set policy.model=$policy/policy_averaged.pt --obstacles 30 --episodes 1000"
