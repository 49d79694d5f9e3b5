#!/usr/bin/env bash
# The demo command of the README: installs the Debian 12 packages, builds the `rewardc`
# executable in build/ and shows what it can do today (`check` and `eval`) on the three
# example specs. Every command is printed, after a '$', before it runs.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

bash scripts/install_deps.sh

# The same configuration as scripts/test.sh, so that the two commands share one build.
build_dir="$(bash scripts/configure.sh)"
cmake --build "$build_dir" -j2 --target rewardc

export PATH="$build_dir/driver:$PATH"

# Prints a command line, then runs exactly that line.
show() {
  printf '\n$ %s\n' "$1"
  eval "$1"
}

# The same for a command that must fail; prints its exit status.
show_failure() {
  printf '\n$ %s\n' "$1"
  local status=0
  eval "$1" || status=$?
  echo "(exit status $status)"
  if [ "$status" -eq 0 ]; then
    echo "demo.sh: that command was expected to fail" >&2
    exit 1
  fi
}

section() {
  printf '\n== %s\n' "$1"
}

section "rewardc check: parse and check a spec, print a one-line summary"
show "rewardc check examples/gridworld.rwd"
show "rewardc check examples/sid.rwd"
show "rewardc check examples/fruit.rwd"

section "rewardc eval: the reward of one transition (unset sensors take their lowest value)"
show "rewardc eval examples/gridworld.rwd"
show "rewardc eval examples/gridworld.rwd --set 'visited[2]=true' --set 'visited[7]=true'"
# An array name sets every element; ten terms of 0.1 add up in IEEE double arithmetic.
show "rewardc eval examples/gridworld.rwd --set visited=true"
show "rewardc eval examples/gridworld.rwd -D N=4 --set 'visited[3]=true' --format json"
show "rewardc eval examples/sid.rwd --set 'road[0][0]=true' --set 'obst[0][0]=small' --set light=green --action forward"
show "rewardc eval examples/sid.rwd --set road=true --set light=red --set light_dist=2 --action stay"
show "rewardc eval examples/fruit.rwd --set x=3 --set y=4 --set 'present[1]=true' --set 'eaten[1]=true' --format json"
show "cat examples/fruit.rwd | rewardc eval - --set eaten=true"

section "Errors: located, with the source line and a caret (exit status 1; usage errors 2)"
show_failure "printf 'task t;\nsensor d : 0 .. 3 latched;\nsensor visited[3] : bool;\naction go;\nlet a = visted[0];\nreward = sum(i : 0 .. 3) visited[i];\n' | rewardc check -"
show_failure "rewardc eval examples/sid.rwd --set 'obst[0][0]=medium'"

section "Not built yet"
cat <<'TEXT'
Only the front end exists today: the grammar, the resolved model, diagnostics and the
reference evaluator behind `rewardc check` and `rewardc eval`. The decomposition analysis
(`rewardc analyze`), the code generator (`rewardc compile`), the runtime's learners and
arbiters, the environments and the experiments (training) are later work; this demo does
not run them because they do not exist yet.
TEXT
