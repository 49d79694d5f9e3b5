#!/usr/bin/env bash
# A fuzzing campaign (docs/testing.md): builds the libFuzzer targets of fuzz/ with clang,
# ASan and UBSan in build-fuzz/, then runs each target for SECONDS, two at a time (one per
# core). New inputs go to build-fuzz/corpus/TARGET/, crashes, timeouts and out-of-memory
# inputs to build-fuzz/artifacts/TARGET/; each run's log, with its execution count, to
# build-fuzz/logs/TARGET.log.
#   [FUZZ_PARALLEL=2] bash scripts/fuzz.sh [SECONDS] [TARGET...]
#   (default: 300 s; parse analyze compile mutate)
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$repo/build-fuzz"
seconds="${1:-300}"
shift || true
targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(parse analyze compile mutate)
fi

# Everything is instrumented for coverage (fuzzer-no-link); only the targets link libFuzzer.
flags="-O1 -g1 -fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all"
flags+=" -fno-omit-frame-pointer"
cmake -S "$repo" -B "$build_dir" -G Ninja \
  -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
  -DREWARDC_WERROR=ON -DREWARDC_FUZZ=ON -DREWARDC_BUILD_TESTS=OFF \
  -DREWARDC_BUILD_BENCH=OFF -DREWARDC_BUILD_EXPERIMENTS=OFF >/dev/null
cmake --build "$build_dir" -j2 --target "${targets[@]/#/fuzz_}"

run_one() {
  local target="$1"
  local start=$SECONDS
  mkdir -p "$build_dir/corpus/$target" "$build_dir/artifacts/$target" "$build_dir/logs"
  # -timeout: an input slower than this is a finding. The analysis is bounded by operation
  # budgets (2^28 for the separability tests and value ranges together, about 2^26 for each
  # part of the verification: about 3 s at -O2), and this build runs 10 to 20 times slower
  # (ASan, UBSan, coverage), so a minute means a budget that does not hold;
  # -max_len: specs large enough for every construct, small enough for many runs a second.
  "$build_dir/fuzz/fuzz_$target" "$build_dir/corpus/$target" "$repo/fuzz/corpus/$target" \
    -dict="$repo/fuzz/rwd.dict" -max_total_time="$seconds" -timeout=60 -rss_limit_mb=2048 \
    -max_len=4096 -print_final_stats=1 \
    -artifact_prefix="$build_dir/artifacts/$target/" >"$build_dir/logs/$target.log" 2>&1 || true
  echo "fuzz_$target: $(grep -E '^stat::number_of_executed_units' "$build_dir/logs/$target.log" \
    | awk '{print $2}') executions in $((SECONDS - start)) s;" \
    "artifacts: $(ls "$build_dir/artifacts/$target" | wc -l)"
}

# FUZZ_PARALLEL targets at a time (default 2, one per core).
parallel="${FUZZ_PARALLEL:-2}"
for ((k = 0; k < ${#targets[@]}; k += parallel)); do
  for ((j = k; j < k + parallel && j < ${#targets[@]}; ++j)); do
    run_one "${targets[j]}" &
  done
  wait
done
