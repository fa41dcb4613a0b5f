#!/usr/bin/env bash
# The main job of the README: build, then run the default scenario and print what happened.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
echo "== default scenario (30-obstacle corridor), privileged expert, 48 seeded episodes =="
build/bin/apnav run configs/base.yaml --policy expert --episodes 48 --envs 16 --steps 100000 --out runs/main
