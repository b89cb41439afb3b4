#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer), in its own
# build folder (docs/ARCHITECTURE.md, "Checking it").
#   bash scripts/sanitize.sh build/asan       the whole suite (by hand)
#   bash scripts/sanitize.sh build/asan ci    the CI set below: run by ctest in the main build (test
#                                             Sanitize.AsanUbsanSuite, label `sanitize`), so the README's
#                                             test command runs it
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$src/build/asan}"
mkdir -p "$bin" && bin="$(cd "$bin" && pwd)"  # absolute: the CI set runs each test from its own folder
mode="${2:-all}"
jobs="${FLOCKBOX_JOBS:-2}"
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

# The CI set: the executables whose code meets untrusted input (scenario loader, bounded JSON, the one
# JSON reader, sweep spec), runs the safety filters, the simulation loop and its run folder, and drives Box2D (world).
# The whole suite under ASan takes longer than CI's budget (docs/ARCHITECTURE.md has the numbers).
CI_TESTS=(scenario/test_scenario_loader scenario/test_json_input scenario/test_json_reader app/test_sweep_spec
          safety/test_flockbox_filter safety/test_paper_filter safety/test_dcbf_filter safety/test_si_barrier_filter
          safety/test_safety_stage safety/test_safety_filter_registry safety/test_obstacle_guard
          sim/test_simulation sim/test_run world/test_world)
# In the CI set, the statistical repeats of code the other tests already run (many random seeds or
# long closed loops: minutes each under ASan, no further code path) run in the main build only.
CI_SKIP="*Randomized*:FlockboxFilter.IsolatedAgentsMeetInsideTheBand:FlockboxFilter.NonQuadraticFieldIsDetectedInAffineMode:FlockboxFilter.DirectionalVariantsKeepTheBand:FlockboxFilter.GoalSeekingFlockDoesNotFreeze"

case "$mode" in
  all | ci) ;;
  *) echo "sanitize: unknown mode '$mode' (all or ci)" >&2; exit 2 ;;
esac

start=$(date +%s)
# -O1 -g1: sanitizer builds are slow to compile; line tables are enough for the reports.
cmake -S "$src" -B "$bin" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DBUILD_TESTING=ON -DFLOCKBOX_SANITIZE=ON -DFLOCKBOX_PYTHON=OFF "${launcher[@]}" >/dev/null
if [ "$mode" = ci ]; then
  targets=()
  for t in "${CI_TESTS[@]}"; do targets+=("$(basename "$t")"); done
  cmake --build "$bin" -j"$jobs" --target "${targets[@]}"
else
  cmake --build "$bin" -j"$jobs"
fi
built=$(date +%s)

# Any report fails the test: UBSan halts, ASan aborts, LSan reports leaks except the suppressed
# third-party one (cmake/lsan.supp: OSMesaMakeCurrent keeps 640 bytes per context, by design).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$src/cmake/lsan.supp:print_suppressions=0"
if [ "$mode" = ci ]; then
  # Each executable as ctest would run it (its folder, the same environment), $jobs at a time.
  export FLOCKBOX_SOURCE_DIR="$src" FLOCKBOX_BINARY_DIR="$bin"
  logs="$bin/sanitize-logs"
  rm -rf "$logs" && mkdir -p "$logs"
  run_one() {
    local t="$1" name t0 rc=0
    name="$(basename "$t")"
    t0=$(date +%s)
    (cd "$bin/tests/$(dirname "$t")" && "./$name" --gtest_filter="-$CI_SKIP" >"$logs/$name.log" 2>&1) || rc=$?
    echo "sanitize: $t $([ $rc -eq 0 ] && echo passed || echo "FAILED (exit $rc)") in $(( $(date +%s) - t0 )) s"
    if [ $rc -ne 0 ]; then tail -n 60 "$logs/$name.log"; return 1; fi
  }
  export -f run_one
  export bin logs CI_SKIP
  status=0
  printf '%s\n' "${CI_TESTS[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one {}' || status=1
  echo "sanitize: build $((built - start)) s, tests $(( $(date +%s) - built )) s (CI set: ${#CI_TESTS[@]} executables)"
  exit $status
fi
# MPI: Open MPI's own allocations are not ours to fix and it forks under mpirun; Python: an ASan
# module cannot load into an uninstrumented interpreter. Both run in the main build only.
ctest --test-dir "$bin" --output-on-failure -j"$jobs" -LE "mpi|python"
echo "sanitize: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
