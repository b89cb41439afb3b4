#!/usr/bin/env bash
# libFuzzer over the scenario loader and the sweep-spec reader for a bounded time, in its own build
# folder (clang). Run by ctest in the main build (test Fuzz.ScenarioLoaderAndSweepSpec, label
# `fuzz`); by hand: bash scripts/fuzz.sh build/fuzz 30   (seconds per target)
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$src/build/fuzz}"
seconds="${2:-30}"
jobs="${FLOCKBOX_JOBS:-2}"
cxx="$(command -v clang++ || command -v clang++-14)"
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

cmake -S "$src" -B "$bin" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_CXX_COMPILER="$cxx" -DBUILD_TESTING=OFF -DFLOCKBOX_FUZZ=ON -DFLOCKBOX_PYTHON=OFF "${launcher[@]}" >/dev/null
cmake --build "$bin" -j"$jobs" --target fuzz_scenario_loader fuzz_sweep_spec

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$src/cmake/lsan.supp"
cd "$src"  # relative "base" paths in sweep specs resolve from here
for target in fuzz_scenario_loader fuzz_sweep_spec; do
  # A fresh working corpus seeded from the shipped files and the hand-written bad inputs: the
  # fuzzer adds to it, the repository's corpus stays as committed.
  corpus="$bin/corpus-$target"
  rm -rf "$corpus" && mkdir -p "$corpus"
  if [ "$target" = fuzz_scenario_loader ]; then
    find assets/scenarios -name '*.json' -exec cp {} "$corpus/" \;
    cp fuzz/corpus/scenario_*.json "$corpus/"
  else
    cp assets/sweeps/*.json fuzz/corpus/sweep_*.json "$corpus/"
  fi
  echo "fuzz: $target for ${seconds} s from $(ls "$corpus" | wc -l) seed inputs"
  "$bin/fuzz/$target" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$bin/$target-" -print_final_stats=1 "$corpus" 2>&1 | tail -n 40
done
