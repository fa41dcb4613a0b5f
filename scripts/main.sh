#!/usr/bin/env bash
# The main job of the README: build, then evaluate and print what happened.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
rm -rf runs/main
# 1. The headline: Static (camera fixed, no grid, no n_t), Active+Grid (no n_t) and Active+Grid+n_t,
#    trained by the same recipe at the same budget, 7.86 M env steps (scripts/train_shipped.sh
#    paper_protocol_floor, paper_protocol_floor_static and paper_protocol_floor_active_grid,
#    models/MANIFEST.md), on the same 128 episodes at 30 obstacles under
#    the paper's protocol (10 s, success on arrival): success, crash, both exploration measures, where
#    the camera looks.
build/bin/apnav eval --scenarios configs/shipped/static_fast_paper_protocol.yaml,configs/shipped/active_grid_fast_paper_protocol.yaml,configs/shipped/active_grid_nt_fast_paper_protocol.yaml \
  --obstacles 30 --episodes 128 --seed 0 --out runs/main/headline
# 2. The shipped policy (models/policy_active_grid_nt_fast_paper_protocol_full_budget.pt, Active+Grid+n_t,
#    trained under the paper's protocol to the paper's budget, 20.6 M env steps) on the default scenario, the paper's 30-obstacle corridor and episode
#    (10 s, success on arrival), and on the same
#    episodes under the reference implementation's 15.1 s episode with the policy trained for it
#    (models/policy_active_grid_nt_fast_reference_episode_averaged.pt).
build/bin/apnav eval --scenarios configs/shipped/active_grid_nt_fast.yaml,configs/shipped/active_grid_nt_fast_reference_episode.yaml \
  --obstacles 30 --episodes 64 --seed 0 --out runs/main/shipped
