#!/usr/bin/env bash
# Configures a build directory the one way the test and demo commands share: Ninja, optimized
# with assertions kept (-O2 without -DNDEBUG), warnings as errors. `configure.sh` configures
# build/; `configure.sh asan` configures build-asan/, the same with AddressSanitizer and
# UndefinedBehaviorSanitizer. Further arguments go to CMake as they are (`configure.sh default
# -DREWARDC_UNIT_TESTS=OFF`). Prints the build directory.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
variant="${1:-default}"
shift $(($# > 0 ? 1 : 0))

extra=()
case "$variant" in
  default)
    build_dir="$repo/build"
    # No debug information: it is 45% of the compile time of the template-heavy test units
    # (runtime_core_tests: 89 s against 62 s of CPU), and a failing assertion or test names
    # its file and line without it. A developer who wants a debugger passes
    # -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" after the variant.
    flags="-O2"
    ;;
  asan)
    build_dir="$repo/build-asan"
    # -O1 keeps the sanitized build and its tests fast enough for CI; -g1 gives line numbers
    # in the reports. Any finding aborts the test that hit it (-fno-sanitize-recover=all).
    # g++ 12's -Wmaybe-uninitialized is unreliable under the sanitizers (it says so itself)
    # and fires inside <regex>; the default build keeps that warning.
    flags="-O1 -g1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
    flags+=" -Wno-maybe-uninitialized"
    # Left out of the sanitized pass, since they add build time and little the default pass
    # does not already check: the benchmarks (smoke runs of timing loops), the paper's
    # experiments (the same runtime code as the tests, trained for long), the package tests
    # (they install this build and link a consumer against it with plain flags), and the
    # compile-only checks of generated headers (the same compiler work whatever the flags),
    # and the generated agents' own tests (codegen_tests and the docs' example program: the
    # optimized pass runs them; generated rewards run sanitized in the differential tests, the
    # learning loop they instantiate in runtime_core_tests), and the documents' sessions (they
    # quote training summaries digit for digit, which the optimized pass checks).
    # The differential tests' random specs are a sample here (40 of the optimized pass's 120):
    # each is a generated header compiled into one unit, which the sanitizers make slow; so are
    # the analyzer's tests over random specs and the fuzz replay's mutations (half). The
    # test programs themselves are compiled at -O0, the code they test at -O1.
    # Executables linked without PIE: a sanitized PIE binary spent a third of its start in
    # the dynamic loader's relocations (perf: _dl_relocate_object and the page faults of the
    # pages it writes), 130 ms of `rewardc --help` against 87 ms, and the pass starts about
    # 1,100 programs (its 525 tests, and some 570 runs of rewardc by them). Nothing here is a
    # shared library (the Python module, which is, is not built in this pass).
    extra=(-DCMAKE_EXE_LINKER_FLAGS=-no-pie
      -DREWARDC_BUILD_BENCH=OFF -DREWARDC_BUILD_EXPERIMENTS=OFF
      -DREWARDC_BUILD_PACKAGE_TESTS=OFF -DREWARDC_BUILD_PYTHON=OFF -DREWARDC_COMPILE_CHECKS=OFF
      -DREWARDC_GENERATED_AGENT_TESTS=OFF -DREWARDC_DOCS_TESTS=OFF
      -DREWARDC_DIFFERENTIAL_COUNT=40 -DREWARDC_DIFFERENTIAL_SAMPLE=ON -DREWARDC_TEST_SAMPLE=ON
      -DREWARDC_TEST_COMPILE_OPTIONS=-O0 -DREWARDC_TEST_TIMEOUT=600)
    ;;
  *)
    echo "configure.sh: unknown variant '$variant' (expected nothing or 'asan')" >&2
    exit 2
    ;;
esac

# A build directory configured with another generator cannot be reconfigured with Ninja;
# start that one afresh (it holds build output only).
if [ -f "$build_dir/CMakeCache.txt" ] &&
  ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' "$build_dir/CMakeCache.txt"; then
  echo "configure.sh: $build_dir was configured with another generator; reconfiguring it" >&2
  rm -rf "$build_dir/CMakeCache.txt" "$build_dir/CMakeFiles"
fi

cmake -S "$repo" -B "$build_dir" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
  -DREWARDC_WERROR=ON \
  -DREWARDC_BUILD_TESTS=ON "${extra[@]}" "$@" >&2
echo "$build_dir"
