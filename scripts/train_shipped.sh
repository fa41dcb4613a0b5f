#!/usr/bin/env bash
# Reproduces a shipped policy (models/MANIFEST.md), resumable: run this script again after an
# interruption. Copies the run's policy to models/. Extra arguments go to `apnav train`
# (e.g. --iterations 113).
#   tuned:                  models/policy_active_grid_nt_fast_tuned.pt, the previous shipped policy
#                           (configs/shipped/active_grid_nt_fast_tuned.yaml), in two
#                           stages: runs/train_agnt_prox_ref (the large-batch recipe with the
#                           reference's proximity override) to 1,204,224 env steps, then
#                           runs/tune_prox_ref_lowlr from its last checkpoint (--init) with the
#                           learning rate capped at 1.5e-4, 499,712 env steps
#   reference_episode:      models/policy_active_grid_nt_fast_reference_episode.pt, the policy for the
#                           reference's 15.1 s episode, from the shipped policy in three more stages:
#                           runs/tune7_bootfix (the fixed success bootstrap, 10 s episodes) to
#                           2,531,328 env steps; runs/tune8_t151 (15.1 s episodes) from its policy to
#                           1,638,400; runs/tune9_t151_lr5e-5 from that at the learning rate 5e-5 to
#                           983,040; with snapshots for scripts/snapshot_curve.sh
#   reference_episode_averaged: models/policy_active_grid_nt_fast_reference_episode_averaged.pt, the
#                           policy for the reference's episode from one run from nothing
#                           (runs/ref_episode_floor: DAgger, then RL under the 15.1 s episode with an
#                           action-std floor) to 7,864,320 env steps; the mean of its snapshots
#                           1120-1920 (apnav policy average)
#   paper_protocol:         not shipped (docs/LEARNING.md, "Under the paper's episode"): the shipped
#                           policy fine-tuned under the paper's episode (10 s, success on arrival;
#                           runs/paper_protocol) with arrivals bootstrapped (ppo.bootstrap:
#                           time_limit_and_arrival), with snapshots for scripts/snapshot_curve.sh;
#                           no snapshot beat the policy it started from
#   paper_protocol_active:  not shipped: the same for the Table I campaign's Active+Grid+n_t
#                           (models/table1/policy_active_grid_nt_seed0.pt, whose warm start imitated
#                           the motion only and whose camera looks off its path) under the campaign's
#                           rewards with n_t at the authors' scale and no action-std floor,
#                           time-outs not bootstrapped (runs/paper_protocol_active)
#   paper_protocol_scratch: not shipped (60.2 % at 30 obstacles): Active+Grid+n_t from nothing under the paper's episode with
#                           the campaign's recipe (motion-only DAgger, its rewards) but n_t at the
#                           authors' scale, no action-std floor and arrivals bootstrapped
#                           (runs/paper_protocol_scratch)
#   paper_protocol_floor:   models/policy_active_grid_nt_fast_paper_protocol.pt, the shipped policy until
#                           2026-12-25, now the headline's Active+Grid+n_t at its controls' budget
#                           (configs/shipped/active_grid_nt_fast_paper_protocol.yaml): Active+Grid+n_t
#                           from nothing under the paper's episode with reference_episode_averaged's
#                           recipe (its DAgger, crash penalty, rate cap and action-std floor), arrivals
#                           bootstrapped, one ray per endpoint voxel while training, as two data-parallel
#                           ranks (64 envs each: the same global batch) to 7,864,320 env steps
#                           (runs/paper_protocol_floor); the mean of its snapshots 1280-1920
#   paper_protocol_floor_motion: not shipped: paper_protocol_floor with the warm start imitating the
#                           motion outputs only (the camera's left to RL; issue 20 item 3 at the full budget)
#                           (runs/paper_protocol_floor_motion)
#   paper_protocol_floor_projected (or no argument): models/policy_active_grid_nt_fast_paper_protocol_full_budget.pt,
#                           the shipped policy since 2026-12-25 (configs/shipped/active_grid_nt_fast.yaml):
#                           paper_protocol_floor with the maps' free space found by projection while
#                           training (configs/train/active_grid_nt_fast_projected.yaml) and run on to the
#                           paper's budget (20,643,840 env steps, 5,040 iterations); the mean of its
#                           snapshots 4400-5040 (the rule fixed in docs/LEARNING.md before they existed)
#                           (runs/paper_protocol_floor_projected)
#   paper_protocol_floor_projected_static, paper_protocol_floor_projected_active_grid: not shipped: its
#                           controls, the same recipe, budget and snapshot mean for the fast setup's
#                           Static and Active+Grid (runs/paper_protocol_floor_projected_static, ..._active_grid)
#   paper_protocol_floor_static, paper_protocol_floor_active_grid: not shipped: issue 20's controls,
#                           paper_protocol_floor's recipe, budget, ranks and snapshot mean for the
#                           Static variant (camera fixed, no grid, no n_t: configs/fast/static.yaml)
#                           and Active+Grid (no n_t: configs/fast/active_grid.yaml)
#                           (runs/paper_protocol_floor_static, runs/paper_protocol_floor_active_grid)
#   large_batch:            models/policy_active_grid_nt_fast_large_batch.pt, the previous one (runs/train_agnt_fast_lb)
#   fast:                   models/policy_active_grid_nt_fast.pt, the one before (runs/train_agnt_fast)
#   first:                  models/policy_active_grid_nt.pt, the first trained policy (runs/train_agnt)
set -euo pipefail
cd "$(dirname "$0")/.."
which=paper_protocol_floor_projected
if [[ "${1:-}" =~ ^(tuned|reference_episode|reference_episode_averaged|paper_protocol|paper_protocol_active|paper_protocol_scratch|paper_protocol_floor|paper_protocol_floor_motion|paper_protocol_floor_projected|paper_protocol_floor_projected_static|paper_protocol_floor_projected_active_grid|paper_protocol_floor_static|paper_protocol_floor_active_grid|large_batch|fast|first)$ ]]; then which=$1; shift; fi
sets=(--set 'policy=~')
pick=policy_best.pt
average=()  # snapshot iterations whose mean is the policy (empty: the file $pick as it is)
# The Table I campaign's rewards (scripts/table1.sh) with n_t at the authors' scale, for the stages
# under the paper's episode (the campaign's 2000 paid looking around more than arriving within 10 s).
campaign_rewards=(--set rewards.proximity.form=reference --set rewards.collision.crash_penalty=-100
                  --set rewards.info_gain.form=reference --set rewards.info_gain.map=reference
                  --set rewards.info_gain.scale=100)
launch=()  # the recipes run as one process unless one says otherwise
train_run() {  # scenario, train config, run directory, then more apnav train arguments
  local scenario=$1 train=$2 run=$3
  shift 3
  local resume=()
  [[ -f $run/checkpoint_latest.pt ]] && resume=(--resume)
  "${launch[@]}" build/bin/apnav train "$scenario" "${sets[@]}" --config "$train" --out "$run" "${resume[@]}" "$@"
}
bash scripts/build.sh
case $which in
  tuned)
    # The reference's success rule and proximity override while training (docs/LEARNING.md).
    sets+=(--set env.success_rule=at_timeout --set rewards.proximity.form=reference)
    scenario=configs/shipped/active_grid_nt_fast.yaml
    train_run "$scenario" configs/train/active_grid_nt_fast_large_batch.yaml runs/train_agnt_prox_ref -t env_steps=1204224 "$@"
    train=configs/train/active_grid_nt_fast_tune.yaml run=runs/tune_prox_ref_lowlr model=models/policy_active_grid_nt_fast_tuned.pt
    sets+=(--init runs/train_agnt_prox_ref/checkpoint_latest.pt)  # ignored when the second stage resumes
    pick=policy.pt  # the network of the last iteration (122), which was also its best window
    set -- -t env_steps=499712 "$@" ;;
  reference_episode)
    # Every stage with the shipped policy's settings; a new critic target learns alone for 20 iterations.
    sets+=(--set env.success_rule=at_timeout --set rewards.proximity.form=reference)
    scenario=configs/shipped/active_grid_nt_fast.yaml train=configs/train/active_grid_nt_fast_tune.yaml
    train_run "$scenario" "$train" runs/tune7_bootfix --init models/policy_active_grid_nt_fast_tuned.pt \
      -t warm_start.critic_iterations=20 -t env_steps=2531328 "$@"
    sets+=(--set env.episode_timeout_s=15.1)  # the reference's episode (fragments/reference_episode.yaml)
    train_run "$scenario" "$train" runs/tune8_t151 --init runs/tune7_bootfix/policy.pt \
      -t warm_start.critic_iterations=20 -t env_steps=1638400 --snapshots 40 "$@"
    sets+=(--init runs/tune8_t151/policy.pt)  # iteration 400's network
    run=runs/tune9_t151_lr5e-5 model=models/policy_active_grid_nt_fast_reference_episode.pt pick=policy.pt
    set -- -t ppo.learning_rate=5e-5 -t ppo.lr_max=5e-5 -t env_steps=983040 --snapshots 40 "$@" ;;
  reference_episode_averaged)
    # From nothing: the large-batch recipe's DAgger, then RL in the reference's episode with a 50 times
    # larger crash penalty, the rate capped at 1.5e-4 and the action std held at 0.25 or more.
    sets+=(--set env.success_rule=at_timeout --set rewards.proximity.form=reference
           --set env.episode_timeout_s=15.1 --set rewards.collision.crash_penalty=-100)
    scenario=configs/shipped/active_grid_nt_fast.yaml train=configs/train/active_grid_nt_fast_large_batch.yaml
    run=runs/ref_episode_floor model=models/policy_active_grid_nt_fast_reference_episode_averaged.pt
    average=(1120 1280 1440 1600 1760 1920)
    set -- -t ppo.lr_max=1.5e-4 -t ppo.min_action_std=0.25 -t env_steps=7864320 --snapshots 80 "$@" ;;
  paper_protocol)
    # The paper's episode is the scenario's own (10 s, env.success_rule: reach). Without the arrival's
    # bootstrap its reward pays hovering outside the goal more than arriving (docs/LEARNING.md); a new
    # critic target learns alone for 20 iterations.
    sets+=(--set rewards.proximity.form=reference --init models/policy_active_grid_nt_fast_tuned.pt)
    scenario=configs/shipped/active_grid_nt_fast.yaml train=configs/train/active_grid_nt_fast_tune.yaml
    run=runs/paper_protocol model= pick=policy.pt
    set -- -t ppo.bootstrap=time_limit_and_arrival -t warm_start.critic_iterations=20 -t env_steps=1228800 --snapshots 40 "$@" ;;
  paper_protocol_active)
    # The campaign's rewards (scripts/table1.sh) without its action-std floor in the paper's episode, 128 envs
    # in one process (the campaign's two ranks of 64: the same global batch), but n_t at the authors'
    # scale (100): at the campaign's 2000 looking around paid more than arriving within 10 s (time-outs
    # 66 -> 70-80 % in 80-100 iterations, whether time-outs were bootstrapped or not; docs/LEARNING.md).
    # A time-out ends the return (ppo.bootstrap: goal): the 10 s limit is the task's. With the floor
    # (0.25) the sampled flight timed out in two thirds of the episodes (runs/paper_protocol_active_nt100).
    sets+=("${campaign_rewards[@]}" --init models/table1/policy_active_grid_nt_seed0.pt)
    scenario=configs/fast/active_grid_nt.yaml train=configs/train/active_grid_nt_fast_tune.yaml
    run=runs/paper_protocol_active model= pick=policy.pt
    set -- -t ppo.bootstrap=goal -t warm_start.critic_iterations=20 -t env_steps=819200 --snapshots 40 "$@" ;;
  paper_protocol_scratch)
    # The fine-tunes of a policy trained for another episode did not learn the 10 s one
    # (docs/LEARNING.md, "Under the paper's episode"): here the whole campaign recipe runs under it.
    sets+=("${campaign_rewards[@]}")
    scenario=configs/fast/active_grid_nt.yaml train=configs/train/active_grid_nt_fast_large_batch.yaml
    run=runs/paper_protocol_scratch model= pick=policy.pt
    set -- -t ppo.lr_max=1.5e-4 -t warm_start.imitate=motion -t ppo.bootstrap=time_limit_and_arrival \
      -t env_steps=1228800 --snapshots 40 "$@" ;;
  paper_protocol_floor|paper_protocol_floor_motion|paper_protocol_floor_projected|paper_protocol_floor_projected_static|paper_protocol_floor_projected_active_grid|paper_protocol_floor_static|paper_protocol_floor_active_grid)
    # reference_episode_averaged's recipe under the paper's own episode (the scenario's: 10 s,
    # success on arrival), whose arrivals must be bootstrapped (docs/LEARNING.md, "Under the
    # paper's episode"); the lighter training maps and two ranks for speed (docs/PERFORMANCE.md).
    # The controls differ in their variant alone (the fast setup's Static and Active+Grid).
    sets+=(--set rewards.proximity.form=reference --set rewards.collision.crash_penalty=-100)
    scenario=configs/shipped/active_grid_nt_fast.yaml train=configs/train/active_grid_nt_fast_one_ray_per_voxel.yaml
    run=runs/$which model=models/policy_active_grid_nt_fast_paper_protocol.pt
    average=(1280 1360 1440 1520 1600 1680 1760 1840 1920)  # the plateau of its curve (docs/LEARNING.md)
    case $which in
      paper_protocol_floor_static) scenario=configs/fast/static.yaml model= ;;
      paper_protocol_floor_active_grid) scenario=configs/fast/active_grid.yaml model= ;;
      paper_protocol_floor_motion) model= ; set -- -t warm_start.imitate=motion "$@" ;;
      paper_protocol_floor_projected*) train=configs/train/active_grid_nt_fast_projected.yaml
        model=models/policy_active_grid_nt_fast_paper_protocol_full_budget.pt
        [[ $which == *_static ]] && scenario=configs/fast/static.yaml model=
        [[ $which == *_active_grid ]] && scenario=configs/fast/active_grid.yaml model=
        average=($(seq 4400 80 5040))  # the last 640 iterations: the rule fixed in docs/LEARNING.md
        set -- -t env_steps=20643840 "$@" ;;  # after the common -t env_steps below: this one holds
    esac
    command -v mpirun > /dev/null || { echo "train_shipped.sh: $which runs as two MPI ranks: install openmpi-bin" >&2; exit 2; }
    [[ $(id -u) == 0 ]] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    export OMP_WAIT_POLICY=PASSIVE
    launch=(mpirun --bind-to none -np 2)
    set -- -t num_envs=64 -t ppo.lr_max=1.5e-4 -t ppo.min_action_std=0.25 -t ppo.bootstrap=time_limit_and_arrival \
      -t env_steps=7864320 --snapshots 80 "$@" ;;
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
train_run "$scenario" "$train" "$run" "$@"
if (( ${#average[@]} > 0 )); then
  snapshots=()
  for i in "${average[@]}"; do snapshots+=("$(printf '%s/snapshots/policy_%06d.pt' "$run" "$i")"); done
  build/bin/apnav policy average "${snapshots[@]}" --out "$run/policy_averaged.pt"
  pick=policy_averaged.pt
fi
if [[ -z $model ]]; then
  echo "$run/$pick: not shipped (docs/LEARNING.md)"
  exit 0
fi
cp "$run/$pick" "$model"
echo "$model <- $run/$pick"
