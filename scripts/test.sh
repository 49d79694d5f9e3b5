#!/usr/bin/env bash
# The test command of the README: installs the Debian 12 packages, configures an optimized
# build that keeps assertions in build/, builds everything and runs the whole test suite; then
# the same suite built with AddressSanitizer and UndefinedBehaviorSanitizer in build-asan/
# (without the benchmarks, experiments and package tests: scripts/configure.sh says why).
# Idempotent; works from any directory; stops at the first failure.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

bash scripts/install_deps.sh

build_dir="$(bash scripts/configure.sh)"
cmake --build "$build_dir" -j2
(cd "$build_dir" && ctest --output-on-failure -j2 --no-tests=error)

asan_dir="$(bash scripts/configure.sh asan)"
cmake --build "$asan_dir" -j2
# Every finding is fatal (the build has -fno-sanitize-recover=all; ASan stops at its first
# report anyway), with a stack trace in the test's output.
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
(cd "$asan_dir" && ctest --output-on-failure -j2 --no-tests=error)
