#!/usr/bin/env bash
# The CMake package tests, one step per ctest entry (tests/package/CMakeLists.txt chains them
# with fixtures). Usage:
#   package_test.sh STEP SOURCE_DIR BUILD_DIR WORK_DIR GENERATOR CXX_COMPILER BUILD_TYPE LIBDIR
# (LIBDIR: the build's CMAKE_INSTALL_LIBDIR, lib or lib/<multiarch>)
# STEP is one of
#   install      `cmake --install` BUILD_DIR into WORK_DIR/prefix; checks the package layout
#   consumer     copies examples/consumer to WORK_DIR/consumer, builds it against the prefix
#                with find_package(rewardc) and runs it
#   regenerate   in that consumer build: nothing to do when nothing changed; touching the
#                spec or the installed rewardc regenerates the header; editing the spec
#                changes the header and rebuilds the program
#   spec-error   a spec error fails the build with rewardc's diagnostic, writes no header,
#                and leaves a previous header as it was
#   arguments    wrong rewardc_add_agent() calls fail at configure time with a clear message
#   dependencies BUILD_DIR's own header (examples/consumer added with add_subdirectory)
#                depends on the spec and on the rewardc executable it builds
set -euo pipefail

step="$1"
source_dir="$2"
build_dir="$3"
work_dir="$4"
generator="$5"
cxx="$6"
build_type="$7"
libdir="$8"

prefix="$work_dir/prefix"
consumer_src="$work_dir/consumer"
consumer_build="$work_dir/consumer-build"
header="$consumer_build/rewardc_agents/grid_agent/grid_agent.hpp"

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
note() {
  echo "-- $*"
}
# Nanosecond modification time, for before/after comparisons.
mtime_ns() {
  stat -c %.9Y "$1"
}
newer() {  # newer A B: the time A is later than the time B
  awk -v a="$1" -v b="$2" 'BEGIN { exit !(a > b) }'
}

configure_consumer() {  # configure_consumer SRC BUILD [extra cmake arguments]
  local src="$1" build="$2"
  shift 2
  cmake -S "$src" -B "$build" -G "$generator" \
    -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE="$build_type" \
    -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_COMPILE_WARNING_AS_ERROR=ON "$@"
}

case "$step" in
  install)
    rm -rf "$prefix"
    cmake --install "$build_dir" --prefix "$prefix"
    for f in bin/rewardc include/rewardc/modular_agent.hpp include/rewardc/gridworld.hpp \
      "$libdir/librewardc_runtime.a" "$libdir/cmake/rewardc/rewardcConfig.cmake" \
      "$libdir/cmake/rewardc/rewardcConfigVersion.cmake" \
      "$libdir/cmake/rewardc/rewardcTargets.cmake" \
      "$libdir/cmake/rewardc/rewardc_add_agent.cmake"; do
      [ -e "$prefix/$f" ] || fail "the install has no $f"
    done
    "$prefix/bin/rewardc" --version
    note "installed into $prefix"
    ;;

  python)
    # The module as `cmake --install` placed it, imported from the prefix alone (the test
    # passes the interpreter and the directory, relative to the prefix, in the environment).
    [ -n "${REWARDC_PYTHON:-}" ] || fail "REWARDC_PYTHON is not set"
    module_dir="$prefix/$REWARDC_PYTHON_DIR"
    [ -f "$module_dir/rewardc/__init__.py" ] || fail "the install has no $module_dir/rewardc"
    for f in py.typed __init__.pyi _rewardc.pyi; do
      [ -f "$module_dir/rewardc/$f" ] || fail "the install has no $module_dir/rewardc/$f"
    done
    PYTHONPATH="$module_dir" "$REWARDC_PYTHON" -c "
import sys, rewardc
assert rewardc.__file__.startswith('$module_dir/'), rewardc.__file__
agent = rewardc.Agent('$source_dir/examples/gridworld_latched.rwd', {'N': 3}, alpha=1, epsilon=0.3)
result = rewardc.train(rewardc.Environment('gridworld', '$source_dir/examples/gridworld_latched.rwd', {'N': 3}), agent, 5000)
assert result['steps'] == 5000 and result['episodes'] > 0, result
print('installed module trained', result['episodes'], 'episodes')
" || fail "the installed Python module did not import and train"
    note "the Python module imports from $module_dir"
    ;;

  consumer)
    [ -x "$prefix/bin/rewardc" ] || fail "no install in $prefix (the install step runs first)"
    rm -rf "$consumer_src" "$consumer_build"
    cp -R "$source_dir/examples/consumer" "$consumer_src"
    configure_consumer "$consumer_src" "$consumer_build"
    grep -q "^rewardc_DIR:PATH=$prefix/" "$consumer_build/CMakeCache.txt" ||
      fail "find_package(rewardc) did not find the package in $prefix"
    cmake --build "$consumer_build" -j2
    [ -f "$header" ] || fail "no generated header at $header"
    output="$("$consumer_build/consumer")" || fail "the consumer failed:"$'\n'"$output"
    echo "$output"
    grep -q '^reward(goal 1 visited) = 0.333333$' <<<"$output" || fail "wrong reward"
    grep -q '^reward(all visited) = 1$' <<<"$output" || fail "wrong reward"
    grep -q '^greedy episode: 3 of 3 goals' <<<"$output" || fail "the agent did not learn"
    ;;

  regenerate)
    [ -f "$header" ] || fail "no consumer build in $consumer_build (the consumer step runs first)"
    gen_target=rewardc_generate_grid_agent
    spec="$consumer_src/grid.rwd"

    if [ "$generator" = Ninja ]; then
      out="$(cmake --build "$consumer_build")"
      grep -q 'no work to do' <<<"$out" || fail "a second build did work:"$'\n'"$out"
      note "nothing changed: nothing rebuilt"
    fi

    before="$(mtime_ns "$header")"
    contents="$(cat "$header")"
    touch "$spec"
    cmake --build "$consumer_build" --target "$gen_target"
    newer "$(mtime_ns "$header")" "$before" || fail "touching the spec did not regenerate"
    note "touching the spec regenerated the header"

    before="$(mtime_ns "$header")"
    touch "$prefix/bin/rewardc"
    cmake --build "$consumer_build" --target "$gen_target"
    newer "$(mtime_ns "$header")" "$before" || fail "touching rewardc did not regenerate"
    note "touching the installed rewardc regenerated the header"

    # A different reward: the header changes, and the program is rebuilt against it.
    program_before="$(mtime_ns "$consumer_build/consumer")"
    sed -i 's|^reward = sum(i : 0 .. N-1) visited\[i\] / N;$|reward = sum(i : 0 .. N-1) 2 * visited[i] / N;|' "$spec"
    grep -q '2 \* visited' "$spec" || fail "could not edit $spec"
    cmake --build "$consumer_build" -j2
    [ "$(cat "$header")" != "$contents" ] || fail "editing the reward left the header as it was"
    newer "$(mtime_ns "$consumer_build/consumer")" "$program_before" ||
      fail "the program was not rebuilt against the new header"
    output="$("$consumer_build/consumer" || true)"
    grep -q '^reward(goal 1 visited) = 0.666667$' <<<"$output" ||
      fail "the rebuilt program does not compute the new reward:"$'\n'"$output"
    note "editing the reward regenerated the header and rebuilt the program"
    ;;

  spec-error)
    [ -x "$prefix/bin/rewardc" ] || fail "no install in $prefix (the install step runs first)"
    src="$work_dir/spec-error"
    build="$work_dir/spec-error-build"
    rm -rf "$src" "$build"
    mkdir -p "$src"
    cat >"$src/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.25)
project(spec_error CXX)
find_package(rewardc CONFIG REQUIRED)
rewardc_add_agent(broken SPEC broken.rwd)
add_executable(uses_broken main.cpp)
target_link_libraries(uses_broken PRIVATE broken)
EOF
    printf '#include "broken.hpp"\nint main() { return 0; }\n' >"$src/main.cpp"
    good='task broken;\nsensor visited[3] : bool latched;\naction go;\nreward = sum(i : 0 .. 2) visited[i];\n'
    bad='task broken;\nsensor visited[3] : bool latched;\naction go;\nreward = sum(i : 0 .. 2) visted[i];\n'
    printf "$bad" >"$src/broken.rwd"
    configure_consumer "$src" "$build"
    gen_header="$build/rewardc_agents/broken/broken.hpp"

    status=0
    out="$(cmake --build "$build" 2>&1)" || status=$?
    echo "$out"
    [ "$status" -ne 0 ] || fail "the build succeeded with an error in the spec"
    grep -q "broken.rwd:4:26: error: unknown sensor 'visted'" <<<"$out" ||
      fail "the build output does not show rewardc's diagnostic"
    [ ! -e "$gen_header" ] || fail "a header was written for a spec with an error"
    [ -z "$(ls -A "$(dirname "$gen_header")")" ] || fail "files were left behind: $(ls -A "$(dirname "$gen_header")")"
    note "a spec error fails the build with the diagnostic and writes nothing"

    printf "$good" >"$src/broken.rwd"
    cmake --build "$build" --target rewardc_generate_broken
    [ -f "$gen_header" ] || fail "no header after fixing the spec"
    contents="$(cat "$gen_header")"
    printf "$bad" >"$src/broken.rwd"
    status=0
    out="$(cmake --build "$build" 2>&1)" || status=$?
    [ "$status" -ne 0 ] || fail "the build succeeded after the spec broke again"
    grep -q "error: unknown sensor 'visted'" <<<"$out" || fail "no diagnostic: $out"
    [ "$(cat "$gen_header")" = "$contents" ] || fail "the failed run changed the previous header"
    note "a failed regeneration leaves the previous header as it was and fails again"
    ;;

  arguments)
    [ -x "$prefix/bin/rewardc" ] || fail "no install in $prefix (the install step runs first)"
    src="$work_dir/arguments"
    rm -rf "$src"
    mkdir -p "$src"
    printf 'task t;\nsensor s : bool;\naction go;\nreward = s;\n' >"$src/t.rwd"
    # expect_error CALL MESSAGE: configuring a project with CALL fails and prints MESSAGE.
    expect_error() {
      rm -rf "$src/build"
      printf 'cmake_minimum_required(VERSION 3.25)\nproject(arguments NONE)\nfind_package(rewardc CONFIG REQUIRED)\n%s\n' "$1" >"$src/CMakeLists.txt"
      local status=0 out
      out="$(cmake -S "$src" -B "$src/build" -G "$generator" -DCMAKE_PREFIX_PATH="$prefix" 2>&1)" ||
        status=$?
      [ "$status" -ne 0 ] || fail "configuring with '$1' succeeded"
      grep -qF -- "$2" <<<"$(tr -s ' \n' ' ' <<<"$out")" ||
        fail "configuring with '$1' did not say '$2':"$'\n'"$out"
      note "$1: $2"
    }
    expect_error 'rewardc_add_agent(a)' 'rewardc_add_agent(a): SPEC <file.rwd> is required'
    expect_error 'rewardc_add_agent(a SPEC nowhere.rwd)' "SPEC 'nowhere.rwd' is not a file"
    expect_error 'rewardc_add_agent(a SPEC t.rwd ARBITER fastest)' 'ARBITER must be one of nearest_neighbor, greatest_mass, min_worst_loss'
    expect_error 'rewardc_add_agent(a SPEC t.rwd LEARNER td)' 'LEARNER must be one of q, sarsa, global_greedy, mean'
    expect_error 'rewardc_add_agent(a SPEC t.rwd REPLAY -1)' "REPLAY must be a number of passes in 0 .. 100; got '-1'"
    expect_error 'rewardc_add_agent(a SPEC t.rwd REPLAY 101)' "REPLAY must be a number of passes in 0 .. 100; got '101'"
    expect_error 'rewardc_add_agent(a SPEC t.rwd REPLAY)' 'no value given for REPLAY'
    expect_error 'rewardc_add_agent(a SPEC t.rwd DEFINES N)' "DEFINES entries are NAME=VALUE, got 'N'"
    expect_error 'rewardc_add_agent(a SPEC t.rwd NAMESPACE 1x)' 'NAMESPACE must be a C++ namespace name'
    expect_error 'rewardc_add_agent(a SPEC t.rwd OUTPUT_NAME sub/a)' 'OUTPUT_NAME must be a plain file name'
    expect_error 'rewardc_add_agent(a SPEC t.rwd ARBITER)' 'no value given for ARBITER'
    expect_error 'rewardc_add_agent(a SPEC t.rwd FIT_WEIGHTS 2:x=1)' 'FIT_WEIGHTS needs APPROXIMATE'
    expect_error 'rewardc_add_agent(a SPEC t.rwd EXTRA)' 'unexpected arguments: EXTRA'
    expect_error 'add_library(a INTERFACE)
rewardc_add_agent(a SPEC t.rwd)' "a target named 'a' already exists"
    ;;

  dependencies)
    tree_header="tests/package/consumer/rewardc_agents/grid_agent/grid_agent.hpp"
    [ -f "$build_dir/$tree_header" ] || fail "the main build generated no $tree_header"
    if [ "$generator" != Ninja ]; then
      note "not Ninja: the dependency query is skipped"
      exit 0
    fi
    inputs="$(ninja -C "$build_dir" -t query "$tree_header")"
    echo "$inputs"
    grep -q "^ *$source_dir/examples/consumer/grid.rwd$" <<<"$inputs" ||
      fail "the in-tree header does not depend on the spec"
    grep -Eq '^ *driver/rewardc$' <<<"$inputs" ||
      fail "the in-tree header does not depend on the rewardc executable (file level)"
    note "the in-tree header depends on the spec and on driver/rewardc"
    ;;

  *)
    fail "unknown step '$step'"
    ;;
esac
