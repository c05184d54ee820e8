#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a
# bounded time on a scratch copy of its seed corpus in fuzz/corpus/.
#   scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 60)
#   TARGETS=fuzz_frame_source scripts/fuzz.sh 600   (one target)
# A crash stops the script with the fuzzer's report; save the crashing input
# into fuzz/corpus/<target>/ and add a regression test for it.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
BUILD_DIR=${BUILD_DIR:-build-fuzz}
CXX=clang++ cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAEROSTACK_FUZZ=ON \
  -DAEROSTACK_BUILD_TESTS=OFF -DAEROSTACK_BUILD_BENCH=OFF > /dev/null
targets=(${TARGETS:-fuzz_ground_truth fuzz_config fuzz_detector_model fuzz_frame_source})
cmake --build "$BUILD_DIR" --target "${targets[@]}" -j "$(nproc)"
for t in "${targets[@]}"; do
  corpus_name=${t#fuzz_}
  work=$(mktemp -d)
  cp -r "fuzz/corpus/$corpus_name/." "$work/"
  echo "fuzz: $t for ${SECONDS_PER_TARGET} s"
  "$BUILD_DIR/fuzz/$t" -max_total_time="$SECONDS_PER_TARGET" -print_final_stats=1 \
    -artifact_prefix="$BUILD_DIR/$t-" "$work" 2>&1 | grep -E "stat::number_of_executed_units|Done|ERROR|SUMMARY" || true
  # libFuzzer exits non-zero on a crash; re-check for artifacts.
  if ls "$BUILD_DIR/$t-"crash-* "$BUILD_DIR/$t-"leak-* "$BUILD_DIR/$t-"timeout-* > /dev/null 2>&1; then
    echo "fuzz: $t found a failing input: $(ls "$BUILD_DIR/$t-"*-*)"
    exit 1
  fi
  rm -rf "$work"
done
echo "fuzz: all targets ran without findings"
