#!/usr/bin/env bash
# The test command of the README: install what is needed, build, run the whole GoogleTest suite,
# then the suite's LibTorch-free part under AddressSanitizer + UBSan (scripts/sanitize.sh asan-core,
# its own build in build-asan-core/; APNAV_TEST_SANITIZE=0 leaves it out).
#
# The suite runs with the checkout's parent directory hidden (an empty tmpfs over it, the checkout
# bound back in, in a private mount namespace), so a test that reads a file outside the checkout
# fails here exactly as it would on a fresh clone with nothing beside it. Where mount namespaces are
# not allowed (no root, a locked-down container) it says so and runs the suite in place.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh

src=$(pwd -P)
parent=$(dirname "$src")

if [ "${APNAV_TEST_NO_ISOLATION:-0}" != 1 ] && [ "$parent" != / ] && [ "$(id -u)" -eq 0 ] &&
   unshare --mount --propagation private true 2>/dev/null; then
  echo "test.sh: running the suite with $parent hidden except $src"
  unshare --mount --propagation private bash -euo pipefail -c '
    src=$1 parent=$2
    hold=$(mktemp -d /run/apnav-checkout.XXXXXX 2>/dev/null || mktemp -d /mnt/apnav-checkout.XXXXXX)
    mount --bind "$src" "$hold"
    mount -t tmpfs apnav-isolation "$parent"
    mkdir -p "$src"
    mount --bind "$hold" "$src"
    cd "$src"
    ctest --test-dir build --output-on-failure -j "$(nproc)"' isolate "$src" "$parent"
else
  echo "test.sh: mount namespaces unavailable; the suite runs without hiding $parent"
  ctest --test-dir build --output-on-failure -j "$(nproc)"
fi
if [ "${APNAV_TEST_SANITIZE:-1}" = 1 ]; then
  bash scripts/sanitize.sh asan-core
fi
