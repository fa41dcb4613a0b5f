#!/usr/bin/env bash
# Builds apnav's libFuzzer harnesses (fuzz/, clang with ASan and UBSan) into build-fuzz/ and runs
# each for SECONDS (default 60) on its committed seed corpus (fuzz/corpus/NAME) plus the corpus it
# grows (build-fuzz/corpus/NAME, not committed): memory limit 2 GB, 10 s per input, leaks checked.
# A finding stops the run with its input in build-fuzz/findings/; keep it as a regression test.
#   scripts/fuzz.sh [SECONDS] [NAME ...]      NAME: scenario urdf mesh policy ros_messages (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
[[ $# -gt 0 ]] && shift
names=("$@")
(( ${#names[@]} )) || names=(scenario urdf mesh policy ros_messages)
bash scripts/install-deps.sh > /dev/null
if ! command -v clang++ > /dev/null; then  # clang (with libFuzzer) is needed here only, not by the build
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  $SUDO apt-get update -q && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends clang
fi
cmake -S fuzz -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER_LAUNCHER=ccache > /dev/null
cmake --build build-fuzz -j "$(nproc)"
mkdir -p build-fuzz/findings
if [[ ! -f fuzz/corpus/policy/tiny_policy.pt ]]; then build-fuzz/make_policy_seeds fuzz/corpus/policy; fi
# Leaks are real findings; the one-time allocations of the libraries' static state are not.
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for n in "${names[@]}"; do
  [[ -x build-fuzz/fuzz_$n ]] || { echo "fuzz.sh: no harness '$n' (scenario urdf mesh policy ros_messages)" >&2; exit 2; }
  mkdir -p "build-fuzz/corpus/$n"
  echo "== fuzz_$n: $seconds s"
  if ! build-fuzz/fuzz_$n -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 \
       -print_final_stats=1 -artifact_prefix="build-fuzz/findings/$n-" "build-fuzz/corpus/$n" "fuzz/corpus/$n" \
       > "build-fuzz/fuzz_$n.log" 2>&1; then
    echo "fuzz_$n: FINDING (build-fuzz/fuzz_$n.log, input in build-fuzz/findings/)"
    grep -m 3 -E "ERROR|SUMMARY|runtime error" "build-fuzz/fuzz_$n.log" || true
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "build-fuzz/fuzz_$n.log" | tr '\n' ' '
    echo "cov: $(grep -o 'cov: [0-9]*' "build-fuzz/fuzz_$n.log" | tail -1)"
  fi
done
exit $status
