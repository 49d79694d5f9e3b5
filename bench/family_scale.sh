#!/usr/bin/env bash
# The language's scale targets: weighted and 2-D families stay the size of the spec. For the
# grid world's goals weighted three ways at N = 10 and 10,000, and for one family over the
# cells of a 2-D sensor (100 x 100, and its inner 98 x 98 box), prints the families found, the
# header's size, `rewardc analyze`'s wall seconds, and whether the header compiles with
# -Wall -Wextra -Wpedantic -Werror (an agent instantiated, so the hot path is compiled).
#
#   bench/family_scale.sh [path/to/rewardc]    (default: build/driver/rewardc)
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
rewardc=${1:-$root/build/driver/rewardc}
cxx=${CXX:-c++}
if [[ ! -x $rewardc ]]; then
  echo "family_scale.sh: no rewardc at $rewardc (build it, or pass its path)" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# One spec per case: NAME, then the reward; the grid world's sensors, or a 2-D one.
goals() {
  printf 'task %s;\nconst N = 10;\nsensor x : 0 .. 19;\nsensor y : 0 .. 19;\n' "$1"
  printf 'sensor visited[N] : bool latched depends on x, y;\naction up, down, left, right;\n'
  printf 'reward = %s;\n' "$2"
}
cells() {
  printf 'task %s;\nconst R = 100;\nconst C = 100;\nsensor x : 0 .. 3 depends on x;\n' "$1"
  printf 'sensor seen[R][C] : bool latched depends on x;\naction up, down;\nreward = %s;\n' "$2"
}

measure() {
  local name=$1 spec=$2 define=$3
  local header=$work/$name.hpp
  local start end
  start=$(date +%s.%N)
  "$rewardc" analyze "$spec" $define > "$work/$name.txt"
  end=$(date +%s.%N)
  "$rewardc" compile "$spec" $define -o "$header"
  printf '#include "%s.hpp"\nint main() { auto a = %s::make_agent(%s::Task::layout()); return int(a.steps()); }\n' \
    "$name" "$name" "$name" > "$work/$name.cpp"
  local compiles=yes
  "$cxx" -std=c++20 -O2 -ffp-contract=off -Wall -Wextra -Wpedantic -Werror \
    -I"$root/runtime/include" -isystem /usr/include/eigen3 -I"$work" -c "$work/$name.cpp" \
    -o /dev/null || compiles=no
  printf '%-22s %-8s %s; header %7d bytes; analyze %.2f s; compiles -Werror: %s\n' "$name" \
    "${define:-}" "$(head -n 1 "$work/$name.txt" | sed 's/ vs 1 monolithic.*//; s/^[a-z_0-9]*: //')" \
    "$(wc -c < "$header")" "$(echo "$end - $start" | bc)" "$compiles"
}

goals unweighted 'sum(i : 0 .. N-1) visited[i]' > "$work/unweighted.rwd"
goals weighted 'sum(i : 0 .. N-1) (i + 1) * visited[i]' > "$work/weighted.rwd"
goals divided 'sum(i : 0 .. N-1) visited[i] / (i + 1)' > "$work/divided.rwd"
cells grid 'sum(r : 0 .. R-1, c : 0 .. C-1) seen[r][c]' > "$work/grid.rwd"
cells inner 'sum(r : 1 .. R-2, c : 1 .. C-2) (r + c) * seen[r][c]' > "$work/inner.rwd"
for name in unweighted weighted divided; do
  for n in 10 10000; do
    measure "$name" "$work/$name.rwd" "-DN=$n"
  done
done
measure grid "$work/grid.rwd" ""
measure inner "$work/inner.rwd" ""
