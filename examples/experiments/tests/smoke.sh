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

# value CSV CONDITION COLUMN: the COLUMN of the first row of CSV where CONDITION holds, its
# column names used as variables: value "$csv" 'agent=="nn_q" && goals==1' median
# (each name becomes its field, not a copy of every column per row: many calls per case).
value() {
  local file="$1" condition="$2" column="$3"
  awk -F, -v want="$column" '
    NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    '"$(printf '%s' "$condition" | sed -E 's/([a-z_]+)==/$(col["\1"])==/g')"' { print $(col[want]); exit }
  ' "$file"
}

# stamp DIR: every file under DIR with its modification time, to tell whether a restart
# rewrote any
stamp() { find "$1" -type f -printf '%p %T@\n' | sort; }

# compare A OP B (floating point), for messages
check() {
  awk -v a="$1" -v b="$3" "BEGIN { exit !(a $2 b) }" || fail "$4: $1 $2 $3 does not hold"
  echo "ok: $4 ($1 $2 $3)"
}

# Figure 1 reduced, for the sweep machinery: 3 seeds, smaller caps (add --goals, --agents).
figure1_small=(figure1 --seeds 3 --eval-starts 10 --cap 400000 --mono-cap 4000000 --no-progress)

case "$case_name" in
  figure1)
    "$exe" figure1 --seeds 5 --goals 1 3 8 --agents mono_q nn_q gm_q --eval-starts 10 \
      --cap 1000000 --mono-cap 20000000 --no-progress --out "$work/out" --jobs 2
    csv="$work/out/figure1.csv"
    cat "$csv"
    m1=$(value "$csv" 'agent=="mono_q" && goals==1' km_median)
    m8=$(value "$csv" 'agent=="mono_q" && goals==8' km_median)
    n1=$(value "$csv" 'agent=="nn_q" && goals==1' own_km_median)
    n8=$(value "$csv" 'agent=="nn_q" && goals==8' own_km_median)
    [ -n "$n8" ] || fail "no median for nn_q (own criterion) at 8 goals"
    # No monolithic median: more than half of the runs ran to the cap, so the median is above it.
    [ -n "$m8" ] || m8=$(value "$csv" 'agent=="mono_q" && goals==8' cap)
    check "$m8" ">" "$(awk -v x="$m1" 'BEGIN { print 2 * x }')" \
      "monolithic median grows over 2x from 1 to 8 goals"
    # Roughly flat: nearest neighbor against its own perfect arbiter, within a small factor.
    check "$n8" "<=" "$(awk -v x="$n1" 'BEGIN { print 4 * x + 50000 }')" \
      "nearest neighbor's median (own criterion) at 8 goals within 4x (+50k) of 1 goal"
    # Greatest mass with exact values fails the tour criterion on most layouts of 8 goals: its
    # missing median is a converged failure, not a time at the cap.
    gm_meets=$(value "$csv" 'agent=="gm_q" && goals==8' arbiter_meets)
    check "$gm_meets" "<=" 2 "the perfect greatest-mass agent meets the criterion on at most 2 of 5 layouts at 8 goals"
    [ "$(value "$csv" 'agent=="gm_q" && goals==8' median_status)" = converged_failure ] ||
      fail "greatest mass at 8 goals is not reported as a converged failure"
    echo "ok: greatest mass at 8 goals is a converged failure"
    # Every run at 1 goal: the reference tour is the grid distance, so the perfect arbiter is it.
    awk -F, 'NR > 1 && $2 == 1 && $1 != "mono_q" && $15 != $12 { bad = 1 } END { exit bad }' \
      "$work/out/figure1_runs.csv" || fail "at 1 goal the perfect arbiter differs from the reference tour"
    echo "ok: at 1 goal the perfect arbiter walks the reference tour"
    # The headline reading: one reference, the perfect nearest-neighbor agent, for every agent
    # of a layout (the same mean over the same starts), never shorter than the shortest tour,
    # the walk of nearest neighbor's own perfect agent (so nn_q's two readings agree), and more
    # lenient than the tour: a tour pass is a pass against it, never later.
    # One awk pass each over the runs and over the CSVs (a call per number costs more than the
    # checks): $24 nn_reference_mean_steps, $12 reference_mean_steps, $15 arbiter_mean_steps,
    # $26 and $27 nn_status and nn_steps, $18 and $19 own_status and own_steps, $7 and $8
    # status and steps.
    awk -F, '
      function ok(cond, what) { if (cond) print "ok: " what; else { print "FAIL: " what; bad = 1 } }
      NR > 1 { k = $2 "," $3; if (k in r && r[k] != $24) other = 1; r[k] = $24
               if ($24 < $12 || ($2 == 1 && $24 != $12)) shorter = 1
               if ($1 == "nn_q" && ($24 != $15 || $26 != $18 || $27 != $19)) own = 1
               if ($7 == "reached" && ($26 != "reached" || $27 > $8)) later = 1 }
      END { ok(!other, "every agent of a layout judged against one nearest-neighbor reference")
            ok(!shorter, "the nearest-neighbor reference at least the shortest tour, it at 1 goal")
            ok(!own, "nn_q'"'"'s own perfect agent is the nearest-neighbor reference")
            ok(!later, "a tour pass is a nearest-neighbor pass, never later")
            exit bad }' "$work/out/figure1_runs.csv" || fail "the nearest-neighbor reference"
    # The monolithic agent judged against it too: slower than nearest neighbor at 8 goals, and
    # the headline ratio monolithic / nearest neighbor there above 1, paired over 5 layouts,
    # its interval's low end at most the median.
    awk -F, '
      function ok(cond, what) { if (cond) print "ok: " what; else { print "FAIL: " what; bad = 1 } }
      FNR == 1 { for (i = 1; i <= NF; i++) c[FILENAME, $i] = i; next }
      FILENAME ~ /figure1.csv$/ && $2 == 8 { med[$1] = $(c[FILENAME, "nn_km_median"]) }
      FILENAME ~ /ratios.csv$/ && $1 == "nn" && $2 == 8 && $3 == "nn_q" {
        r = $(c[FILENAME, "ratio_median"]); low = $(c[FILENAME, "ratio_low"]); pairs = $(c[FILENAME, "pairs"]) }
      END { ok(med["mono_q"] != "" && med["mono_q"] > med["nn_q"],
               "monolithic slower than nearest neighbor at 8 goals, one reference (" med["mono_q"] " > " med["nn_q"] ")")
            ok(r > 1 && low <= r && pairs == 5,
               "monolithic / nearest neighbor at 8 goals, 5 layouts paired (" r ", low " low ")")
            exit bad }' "$csv" "$work/out/figure1_ratios.csv" || fail "the headline reading"
    ;;
  criterion)
    # The reference does not depend on gamma (it counts the shortest tour's steps), and with
    # gamma 1 an untrained monolithic agent does not pass its first evaluation.
    for g in 0.5 0.9; do
      "$exe" figure1 --gamma "$g" --seeds 3 --goals 3 10 --agents nn_q --cap 1000 --eval-starts 10 \
        --no-progress --out "$work/g$g"
    done
    diff <(cut -d, -f2,3,12,13,14,24 "$work/g0.5/figure1_runs.csv") \
         <(cut -d, -f2,3,12,13,14,24 "$work/g0.9/figure1_runs.csv") ||
      fail "the reference tour or the nearest-neighbor reference depends on gamma"
    echo "ok: the reference tour and the nearest-neighbor reference are the same with gamma 0.5 and 0.9"
    "$exe" figure1 --gamma 1 --hold 1 --seeds 3 --goals 3 5 --agents mono_q --mono-cap 1000 \
      --eval-starts 10 --no-progress --out "$work/g1"
    [ "$(awk -F, 'NR > 1 && ($7 != "censored" || $26 != "censored")' "$work/g1/figure1_runs.csv" |
         wc -l)" = 0 ] || fail "with gamma 1 an untrained agent passed"
    echo "ok: with gamma 1 an untrained agent does not pass"
    # The online reading and the hold are measured beside training, never changing it: the
    # tour criterion's first passes are the same with and without --online, and --hold 1 is
    # the first pass.
    common=(figure1 --seeds 3 --goals 3 --agents nn_q mono_q --eval-starts 10 --cap 400000
            --mono-cap 2000000 --no-progress)
    "$exe" "${common[@]}" --out "$work/plain"
    "$exe" "${common[@]}" --out "$work/online" --online
    "$exe" "${common[@]}" --out "$work/hold1" --hold 1
    diff <(cut -d, -f1-3,9 "$work/plain/figure1_runs.csv") \
         <(cut -d, -f1-3,9 "$work/hold1/figure1_runs.csv") || fail "--hold changed the first passes"
    awk -F, 'NR > 1 && $7 == "reached" && $8 != $9 { bad = 1 } END { exit bad }' \
      "$work/hold1/figure1_runs.csv" || fail "with --hold 1 the time is not the first pass"
    awk -F, 'NR > 1 && $7 == "reached" && ($9 == "" || $8 < $9) { bad = 1 } END { exit bad }' \
      "$work/plain/figure1_runs.csv" || fail "with --hold 3 a held pass before the first pass"
    echo "ok: --hold 1 reports the first pass, --hold 3 none earlier, and the hold changes no first pass"
    awk -F, 'NR > 1 && $20 == "off" { bad = 1 } END { exit bad }' "$work/online/figure1_runs.csv" ||
      fail "--online did not track the online reading"
    diff <(cut -d, -f1-3,7-9 "$work/plain/figure1_runs.csv") \
         <(cut -d, -f1-3,7-9 "$work/online/figure1_runs.csv") || fail "--online changed the training"
    echo "ok: --online tracks the online reading without changing the training"
    ;;
  grid)
    # --grid: every agent over alpha x epsilon on the selection seeds, then the figure's seeds
    # at each agent's best.
    args=(figure1 --grid --agents nn_q mono_q --grid-alphas 0.5 1 --grid-epsilons 0.1 0.3
          --selection-goals 3 --selection-seeds 2 --seeds 2 --goals 1 3 --eval-starts 10
          --cap 400000 --mono-cap 2000000 --no-progress --jobs 2 --out "$work/out")
    "$exe" "${args[@]}"
    sel="$work/out/figure1_selection.csv"
    cat "$sel"
    [ "$(awk -F, 'NR > 1' "$sel" | wc -l)" = 8 ] || fail "not 2 agents x 4 settings in $sel"
    [ "$(awk -F, 'NR > 1 && $8 == 1' "$sel" | wc -l)" = 2 ] || fail "not one best setting per agent"
    # The best has the lowest score of its agent.
    awk -F, 'NR > 1 { if (!($1 in low) || $5 < low[$1]) low[$1] = $5; if ($8 == 1) best[$1] = $5 }
             END { for (a in low) if (best[a] != low[a]) exit 1 }' "$sel" ||
      fail "a best setting without the lowest score"
    echo "ok: one best setting per agent, the lowest score"
    # The figure runs each agent at its best, on seeds apart from the selection's.
    for agent in nn_q mono_q; do
      want=$(awk -F, -v a="$agent" '$1 == a && $8 == 1 { print $2 "," $3 }' "$sel")
      got=$(awk -F, -v a="$agent" '$1 == a { print $5 "," $6 }' "$work/out/figure1_runs.csv" | sort -u)
      [ "$want" = "$got" ] || fail "$agent ran at $got, its best is $want"
    done
    echo "ok: each agent runs at its own best setting"
    awk -F, 'NR > 1 && $3 <= 1000000 { bad = 1 } END { exit bad }' "$work/out/figure1_grid_runs.csv" ||
      fail "a selection seed among the plotted seeds"
    [ "$(wc -l < "$work/out/figure1_grid_runs.csv")" = 17 ] || fail "the grid does not have 2 x 4 x 2 = 16 runs"
    echo "ok: the selection runs' seeds are apart from the plotted seeds"
    before=$(stamp "$work/out/runs")
    sleep 1
    "$exe" "${args[@]}"
    [ "$(stamp "$work/out/runs")" = "$before" ] || fail "a restart of --grid rewrote finished runs"
    echo "ok: a restart of --grid redoes nothing"
    ;;
  figure3)
    "$exe" figure3 --seeds 3 --steps 60000 --points 10 --horizon 2500 --horizon-points 5 \
      --out "$work/out" --jobs 2 --no-progress --merge auto
    csv="$work/out/figure3.csv"
    for rules in passing literal; do
      at="world==\"obstacles\" && rules==\"$rules\" && steps==60000"
      nn=$(value "$csv" "$at && arbiter==\"nearest_neighbor\"" mean)
      gm=$(value "$csv" "$at && arbiter==\"greatest_mass\"" mean)
      check "$gm" ">" "$nn" "greatest mass ahead of nearest neighbor with obstacles ($rules)"
      nm=$(value "$csv" "$at && arbiter==\"nearest_neighbor+merging\"" mean)
      check "$nm" ">" "$(awk -v x="$nn" 'BEGIN { print 2 * x }')" \
        "nearest neighbor + merging over twice nearest neighbor with obstacles ($rules)"
    done
    # The passing rules end the farming: the literal reward keeps the car in lights' rows
    # (about 30% of its steps), the passing one about as often as driving through them.
    lit="world==\"lights\" && rules==\"literal\" && arbiter==\"nearest_neighbor\" && steps==60000"
    pas="world==\"lights\" && rules==\"passing\" && arbiter==\"nearest_neighbor\" && steps==60000"
    check "$(value "$csv" "$lit" light_row_share)" ">" \
      "$(awk -v x="$(value "$csv" "$pas" light_row_share)" 'BEGIN { print 1.5 * x }')" \
      "the literal reward keeps the car in lights' rows over 1.5x as often as the passing one"
    # Passing: the learners beat driving straight on, and run fewer red lights than it.
    fwd="world==\"lights\" && rules==\"passing\" && arbiter==\"always_forward\" && steps==60000"
    check "$(value "$csv" "$pas" mean)" ">" "$(value "$csv" "$fwd" mean)" \
      "nearest neighbor ahead of always_forward in the passing lights world"
    check "$(value "$csv" "$pas" red_share)" "<" "$(value "$csv" "$fwd" red_share)" \
      "nearest neighbor arrives on red less often than always_forward"
    check "$(value "$csv" "$fwd" still_share)" "==" 0 "always_forward never stands still"
    # The share of steps that advance, and the rows advanced, at 60,000 steps, in one awk pass
    # (a value call per number would add a quarter of this case's time): always_forward
    # advances one row on every step; stop_on_red only forward, so its rows per step are its
    # advancing share, below 1 (it waits at red). The learners cover more rows per step than
    # stop_on_red (jumps): how they out-earn it under the passing rules. With obstacles the
    # literal reward pays standing on the road: the learners advance on under half of their
    # steps; the passing rules pay only advancing, and they advance on most of them.
    awk -F, '
      NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
      { d = $(c["advance_share"]) + $(c["still_share"]) - 1
        if (d > 1e-9 || d < -1e-9) { print "FAIL: advancing and standing shares do not add to 1: " $0; bad = 1 } }
      $4 == 60000 { k = $1 "," $2 "," $3
        adv[k] = $(c["advance_share"]); fwd[k] = $(c["forward_share"]); rows[k] = $(c["rows_per_step"]) }
      function ok(cond, what) { if (cond) print "ok: " what; else { print "FAIL: " what; bad = 1 } }
      END {
        f = "lights,passing,always_forward"; s = "lights,passing,stop_on_red"
        ok(adv[f] == 1 && rows[f] == 1, "always_forward advances one row on every step (" adv[f] ", " rows[f] ")")
        ok(rows[s] == fwd[s] && adv[s] < 1, "stop_on_red advances only forward and waits at red (" rows[s] ", " adv[s] ")")
        n = "lights,passing,nearest_neighbor"
        ok(rows[n] > rows[s], "nearest neighbor covers more rows per step than stop_on_red, passing lights (" rows[n] " > " rows[s] ")")
        split("nearest_neighbor greatest_mass", arbiters, " ")
        for (i in arbiters) {
          l = "obstacles,literal," arbiters[i]; p = "obstacles,passing," arbiters[i]
          ok(adv[l] < 0.5, arbiters[i] " advances on under half of its steps with obstacles, literal (" adv[l] ")")
          ok(adv[p] > 0.5, arbiters[i] " advances on most of its steps with obstacles, passing (" adv[p] ")")
        }
        exit bad
      }' "$csv" || fail "the advancing shares"
    # Intervals: around the mean, and points at the paper's horizon.
    low=$(value "$csv" "$pas" ci_low)
    high=$(value "$csv" "$pas" ci_high)
    mean=$(value "$csv" "$pas" mean)
    check "$low" "<" "$high" "the bootstrap interval has width"
    check "$low" "<=" "$mean" "the interval's low end at most the mean"
    check "$high" ">=" "$mean" "the interval's high end at least the mean"
    h=$(value "$csv" 'world=="lights" && rules=="passing" && arbiter=="greatest_mass" && steps==500' seeds)
    check "${h:-0}" "==" 3 "a point at 500 steps (the horizon's), over 3 seeds"
    ;;
  fruit_hra)
    "$exe" fruit-hra --seeds 3 --selection-seeds 2 --alphas 0.1 1 --epsilons 0.1 1 \
      --episodes 100 --out "$work/out" --jobs 2 --no-progress
    csv="$work/out/fruit_hra.csv"
    cat "$csv"
    fruits=$(value "$csv" 'agent=="hra_configuration"' fruits)
    steps=$(value "$csv" 'agent=="hra_configuration"' steps)
    vs=$(value "$csv" 'agent=="hra_configuration"' vs_reference)
    check "$fruits" ">=" 4.9 "HRA's configuration eats the fruits after 100 episodes"
    check "$steps" "<" 35 "HRA's configuration walks a short tour"
    check "$vs" "<" 1.05 "HRA's configuration within 5% of the hand-written HRA, seed by seed"
    # The optimal tour is a lower bound: no evaluation of any agent is shorter.
    low=$(awk -F, 'NR > 1 && $9 < min || NR == 2 { min = $9 } END { print min }' \
      "$work/out/fruit_hra_runs.csv")
    check "$low" ">=" 1 "no evaluation shorter than its optimal tour"
    # One best setting per tuned agent, and the report ran it.
    best=$(awk -F, 'NR > 1 && $8 == 1' "$work/out/fruit_hra_grid.csv" | wc -l)
    check "$best" "==" 16 "one best setting for each of the 16 tuned agents"
    vs=$(value "$csv" 'agent=="hra_configuration_relabel"' vs_reference)
    check "$vs" "<" 1.05 "HRA's configuration relabelled within 5% of the hand-written HRA"
    # Relabelling learns from every transition: by episodes 10 .. 30 it walks far shorter
    # tours than the same configuration without it (about half the steps at full size).
    early() {
      awk -F, -v a="$1" '$1 == a && $2 >= 10 && $2 <= 30 { s += $3; n++ } END { print s / n }' \
        "$work/out/fruit_hra_curve.csv"
    }
    check "$(early hra_configuration_relabel)" "<" "$(early hra_configuration)" \
      "relabelled learning ahead early in training"
    # Replay carries each episode's end back along it: relabelled and replayed, HRA's
    # configuration is ahead of relabelled alone early on (11 against 21 episodes to fall below
    # 30 steps at full size), and replay alone ahead of the plain configuration (16 against 37).
    check "$(early hra_configuration_relabel_replay)" "<" "$(early hra_configuration_relabel)" \
      "replayed learning ahead of relabelled alone early in training"
    check "$(early hra_configuration_replay)" "<" "$(early hra_configuration)" \
      "replayed learning ahead of the plain configuration early in training"
    a=$(awk -F, '$1 == "greatest_mass_mean" && $8 == 1 { print $2 }' "$work/out/fruit_hra_grid.csv")
    check "$(value "$csv" 'agent=="greatest_mass_mean"' alpha)" "==" "$a" \
      "the report runs the best setting the grid chose"
    # The footing: the last 10 evaluations after 100 episodes are HRA's resets 548 .. 597 + 9
    # (2 + 6 * 91 ..), the first of them as HRA's environment printed it: start (7, 9) in its
    # frame, (9, 7) in ours, fruits 0 4 5 7 8; and 500 fresh layouts.
    layouts="$work/out/fruit_hra_layouts.csv"
    check "$(grep -c '^hra,' "$layouts")" "==" 50 "50 of HRA's evaluation layouts"
    check "$(grep -c '^fresh,' "$layouts")" "==" 500 "500 fresh layouts"
    first=$(grep -m1 '^hra,' "$layouts" | cut -d, -f2-5)
    [ "$first" = "548,9,7,0 4 5 7 8" ] || fail "HRA's reset 548 reads $first"
    echo "ok: HRA's reset 548 as HRA's environment printed it"
    # Every agent played exactly the same layouts (the run also refuses to pair otherwise).
    ratios="$work/out/fruit_hra_layout_ratios.csv"
    sets=$(awk -F, 'NR > 1 { s[$3] = s[$3] $1 ":" $2 " " } END { for (a in s) print s[a] }' \
      "$ratios" | sort -u | wc -l)
    check "$sets" "==" 1 "every agent evaluated on identical layouts"
    agents=$(grep -c '^hra,' "$work/out/fruit_hra_paired.csv")
    check "$(awk -F, 'NR > 1' "$ratios" | wc -l)" "==" $((agents * 550)) \
      "each of the $agents agents on 550 layouts"
    low=$(awk -F, 'NR > 1 && ($5 < min || NR == 2) { min = $5 } END { print min }' "$ratios")
    check "$low" ">=" 1 "no layout's mean steps below its optimal tour"
    # Every paired interval holds its estimate, and the readings follow the intervals: ahead
    # or behind only where the interval excludes 0, best only where every other agent is behind.
    paired="$work/out/fruit_hra_paired.csv"
    bad=$(awk -F, 'NR > 1 && !($9 <= $8 && $8 <= $10 && $12 <= $11 && $11 <= $13 &&
        $16 <= $15 && $15 <= $17) { print $1 "/" $2 }' "$paired")
    [ -z "$bad" ] || fail "an interval without its estimate: $bad"
    echo "ok: every paired interval holds its estimate"
    bad=$(awk -F, 'NR > 1 && $14 != "reference" && !(($14 == "ahead") == ($13 < 0) &&
        ($14 == "behind") == ($12 > 0)) { print $1 "/" $2 }' "$paired")
    [ -z "$bad" ] || fail "a reading against hra_reference that its interval does not give: $bad"
    echo "ok: ahead / level / behind hra_reference as the paired intervals say"
    for set in hra fresh; do
      best=$(awk -F, -v s="$set" '$1 == s && $18 == "best"' "$paired" | wc -l)
      level=$(awk -F, -v s="$set" '$1 == s && $18 == "level"' "$paired" | wc -l)
      check "$((best + level))" ">=" 1 "$set: one agent is the lowest"
      [ "$best" -eq 0 ] || [ "$level" -eq 0 ] || fail "$set: best while another is level with it"
    done
    mean=$(awk -F, '$1 == "hra" { s += $6; n++ } END { print s / n }' "$layouts")
    off=$(awk -v a="$(value "$paired" 'set=="hra" && agent=="hra_reference"' optimal)" \
      -v b="$mean" 'BEGIN { d = a - b; print d < 0 ? -d : d }')
    check "$off" "<" 1e-9 "the paired optimal tour is the mean of the layouts' ($mean)"
    check "$(value "$paired" 'set=="fresh" && agent=="hra_configuration_relabel"' vs_reference)" \
      "<" 0.02 "relabelled HRA configuration within 2% of the hand-written HRA on fresh layouts"
    ;;
  fruit)
    "$exe" fruit --seeds 2 --episodes 600 --eval-every 300 --eval-episodes 20 \
      --out "$work/out" --jobs 2 --no-progress --merge auto
    csv="$work/out/fruit.csv"
    start=$(value "$csv" 'agent=="nearest_neighbor_q" && episodes==0' mean)
    end=$(value "$csv" 'agent=="nearest_neighbor_q" && episodes==600' mean)
    mono=$(value "$csv" 'agent=="monolithic_q" && episodes==600' mean)
    check "$end" ">" "$start" "the nearest-neighbor Q agent learns to eat fruit"
    check "$end" ">" "$mono" "modular ahead of monolithic after 600 episodes"
    gm=$(value "$csv" 'agent=="greatest_mass_q" && episodes==600' mean)
    gmm=$(value "$csv" 'agent=="greatest_mass_q+merging" && episodes==600' mean)
    check "$gmm" ">" "$gm" "greatest mass + merging ahead of greatest mass after 600 episodes"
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
    before=$(stamp "$work/sharded/runs")
    sleep 1
    "$exe" "${args[@]}"
    [ "$(stamp "$work/sharded/runs")" = "$before" ] || fail "a restart rewrote finished runs"
    echo "ok: a restart skips every finished run"
    lost=$(find "$work/sharded/runs" -type f | sort | head -1)
    cp "$lost" "$work/lost.csv"
    rm "$lost"
    "$exe" "${args[@]}"
    cmp "$lost" "$work/lost.csv" || fail "the redone run differs"
    after=$(stamp "$work/sharded/runs" | grep -v "^$lost ")
    [ "$after" = "$(printf '%s\n' "$before" | grep -v "^$lost ")" ] || fail "other runs redone"
    echo "ok: after a lost run, only that one is redone"
    # The settings are recorded: in the summary's last columns, and beside the runs, where a
    # restart with other settings is refused instead of mixing results.
    [ "$(value "$work/sharded/figure1.csv" 'agent=="nn_q" && goals==1' alpha)" = 0.5 ] ||
      fail "figure1.csv does not record alpha 0.5"
    grep -qx "alpha=0.5 gamma=0.9 epsilon=0.1 cap=400000 mono_cap=4000000 eval_starts=10 hold=3 online=0 implementation=auto" \
      "$work/sharded/runs/figure1/settings.txt" || fail "settings.txt does not hold the settings"
    before=$(stamp "$work/sharded/runs")
    status=0
    "$exe" "${args[@]}" --alpha 0.3 2> "$work/refused.txt" || status=$?
    [ "$status" = 2 ] || fail "a restart with another --alpha should be refused with status 2, got $status"
    grep -q "^rewardc_experiments: error: .* holds runs made with other settings (theirs: alpha=0.5 .*; these: alpha=0.3 " \
      "$work/refused.txt" || fail "the refusal does not say why: $(cat "$work/refused.txt")"
    [ "$(wc -l < "$work/refused.txt")" = 1 ] || fail "the refusal is not one line"
    [ "$(stamp "$work/sharded/runs")" = "$before" ] || fail "a refused restart changed the runs"
    echo "ok: a restart with other settings is refused and changes nothing"
    ;;
  dynamic)
    for impl in generated dynamic; do
      "$exe" figure1 --seeds 2 --goals 3 --agents nn_q gm_sarsa nn_gg --eval-starts 10 \
        --cap 400000 --no-progress --implementation "$impl" --out "$work/$impl"
    done
    diff <(cut -d, -f1-3,5- "$work/generated/figure1_runs.csv") \
         <(cut -d, -f1-3,5- "$work/dynamic/figure1_runs.csv") ||
      fail "the dynamic agent differs from the generated one"
    echo "ok: the dynamic agent's runs equal the generated agent's"
    ;;
  usage)
    # Every usage error: one line "rewardc_experiments: error: ...", status 2, nothing run.
    # usage "EXPECTED STDERR" ARGS...
    usage() {
      local expected="$1" status=0
      shift
      (cd "$work" && "$exe" "$@" > "$work/out.txt" 2> "$work/err.txt") || status=$?
      [ "$status" = 2 ] || fail "$*: status $status, expected 2"
      [ "$(cat "$work/err.txt")" = "rewardc_experiments: error: $expected" ] ||
        fail "$*: stderr '$(cat "$work/err.txt")', expected 'rewardc_experiments: error: $expected'"
      [ "$(wc -l < "$work/err.txt")" = 1 ] || fail "$*: more than one line on stderr"
      [ ! -s "$work/out.txt" ] || fail "$*: wrote to stdout"
      echo "ok: $* -> $expected"
    }
    usage "--seeds 0: expected an integer in 1 .. 100000" figure1 --seeds 0
    usage "--seeds -1: expected an integer in 1 .. 100000" fruit --seeds -1
    usage "--seeds 100001: expected an integer in 1 .. 100000" figure3 --seeds 100001
    usage "unknown option '--bogus'" --bogus
    usage "unknown option '--bogus' for figure3" figure3 --bogus
    usage "unknown option '--sedes' for fruit; did you mean '--seeds'?" fruit --sedes 3
    usage "unknown command 'fgure1'; did you mean 'figure1'?" fgure1
    usage "expected a command: figure1, figure3, fruit, fruit-hra or approximate"
    usage "--alphas abc: expected a number in [0, 1]" fruit-hra --alphas 0.1 abc
    usage "--epsilons 2: expected a number in [0, 1]" fruit-hra --epsilons 2
    usage "--alphas 0: a step size must be in (0, 1]" fruit-hra --alphas 0
    usage "unknown option '--alpha' for fruit-hra; did you mean '--alphas'?" fruit-hra --alpha 1
    usage "--fruits 11: expected an integer in 1 .. 10" fruit-hra --fruits 11
    usage "--steps -1: expected an integer in 1 .. 1000000000" figure3 --steps -1
    usage "--steps 99999999999999999999: expected an integer in 1 .. 1000000000" \
      figure3 --steps 99999999999999999999
    usage "--cap 0: expected an integer in 1 .. 1000000000" figure1 --cap 0
    usage "--mono-cap 1e9: expected an integer in 1 .. 1000000000" figure1 --mono-cap 1e9
    usage "--goals 400: expected an integer in 1 .. 399" figure1 --goals 1 400
    usage "--jobs 0: expected an integer in 1 .. 1024" fruit --jobs 0
    usage "--points 0: expected an integer in 1 .. 100000" figure3 --points 0
    usage "--merge on: expected off or auto" figure3 --merge on
    usage "--hold 0: expected an integer in 1 .. 1000" figure1 --hold 0
    usage "--grid-alphas 1.5: expected a number in [0, 1]" figure1 --grid --grid-alphas 0.5 1.5
    usage "--selection-seeds 0: expected an integer in 1 .. 100000" figure1 --selection-seeds 0
    usage "--rules paper: expected passing, literal or both" figure3 --rules paper
    usage "--horizon 0: expected an integer in 1 .. 1000000000" figure3 --horizon 0
    usage "--horizon-points -1: expected an integer in 0 .. 100000" figure3 --horizon-points -1
    usage "--merge yes: expected off or auto" fruit --merge yes
    usage "--episodes 2^10: expected an integer in 1 .. 1000000" fruit --episodes 2^10
    usage "--eval-episodes +5: expected an integer in 1 .. 1000000" fruit --eval-episodes +5
    usage "--alpha 2: expected a number in [0, 1]" fruit --alpha 2
    usage "--implementation gen: expected auto, generated or dynamic" figure1 --implementation gen
    usage "--shard -0/2: expected K/N with 0 <= K < N, e.g. 0/4 (Slurm: \$SLURM_ARRAY_TASK_ID/\$SLURM_ARRAY_TASK_COUNT)" \
      figure3 --shard -0/2
    [ ! -e "$work/experiments-out" ] || fail "a refused command wrote experiments-out"
    "$exe" figure1 --help > "$work/help.txt" || fail "figure1 --help: status $?"
    grep -q -- "--seeds INT=10" "$work/help.txt" || fail "figure1 --help does not show --seeds"
    echo "ok: figure1 --help, status 0"
    ;;
  approximate)
    # The approximate decomposition's experiment reduced: 3 goals, 2 seeds, small
    # budgets. Asserts the tables the analyses give and that the curves span the same budget;
    # how fast each agent learns is the full run's to measure (docs/experiments.md).
    "$exe" approximate --seeds 2 --goals 3 --cap 200000 --curve-points 6 --sid-steps 40000 \
      --sid-points 4 --no-progress --out "$work/out" --jobs 2
    grid="$work/out/approximate_grid.csv"
    sid="$work/out/approximate_sid.csv"
    cat "$grid" "$sid"
    # Equation 6 exact: one table over x, y and 3 goals (400 x 2^3 states, 4 actions); the
    # approximate split: 3 modules of 800 states, as equation 7's.
    check "$(value "$grid" 'agent=="eq6_exact"' table_entries)" "==" 12800 \
      "equation 6's exact decomposition is one table of 3,200 states"
    check "$(value "$grid" 'agent=="eq6_approx"' table_entries)" "==" \
      "$(value "$grid" 'agent=="eq7"' table_entries)" \
      "equation 6's approximate split has equation 7's tables"
    check "$(value "$grid" 'agent=="eq7"' own_reached)" "==" 2 \
      "equation 7 reaches its own criterion on both seeds"
    # Every agent's curve ends at the same budget, the cap.
    for agent in eq7 eq6_exact eq6_approx eq6_approx_merge; do
      last=$(awk -F, -v a="$agent" '$1 == a { t = $2 } END { print t }' \
        "$work/out/approximate_grid_curve.csv")
      check "$last" "==" 200000 "$agent's curve ends at the budget"
    done
    # SID: the exact agent fuses road and obstacles (10,077,696 states x 6 actions); the
    # approximate agent's tables are far smaller.
    check "$(value "$sid" 'agent=="sid_exact"' table_entries)" "==" 60466272 \
      "SID's exact decomposition fuses road and obstacles"
    check "$(value "$sid" 'agent=="sid_approx"' exact_over_entries)" ">=" 100 \
      "SID's approximate tables are at least 100x smaller"
    # A restart finds every run done and rewrites none of them.
    before=$(stamp "$work/out/runs")
    "$exe" approximate --seeds 2 --goals 3 --cap 200000 --curve-points 6 --sid-steps 40000 \
      --sid-points 4 --no-progress --out "$work/out" --jobs 2 > /dev/null
    [ "$before" == "$(stamp "$work/out/runs")" ] || fail "the restart rewrote a run"
    echo "ok: a restart rewrites no run"
    ;;
  *)
    fail "unknown case $case_name"
    ;;
esac
