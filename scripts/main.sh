#!/usr/bin/env bash
# The main job of the README: build, then run the default scenario and print what happened.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
echo "== default scenario, hover policy =="
build/bin/apnav run configs/base.yaml --policy hover --steps 100
echo
echo "== default scenario, random policy =="
build/bin/apnav run configs/base.yaml --policy random --steps 300
