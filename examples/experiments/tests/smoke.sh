#!/usr/bin/env bash
# Smoke tests of rewardc_experiments (ctest runs one case each): reduced runs asserting the
# paper's qualitative results, and the sweep machinery (--jobs, --shard, restart).
#   smoke.sh CASE EXECUTABLE WORKDIR
set -euo pipefail

case_name="$1"
exe="$2"
work="$3"
rm -rf "$work"
mkdir -p "$work"

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# field FILE KEY_COLUMNS... : prints column $col of the row of a CSV whose first fields
# match; used as: value "$csv" 'agent=="nn_q" && goals==1' median
value() {
  local file="$1" condition="$2" column="$3"
  awk -F, -v want="$column" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    { for (name in col) v[name] = $(col[name]) }
    '"$(printf '%s' "$condition" | sed -E 's/([a-z_]+)==/v["\1"]==/g')"' { print $(col[want]); exit }
  ' "$file"
}

# compare A OP B (floating point), for messages
check() {
  awk -v a="$1" -v b="$3" "BEGIN { exit !(a $2 b) }" || fail "$4: $1 $2 $3 does not hold"
  echo "ok: $4 ($1 $2 $3)"
}

# Figure 1 reduced: N = 1, 2, 3 and 5, 3 seeds, smaller caps.
figure1_small=(figure1 --seeds 3 --goals 1 2 3 5 --eval-starts 10 --cap 400000
               --mono-cap 4000000 --no-progress)

case "$case_name" in
  figure1)
    "$exe" "${figure1_small[@]}" --agents mono_q nn_q gm_q --out "$work/out" --jobs 2
    csv="$work/out/figure1.csv"
    cat "$csv"
    for agent in nn_q gm_q; do
      one=$(value "$csv" "agent==\"$agent\" && goals==1" median)
      five=$(value "$csv" "agent==\"$agent\" && goals==5" median)
      censored=$(value "$csv" "agent==\"$agent\" && goals==5" censored)
      check "$censored" "==" 0 "$agent reaches the criterion at 5 goals in every run"
      # Roughly flat: the paper's modular curve stays within a small factor from 1 goal on.
      check "$five" "<=" "$(awk -v x="$one" 'BEGIN { print 6 * x + 20000 }')" \
        "$agent median at 5 goals within 6x (+20k) of 1 goal"
    done
    m1=$(value "$csv" 'agent=="mono_q" && goals==1' median)
    m3=$(value "$csv" 'agent=="mono_q" && goals==3' median)
    m5=$(value "$csv" 'agent=="mono_q" && goals==5' median)
    q5=$(value "$csv" 'agent=="nn_q" && goals==5' median)
    check "$m3" ">" "$m1" "monolithic grows from 1 to 3 goals"
    check "$m5" ">" "$m3" "monolithic grows from 3 to 5 goals"
    check "$m5" ">" "$(awk -v x="$q5" 'BEGIN { print 3 * x }')" \
      "monolithic at 5 goals takes over 3x the modular nearest neighbor"
    ;;
  figure3)
    "$exe" figure3 --seeds 3 --steps 60000 --points 10 --out "$work/out" --jobs 2 --no-progress
    csv="$work/out/figure3.csv"
    nn=$(value "$csv" 'world=="obstacles" && arbiter=="nearest_neighbor" && steps==60000' mean)
    gm=$(value "$csv" 'world=="obstacles" && arbiter=="greatest_mass" && steps==60000' mean)
    check "$gm" ">" "$nn" "greatest mass ahead of nearest neighbor with obstacles"
    ln=$(value "$csv" 'world=="lights" && arbiter=="nearest_neighbor" && steps==60000' mean)
    check "$ln" ">" 0 "nearest neighbor earns reward in the lights-only world"
    ;;
  fruit)
    "$exe" fruit --seeds 2 --episodes 600 --eval-every 300 --eval-episodes 20 \
      --out "$work/out" --jobs 2 --no-progress
    csv="$work/out/fruit.csv"
    start=$(value "$csv" 'agent=="nearest_neighbor_q" && episodes==0' mean)
    end=$(value "$csv" 'agent=="nearest_neighbor_q" && episodes==600' mean)
    mono=$(value "$csv" 'agent=="monolithic_q" && episodes==600' mean)
    check "$end" ">" "$start" "the nearest-neighbor Q agent learns to eat fruit"
    check "$end" ">" "$mono" "modular ahead of monolithic after 600 episodes"
    ;;
  jobs)
    for jobs in 1 2; do
      "$exe" figure3 --seeds 3 --steps 20000 --points 5 --out "$work/j$jobs" --jobs "$jobs" \
        --no-progress
      "$exe" "${figure1_small[@]}" --agents nn_q gm_sarsa --goals 1 3 --out "$work/j$jobs" \
        --jobs "$jobs"
    done
    diff -r "$work/j1" "$work/j2" || fail "--jobs 2 differs from --jobs 1"
    echo "ok: --jobs 2 gives the same files as --jobs 1"
    ;;
  shard)
    args=("${figure1_small[@]}" --agents nn_q mono_q --goals 1 2 --out "$work/sharded")
    "$exe" "${args[@]}" --shard 0/2 > "$work/first.txt"
    grep -q "still missing" "$work/first.txt" || fail "shard 0/2 alone should leave runs missing"
    [ ! -e "$work/sharded/figure1.csv" ] || fail "a CSV after one shard of two"
    "$exe" "${args[@]}" --shard 1/2
    [ -e "$work/sharded/figure1.csv" ] || fail "no CSV after both shards"
    "$exe" "${figure1_small[@]}" --agents nn_q mono_q --goals 1 2 --out "$work/whole"
    diff -r "$work/sharded" "$work/whole" || fail "two shards differ from one run"
    echo "ok: shards 0/2 and 1/2 give the files of one unsharded run"
    # A restart redoes nothing: no result file is rewritten. Then a lost run (a kill before
    # its rename) is the only one redone.
    stamp() { find "$work/sharded/runs" -type f -printf '%p %T@\n' | sort; }
    before=$(stamp)
    sleep 1
    "$exe" "${args[@]}"
    [ "$(stamp)" = "$before" ] || fail "a restart rewrote finished runs"
    echo "ok: a restart skips every finished run"
    lost=$(find "$work/sharded/runs" -type f | sort | head -1)
    cp "$lost" "$work/lost.csv"
    rm "$lost"
    "$exe" "${args[@]}"
    cmp "$lost" "$work/lost.csv" || fail "the redone run differs"
    after=$(stamp | grep -v "^$lost ")
    [ "$after" = "$(printf '%s\n' "$before" | grep -v "^$lost ")" ] || fail "other runs redone"
    echo "ok: after a lost run, only that one is redone"
    ;;
  dynamic)
    for impl in generated dynamic; do
      "$exe" "${figure1_small[@]}" --agents nn_q gm_sarsa nn_gg --goals 3 --seeds 2 \
        --implementation "$impl" --out "$work/$impl"
    done
    diff <(cut -d, -f1-3,5- "$work/generated/figure1_runs.csv") \
         <(cut -d, -f1-3,5- "$work/dynamic/figure1_runs.csv") ||
      fail "the dynamic agent differs from the generated one"
    echo "ok: the dynamic agent's runs equal the generated agent's"
    ;;
  *)
    fail "unknown case $case_name"
    ;;
esac
