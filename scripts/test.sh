#!/usr/bin/env bash
# The test command of the README: installs the Debian 12 packages, configures an optimized
# build that keeps assertions in build/, builds everything and runs the whole test suite.
# Idempotent; works from any directory; stops at the first failure.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

bash scripts/install_deps.sh

build_dir="$(bash scripts/configure.sh)"
cmake --build "$build_dir" -j2
cd "$build_dir"
ctest --output-on-failure -j2 --no-tests=error
