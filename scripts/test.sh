#!/usr/bin/env bash
# The test command of the README: installs the Debian 12 packages, configures an optimized
# build that keeps assertions in build/, builds everything and runs its tests: the command,
# the generated and the dynamic agent bit for bit, the package, Python, the experiments' and
# benchmarks' smoke runs; then the whole test suite built with AddressSanitizer and
# UndefinedBehaviorSanitizer in build-asan/, the parts' unit tests and the fuzz replay only
# there (docs/testing.md says why; scripts/configure.sh what the sanitized pass leaves out).
# Idempotent; works from any directory; stops at the first failure.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

bash scripts/install_deps.sh

build_dir="$(bash scripts/configure.sh default -DREWARDC_UNIT_TESTS=OFF)"
cmake --build "$build_dir" -j2
(cd "$build_dir" && ctest --output-on-failure -j2 --no-tests=error)

asan_dir="$(bash scripts/configure.sh asan -DREWARDC_UNIT_TESTS=ON)"
cmake --build "$asan_dir" -j2
# Every finding is fatal (the build has -fno-sanitize-recover=all; ASan stops at its first
# report anyway), with a stack trace in the test's output.
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
(cd "$asan_dir" && ctest --output-on-failure -j2 --no-tests=error)
