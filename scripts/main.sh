#!/usr/bin/env bash
# The main job of the README: build, then run the default scenario and print what happened.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
# Evaluation of the shipped policy (models/policy_active_grid_nt_fast_tuned.pt, Active+Grid+n_t) on the default
# scenario, the paper's 30-obstacle corridor, and on the same episodes under the reference
# implementation's 15.1 s episode with the policy trained for it
# (models/policy_active_grid_nt_fast_reference_episode_averaged.pt); prints table.md.
rm -rf runs/main
build/bin/apnav eval --scenarios configs/shipped/active_grid_nt_fast.yaml,configs/shipped/active_grid_nt_fast_reference_episode.yaml \
  --obstacles 30 --episodes 64 --seed 0 --out runs/main
