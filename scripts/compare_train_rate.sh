#!/usr/bin/env bash
# The training rate of two (or more) builds, measured in alternation so that the VM's drift over
# minutes falls on all of them alike (docs/PERFORMANCE.md): short runs of the shipped recipe with
# the lighter training maps, from a fresh network, no warm start; per run the mean over iterations
# 3-8 of metrics.csv's env steps/s and its collect and learn seconds per iteration.
#   scripts/compare_train_rate.sh ROUNDS RANKS BUILD_DIR[:TRAIN_CONFIG] [BUILD_DIR[:TRAIN_CONFIG] ...]
#   e.g. cp -a build /tmp/build-before; (change, rebuild); scripts/compare_train_rate.sh 3 2 build /tmp/build-before
# TRAIN_CONFIG (default configs/train/active_grid_nt_fast_one_ray_per_voxel.yaml) compares training
# settings with one build, e.g. build build:configs/train/active_grid_nt_fast_projected.yaml.
# Optional: ENVS (all ranks together, default 128), ITERATIONS (default 8; the mean is over 3 to the
# last), TRAIN_SETS (more `apnav train` arguments, e.g. the paper's grid encoder:
# TRAIN_SETS="-t network.grid_encoder=resnet3d -t network.grid_downsample=maxpool").
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { echo "usage: scripts/compare_train_rate.sh ROUNDS RANKS BUILD_DIR[:TRAIN_CONFIG] [BUILD_DIR[:TRAIN_CONFIG] ...]" >&2; exit 2; }
(( $# >= 3 )) || usage
rounds=$1 ranks=$2
shift 2
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "compare_train_rate.sh: ROUNDS must be a positive whole number, not '$rounds'" >&2; exit 2; }
envs=${ENVS:-128} iterations=${ITERATIONS:-8}
read -r -a train_sets <<< "${TRAIN_SETS:-}"
[[ $envs =~ ^[1-9][0-9]*$ ]] || { echo "compare_train_rate.sh: ENVS must be a positive whole number, not '$envs'" >&2; exit 2; }
[[ $iterations =~ ^[1-9][0-9]*$ ]] && (( iterations >= 3 )) ||
  { echo "compare_train_rate.sh: ITERATIONS must be 3 or more (the mean starts at iteration 3), not '$iterations'" >&2; exit 2; }
[[ $ranks =~ ^[1-9][0-9]*$ ]] && (( envs % ranks == 0 )) ||
  { echo "compare_train_rate.sh: RANKS must divide the $envs envs, not '$ranks'" >&2; exit 2; }
default_config=configs/train/active_grid_nt_fast_one_ray_per_voxel.yaml
for arg in "$@"; do
  b=${arg%%:*} c=${arg#*:}
  [[ $c == "$arg" ]] && c=$default_config
  [[ -x $b/bin/apnav ]] || { echo "compare_train_rate.sh: $b/bin/apnav: no apnav build there" >&2; exit 2; }
  [[ -f $c ]] || { echo "compare_train_rate.sh: $arg: no training config $c" >&2; exit 2; }
done
export OMP_WAIT_POLICY=PASSIVE
launch=()
if (( ranks > 1 )); then
  command -v mpirun > /dev/null || { echo "compare_train_rate.sh: RANKS=$ranks needs mpirun (openmpi-bin)" >&2; exit 2; }
  [[ $(id -u) == 0 ]] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  launch=(mpirun --bind-to none -np "$ranks")
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  for arg in "$@"; do
    b=${arg%%:*} c=${arg#*:}
    [[ $c == "$arg" ]] && c=$default_config
    out=$tmp/run
    rm -rf "$out"
    "${launch[@]}" "$b/bin/apnav" train configs/shipped/active_grid_nt_fast.yaml --set 'policy=~' \
      --config "$c" -t warm_start.iterations=0 \
      -t num_envs=$((envs / ranks)) -t checkpoint_every=1000 "${train_sets[@]}" --iterations "$iterations" -q --out "$out" > "$tmp/log" 2>&1 ||
      { cat "$tmp/log" >&2; exit 1; }
    awk -F, -v b="$arg" -v r="$r" -v last="$iterations" 'NR > 3 && NR <= last + 1 {n++; s += $4; c += $(NF-1); l += $NF}
      END {printf "%s, round %d: %.0f env steps/s (collect %.3f s, learn %.3f s per iteration)\n", b, r, s / n, c / n, l / n}' \
      "$out/metrics.csv"
  done
done
