#!/usr/bin/env bash
# The test suite under sanitizers (issue 23):
#   asan: AddressSanitizer + UndefinedBehaviorSanitizer, the whole suite (build-asan/)
#   asan-core: the same over everything that needs no LibTorch (build-asan-core/, configured without
#         it: parsers, robot and worlds, physics, perception, task, eval, plugins, CLI, DDS); the
#         subset scripts/test.sh (and so CI) runs (docs/LIMITS.md: why not the whole suite)
#   tsan: ThreadSanitizer, the threaded tests: thread pool, vectorised envs, eval, APPO, nodes (build-tsan/)
#   scripts/sanitize.sh [asan|asan-core|tsan ...]        (default: asan tsan)
# LibTorch, OpenBLAS and the other Debian libraries are not instrumented; the suppressions in
# scripts/sanitizers/ name the reports that come from inside them, each with its reason.
set -euo pipefail
cd "$(dirname "$0")/.."
modes=("$@")
(( ${#modes[@]} )) || modes=(asan tsan)
bash scripts/install-deps.sh > /dev/null
here=$PWD/scripts/sanitizers
status=0
for m in "${modes[@]}"; do
  case $m in
    asan|asan-core) flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
          filter="" ;;
    tsan) flags="-fsanitize=thread -fno-omit-frame-pointer"
          # The tests whose code runs on more than one thread.
          filter="ThreadPool|VecEnv|Eval|Appo|APPO|Train|Node|Dds|Parallel|Threads" ;;
    *) echo "sanitize.sh: unknown mode '$m' (asan, asan-core or tsan)" >&2; exit 2 ;;
  esac
  dir=build-$m
  extra=()
  # CI's subset: -O1 and line tables only halve the compile time (reports keep their file:line).
  [[ $m == asan-core ]] && extra=(-DCMAKE_DISABLE_FIND_PACKAGE_Torch=ON
                                  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG")
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAPNAV_BUILD_BENCH=OFF "${extra[@]}" \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
    -DCMAKE_SHARED_LINKER_FLAGS="$flags" -DCMAKE_CXX_COMPILER_LAUNCHER=ccache > /dev/null
  cmake --build "$dir" -j "$(nproc)"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:detect_odr_violation=0"
  export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$here/ubsan.supp"
  export TSAN_OPTIONS="suppressions=$here/tsan.supp:halt_on_error=1:second_deadlock_stack=1"
  echo "== $m: ctest${filter:+ -R '$filter'}"
  if ! (cd "$dir" && ctest --output-on-failure -j "$(nproc)" ${filter:+-R "$filter"} > "ctest.log" 2>&1); then
    echo "sanitize.sh: $m: failures (build-$m/ctest.log):"
    grep -E "Failed|\*\*\*|SUMMARY" "$dir/ctest.log" | head -20
    status=1
  else
    tail -3 "$dir/ctest.log"
  fi
done
exit $status
