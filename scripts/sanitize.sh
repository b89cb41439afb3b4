#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer), in its
# own build folder. Run by ctest in the main build (test Sanitize.AsanUbsanSuite, label `sanitize`),
# so the README's test command runs it; by hand: bash scripts/sanitize.sh build/asan
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$src/build/asan}"
jobs="${FLOCKBOX_JOBS:-2}"
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

start=$(date +%s)
# -O1 -g1: sanitizer builds are slow to compile; line tables are enough for the reports.
cmake -S "$src" -B "$bin" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DBUILD_TESTING=ON -DFLOCKBOX_SANITIZE=ON -DFLOCKBOX_PYTHON=OFF "${launcher[@]}" >/dev/null
cmake --build "$bin" -j"$jobs"
built=$(date +%s)

# Any report fails the test: UBSan halts, ASan aborts, LSan reports leaks except the suppressed
# third-party one (cmake/lsan.supp: OSMesaMakeCurrent keeps 640 bytes per context, by design).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$src/cmake/lsan.supp:print_suppressions=0"
# MPI: Open MPI's own allocations are not ours to fix and it forks under mpirun; Python: an ASan
# module cannot load into an uninstrumented interpreter. Both run in the main build only.
ctest --test-dir "$bin" --output-on-failure -j"$jobs" -LE "mpi|python"
echo "sanitize: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
