#!/usr/bin/env bash
# The step cost on the two shipped specs that have one, taxi and key_door: each as shipped and
# with its cost removed, trained by `rewardc run --steps STEPS` on seeds 1-5 at the defaults.
# Prints, per spec and variant, the greedy evaluation's share of episodes that reach the
# task's end (terminated) and their mean length on each seed.
#
#   bench/task_step_cost.sh [path/to/rewardc [steps]]   (defaults: build/driver/rewardc, 300000)
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
rewardc=${1:-$root/build/driver/rewardc}
steps=${2:-300000}
if [[ ! -x $rewardc ]]; then
  echo "task_step_cost.sh: no rewardc at $rewardc (build it, or pass its path)" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$root/examples/taxi.rwd" "$work/taxi.rwd"
# The taxi's -1 a step is a literal, the first term of its reward.
sed 's|^reward = -1$|reward = 0|' "$root/examples/taxi.rwd" > "$work/taxi_no_cost.rwd"
if cmp -s "$work/taxi.rwd" "$work/taxi_no_cost.rwd"; then
  echo "task_step_cost.sh: could not remove the taxi's step cost" >&2
  exit 1
fi

run() {  # spec env seed [args...]
  local spec=$1 env=$2 seed=$3
  shift 3
  "$rewardc" run "$spec" --env "$env" --steps "$steps" --seed "$seed" --no-progress \
    --format json "$@" 2>/dev/null |
    /usr/bin/python3 -c 'import json, sys
e = json.load(sys.stdin)["evaluation"]["after"]
print("%.1f/%.1f" % (e["terminated_rate"], e["mean_length"]))'
}

printf '%-9s %-9s %s\n' spec cost "terminated share/mean length after training, seeds 1-5"
for variant in shipped none; do
  line=()
  for seed in 1 2 3 4 5; do
    if [[ $variant == shipped ]]; then
      line+=("$(run "$work/taxi.rwd" taxi "$seed")")
    else
      line+=("$(run "$work/taxi_no_cost.rwd" taxi "$seed")")
    fi
  done
  printf '%-9s %-9s %s\n' taxi "$variant" "${line[*]}"
done
for variant in shipped none; do
  line=()
  for seed in 1 2 3 4 5; do
    if [[ $variant == shipped ]]; then
      line+=("$(run "$root/examples/key_door.rwd" key_door "$seed")")
    else
      line+=("$(run "$root/examples/key_door.rwd" key_door "$seed" -D STEP_COST=0)")
    fi
  done
  printf '%-9s %-9s %s\n' key_door "$variant" "${line[*]}"
done
