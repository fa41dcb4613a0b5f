#!/usr/bin/env bash
# The paper's mesh-world experiments (issue 22 item 6) with the Table I campaign's policies
# (configs/table1/, models/table1/):
#   station_hall: Active+Grid against Active+Grid+n_t from the hall's fixed start to its goal 42.3 m
#                 away on the far platform (the paper: 5 runs each, ~47.5 % against ~61 % explored);
#   t_corridor:   Active+Grid+n_t against Static+FOV (the paper's real-world T-corridor).
# EPISODES runs per policy and world (default 100) from the world's one start and goal, each under its
# own noise (episode k's seed: depth noise, odometry drift, disturbances), success on arrival (the
# paper's rule) within WORLD_TIMEOUT seconds (default 90). Needs the policies' files: a variant the
# campaign has not trained yet is refused, naming its model. Resumable (apnav eval --resume).
#   [EPISODES=100] [WORLD_TIMEOUT=90] scripts/mesh_worlds.sh [station_hall|t_corridor ...]
# Products: runs/mesh_worlds/WORLD/ (summary.json, episodes.csv, table.md, pictures/), and, to commit,
# docs/results/mesh_worlds/WORLD.json (the summary) and WORLD_VARIANT.png (each policy's first run);
# `python3 scripts/mesh_worlds_table.py` prints the table of docs/RESULTS.md from them.
set -euo pipefail
cd "$(dirname "$0")/.."
episodes=${EPISODES:-100}
timeout=${WORLD_TIMEOUT:-90}
worlds=("$@")
(( ${#worlds[@]} )) || worlds=(station_hall t_corridor)
[[ -x build/bin/apnav ]] || bash scripts/build.sh
export OMP_WAIT_POLICY=PASSIVE
mkdir -p runs/mesh_worlds docs/results/mesh_worlds
for world in "${worlds[@]}"; do
  case $world in
    station_hall) variants=active_grid,active_grid_nt ;;
    t_corridor) variants=active_grid_nt,static_fov ;;
    *) echo "mesh_worlds.sh: '$world': expected station_hall or t_corridor" >&2; exit 2 ;;
  esac
  out=runs/mesh_worlds/$world
  resume=()
  [[ -f $out/eval.json ]] && resume=(--resume)
  echo "== $(date +%H:%M) $world: $variants, $episodes runs each ($out)"
  # --obstacles 0: the corridor column every evaluation has is the empty one, the cheapest.
  nice build/bin/apnav eval --scenarios "$variants" --worlds "$world" --obstacles 0 --set env.success_rule=reach \
    --world-timeout "$timeout" --episodes "$episodes" --seed 0 --pictures 1 --no-progress --out "$out" "${resume[@]}"
  cp "$out/summary.json" "docs/results/mesh_worlds/$world.json"
  for v in ${variants//,/ }; do
    cp "$out/pictures/${v}_${world}_ep0000.png" "docs/results/mesh_worlds/${world}_$v.png"
  done
done
python3 scripts/mesh_worlds_table.py
