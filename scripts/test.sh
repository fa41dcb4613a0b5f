#!/usr/bin/env bash
# The test command of the README: install what is needed, build, run the whole GoogleTest suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
