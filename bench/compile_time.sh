#!/usr/bin/env bash
# The time to compile the generated grid-world header for N = 10 and N = 10,000.
# Generates both headers with a built rewardc, then times `c++ -std=c++20 -O2 -c` of a
# translation unit that includes one, explicitly instantiates its Agent (every member, the
# hot path included) and calls reward. The include directory is the build's runtime/include
# (-ffp-contract=off too, as rewardc::runtime carries it).
#
#   bench/compile_time.sh [path/to/rewardc]    (default: build-perf/driver/rewardc)
#   RUNS=5 CXX=clang++ bench/compile_time.sh ...
#
# Prints, per N, the header's size and the wall and CPU (user + sys) seconds of each run.
# On a shared machine read the CPU figures, and the fastest of the runs.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
rewardc=${1:-$root/build-perf/driver/rewardc}
cxx=${CXX:-c++}
runs=${RUNS:-3}
if [[ ! -x $rewardc ]]; then
  echo "compile_time.sh: no rewardc at $rewardc (build it, or pass its path)" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "compiler: $("$cxx" --version | head -n 1); $runs runs per header"
for n in 10 10000; do
  header=$work/gridworld_$n.hpp
  "$rewardc" compile "$root/examples/gridworld_latched.rwd" -D "N=$n" -o "$header"
  cat >"$work/tu_$n.cpp" <<TU
#include "gridworld_$n.hpp"

// Every member of the agent, as a program that trains and evaluates it would instantiate.
template class rewardc::ModularAgent<gridworld::Modules>;

double first_reward(const std::int32_t* obs) { return gridworld::reward(obs, 0); }
gridworld::Agent build(const rewardc::ObservationLayout& layout) {
  return gridworld::make_agent(layout);
}
TU
  printf 'N = %-6s header: %s lines, %s bytes\n' "$n" "$(wc -l <"$header")" "$(wc -c <"$header")"
  for ((r = 1; r <= runs; ++r)); do
    TIMEFORMAT="  run $r: %R s wall, %U s user + %S s sys"
    time "$cxx" -std=c++20 -O2 -ffp-contract=off -Wall -Wextra -Wpedantic -Werror \
      -I "$root/runtime/include" \
      -c "$work/tu_$n.cpp" -o "$work/tu_$n.o"
  done
done
