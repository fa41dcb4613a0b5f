#!/usr/bin/env bash
# The Table I campaign (issue 22): every variant of the paper's ablation trained by one recipe at one
# budget, seed by seed, each evaluated on the same 1,000 fresh episodes at 0/10/20/30 obstacles.
# Resumable at every step: run it again after an interruption; a finished training or evaluation is
# skipped, an interrupted one continues from its checkpoint (apnav train/eval --resume).
#   [RANKS=2] [ITERATIONS=200] [EPISODES=1000] [NT_SCALE=2000] scripts/table1.sh [VARIANT[@SEED] ...]
# Default: the nine variants at seed 0, Static and Active+Grid+n_t at seeds 1 and 2, then
# Active+Grid+n_t with the DCE latent (active_grid_nt_dce).
# The recipe is the camera study's (docs/LEARNING.md, scripts/camera_study.sh, arm `motion`): the fast
# setup (configs/fast/VARIANT.yaml), the reference's 15.1 s episode with success at the time limit,
# the reference's proximity form, crash penalty -100, n_t (where the variant has it) on the authors'
# map at 20 times their scale (NT_SCALE, below), the learning rate capped at 1.5e-4, the action-std
# floor 0.25, 60 DAgger iterations imitating the expert's motion only (the camera, where the variant moves it, is the student's own;
# the student observes and acts under its variant's constraints throughout), then PPO; 128 envs x 32
# steps per iteration in all (RANKS data-parallel ranks of 128 / RANKS envs each), stopped after
# ITERATIONS iterations (default 200: 819,200 env steps; the run is set up for 1,228,800).
# Products (small, to commit): models/table1/policy_VARIANT_seedS.pt (the snapshot of the last
# iteration), models/table1/MANIFEST.md (one entry per file), docs/results/table1/VARIANT_seedS.json
# (the evaluation's summary.json); runs/table1/ holds the run directories (not committed).
set -euo pipefail
cd "$(dirname "$0")/.."
ranks=${RANKS:-2}
iterations=${ITERATIONS:-200}
episodes=${EPISODES:-1000}
budget=1228800
arms=("$@")
# Active+Grid and Active+Grid+n_t before Active+Grid+FOV: the pair that measures n_t lands first.
# The DCE row last: its camera is 240 x 135 and its encoder a network, so it takes about twice as long.
(( ${#arms[@]} )) || arms=(static static_fov static_grid static_grid_fov active active_fov active_grid active_grid_nt
                         active_grid_fov static@1 active_grid_nt@1 static@2 active_grid_nt@2 active_grid_nt_dce)
(( 128 % ranks == 0 )) || { echo "table1.sh: RANKS ($ranks) must divide the 128 envs" >&2; exit 2; }
[[ -x build/bin/apnav ]] || bash scripts/build.sh
export OMP_WAIT_POLICY=PASSIVE
# Below everything else on the machine: the scheduler shares the CPU between sessions (autogroups)
# whatever their nice values, so a background campaign would otherwise take half from a build.
echo 19 > /proc/self/autogroup 2>/dev/null || true
launch=()
if (( ranks > 1 )); then
  command -v mpirun > /dev/null || { echo "table1.sh: RANKS=$ranks needs mpirun (openmpi-bin)" >&2; exit 2; }
  [[ $(id -u) == 0 ]] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  launch=(mpirun --bind-to none -np "$ranks")
fi
episode=(--set env.success_rule=at_timeout --set env.episode_timeout_s=15.1)
# n_t's scale, where the variant has n_t (it changes nothing in the others): 2000, 20 times the
# authors' 100, the best of 100 / 500 / 2000 in the camera study (docs/LEARNING.md, "The scale of
# n_t"). The variants trained before this line was added have no n_t, so it is theirs too.
nt_scale=${NT_SCALE:-2000}
common=(--set 'policy=~' "${episode[@]}" --set rewards.proximity.form=reference
        --set rewards.collision.crash_penalty=-100
        --set rewards.info_gain.form=reference --set rewards.info_gain.map=reference --set "rewards.info_gain.scale=$nt_scale"
        --config configs/train/active_grid_nt_fast_large_batch.yaml -t num_envs=$((128 / ranks))
        -t ppo.lr_max=1.5e-4 -t ppo.min_action_std=0.25 -t "env_steps=$budget" -t warm_start.imitate=motion
        --snapshots $(( iterations % 50 == 0 ? 50 : iterations )))
mkdir -p runs/table1 models/table1 docs/results/table1
for arm in "${arms[@]}"; do
  variant=${arm%@*} seed=0
  [[ $arm == *@* ]] && seed=${arm#*@}
  scenario=configs/fast/$variant.yaml
  [[ -f $scenario ]] || { echo "table1.sh: $scenario: no such variant" >&2; exit 2; }
  name=${variant}_seed$seed
  run=runs/table1/$name
  model=models/table1/policy_$name.pt
  summary=docs/results/table1/$name.json
  if [[ ! -f $model ]]; then
    resume=() done=0
    if [[ -f $run/checkpoint_latest.pt ]]; then
      resume=(--resume)
      done=$(tail -n 1 "$run/metrics.csv" | cut -d, -f1)
    fi
    echo "== $(date +%H:%M) $name: training, $done of $iterations iterations done ($run)"
    # The commit whose trainer ran (a run resumed in a later session keeps its first one).
    [[ -f $run.commit ]] || git rev-parse --short HEAD > "$run.commit"
    # Until the run has all its iterations: a run killed after an iteration's metrics row but before
    # its checkpoint resumes from the checkpoint (the row is dropped), one iteration short.
    for attempt in 1 2 3; do
      (( done < iterations )) || break
      nice "${launch[@]}" build/bin/apnav train "$scenario" "${common[@]}" -t "seed=$seed" --out "$run" "${resume[@]}" \
        --iterations $((iterations - done)) -q
      resume=(--resume)
      done=$(tail -n 1 "$run/metrics.csv" | cut -d, -f1)
    done
    snapshot=$(printf '%s/snapshots/policy_%06d.pt' "$run" "$iterations")
    cp "$snapshot" "$model.tmp" && mv "$model.tmp" "$model"
    last=$(tail -n 1 "$run/metrics.csv")
    {
      echo
      echo "## table1/policy_$name.pt — $variant, seed $seed"
      echo
      echo "- Command: \`RANKS=$ranks ITERATIONS=$iterations scripts/table1.sh $arm\`, i.e. \`${launch[*]} apnav train $scenario ${common[*]} -t seed=$seed --out $run --iterations $iterations\`; the snapshot of iteration $iterations."
      echo "- Commit: $(cat "$run.commit") (training started there)."
      echo "- Env steps: $(echo "$last" | cut -d, -f2); wall time $(echo "$last" | cut -d, -f3) s on $(nproc) cores ($ranks rank(s))."
      echo "- Training window at the end (last 100 episodes, sampled actions): success $(echo "$last" | cut -d, -f7), crash $(echo "$last" | cut -d, -f8)."
    } >> models/table1/MANIFEST.md
  fi
  out=runs/table1/${name}_eval
  if [[ ! -f $summary ]]; then
    resume=()
    [[ -f $out/eval.json ]] && resume=(--resume)
    echo "== $(date +%H:%M) $name: evaluating $episodes episodes at 0/10/20/30 obstacles ($out)"
    nice "${launch[@]}" build/bin/apnav eval --scenarios "$scenario" "${episode[@]}" \
      --set "policy={plugin: apnav.policy.actor_critic, model: $PWD/$model}" --obstacles 0,10,20,30 \
      --episodes "$episodes" --seed 0 --pictures 2 --no-progress --out "$out" "${resume[@]}"
    cp "$out/summary.json" "$summary.tmp" && mv "$summary.tmp" "$summary"
  fi
  echo "== $(date +%H:%M) $name: done ($model, $summary)"
done
python3 scripts/table1_table.py
