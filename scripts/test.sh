#!/usr/bin/env bash
# The test command of the README: installs the Debian 12 packages, configures an optimized
# build that keeps assertions in build/, builds everything and runs the whole test suite.
# Idempotent; works from any directory; stops at the first failure.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

bash scripts/install_deps.sh

build_dir="$repo/build"

# A build directory configured with another generator cannot be reconfigured with Ninja;
# start that one afresh (it holds build output only).
if [ -f "$build_dir/CMakeCache.txt" ] &&
  ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' "$build_dir/CMakeCache.txt"; then
  echo "test.sh: $build_dir was configured with another generator; reconfiguring it with Ninja"
  rm -rf "$build_dir/CMakeCache.txt" "$build_dir/CMakeFiles"
fi

# RelWithDebInfo, but without -DNDEBUG: optimized code whose internal assertions still fire.
cmake -S . -B "$build_dir" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" \
  -DREWARDC_WERROR=ON \
  -DREWARDC_BUILD_TESTS=ON
cmake --build "$build_dir" -j2
cd "$build_dir"
ctest --output-on-failure -j2 --no-tests=error
