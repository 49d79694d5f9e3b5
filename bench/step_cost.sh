#!/usr/bin/env bash
# The step-cost matrix: a grid-world spec with `- C` added to its reward, trained by
# `rewardc run --env gridworld --steps 300000` for C in {0, 0.01, 0.1, 1}, under nearest
# neighbor and greatest mass, at the defaults and at --alpha 1 --epsilon 0.3, seeds 1-5. Prints
# one line per configuration: the greedy episode's length after training on each seed (1000,
# the step cap, where it reaches not every goal), and the mean over the seeds against C = 0's.
#
#   bench/step_cost.sh [path/to/rewardc [spec]]
#
# rewardc defaults to build/driver/rewardc, the spec to examples/gridworld.rwd (each goal paid
# once); examples/gridworld_latched.rwd is the paper's latched form.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
rewardc=${1:-$root/build/driver/rewardc}
spec=${2:-$root/examples/gridworld.rwd}
if [[ ! -x $rewardc ]]; then
  echo "step_cost.sh: no rewardc at $rewardc (build it, or pass its path)" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for cost in 0 0.01 0.1 1; do
  sed "s|^reward = \(.*\);|reward = \1 - $cost;|" "$spec" > "$work/cost_$cost.rwd"
done

printf '%-17s %-26s %-5s %-34s %s\n' arbiter settings cost "greedy length, seeds 1-5" \
  "mean (vs cost 0)"
for arbiter in nearest_neighbor greatest_mass; do
  for settings in "" "--alpha 1 --epsilon 0.3"; do
    base=""
    for cost in 0 0.01 0.1 1; do
      lengths=()
      for seed in 1 2 3 4 5; do
        # shellcheck disable=SC2086  # the settings are separate arguments
        lengths+=("$("$rewardc" run "$work/cost_$cost.rwd" --env gridworld --steps 300000 \
          --seed "$seed" --arbiter "$arbiter" $settings 2>/dev/null |
          awk '/after training/ { print $(NF - 1) }')")
      done
      mean=$(printf '%s\n' "${lengths[@]}" | awk '{ s += $1 } END { printf "%.1f", s / NR }')
      [[ -z $base ]] && base=$mean
      printf '%-17s %-26s %-5s %-34s %s (%s)\n' "$arbiter" "${settings:-defaults}" "$cost" \
        "${lengths[*]}" "$mean" "$(awk -v a="$mean" -v b="$base" 'BEGIN { printf "%.3fx", a / b }')"
    done
  done
done
