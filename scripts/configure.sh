#!/usr/bin/env bash
# Configures build/ the one way the test and demo commands share: Ninja, optimized with debug
# information and assertions kept (RelWithDebInfo without -DNDEBUG), warnings as errors.
# Prints the build directory.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$repo/build"

# A build directory configured with another generator cannot be reconfigured with Ninja;
# start that one afresh (it holds build output only).
if [ -f "$build_dir/CMakeCache.txt" ] &&
  ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' "$build_dir/CMakeCache.txt"; then
  echo "configure.sh: $build_dir was configured with another generator; reconfiguring it" >&2
  rm -rf "$build_dir/CMakeCache.txt" "$build_dir/CMakeFiles"
fi

cmake -S "$repo" -B "$build_dir" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" \
  -DREWARDC_WERROR=ON \
  -DREWARDC_BUILD_TESTS=ON >&2
echo "$build_dir"
