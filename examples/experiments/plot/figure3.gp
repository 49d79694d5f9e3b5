# Figure 3 from figure3.csv: average cumulative reward per step over training, nearest neighbor
# against greatest mass, and each with merging when the CSV has them (figure3 --merge auto), in
# the obstacles world and in the lights-only world, under the passing rules (top, the
# headline: no reward for standing still) and the paper's literal reward (bottom). Lines: the mean over the seeds; bands: its 95% bootstrap
# interval; thin dotted lines: the scripted drivers always_forward and stop_on_red (in the
# obstacles world they coincide). Two files: figure3.* over the whole run, figure3_horizon.* over the paper's horizon
# (the first `horizon` steps, 2,500 unless given), without the merging curves: nothing is
# merged in merging's warm-up (10,000 steps), so there they are the plain arbiters' curves.
# A third, figure3_advance.*: the share of steps so far whose action advanced the car (forward
# or a jump), the same panels and curves.
#   gnuplot -e "data='DIR'; out='DIR'" figure3.gp
if (!exists("data")) data = "experiments-out"
if (!exists("out")) out = "docs/figures"
if (!exists("horizon")) horizon = 2500
set datafile separator ","
set key bottom right box opaque noenhanced
set grid
file = data . "/figure3.csv"
# Columns: 1 world, 2 rules, 3 arbiter, 4 steps, 5 mean, 6 ci_low, 7 ci_high.
pick(w, r, a, col) = (strcol(1) eq w && strcol(2) eq r && strcol(3) eq a) ? column(col) : NaN
cap(r) = (r eq "passing" ? "passing rules (headline)" : "literal reward (the paper's)")
do for [view in "long horizon advance"] {
  name = (view eq "long" ? "figure3" : view eq "horizon" ? "figure3_horizon" : "figure3_advance")
  # The advance view plots column 20, advance_share, without bands.
  ycol = (view eq "advance" ? 20 : 5)
  do for [t in "svg pngcairo"] {
    if (t eq "svg") { set terminal svg size 1100,900 dynamic font "sans,12" noenhanced; set output out . "/" . name . ".svg" }
    if (t eq "pngcairo") { set terminal pngcairo size 1100,900 font "sans,11" noenhanced; set output out . "/" . name . ".png" }
    if (view ne "horizon") { set xrange [*:*]; set format x "%.0s%c"; unset bmargin; set key inside bottom right vertical maxrows auto samplen 4 spacing 1 } else { set xrange [0:horizon]; set format x "%.0f"; set key below horizontal maxrows 2 samplen 2 spacing 0.9; set bmargin 7 }
    set multiplot layout 2,2
    do for [r in "passing literal"] {
      do for [w in "obstacles lights"] {
        set title (w eq "obstacles" ? "SID, " . cap(r) . ": road and obstacles, no lights" : "SID, " . cap(r) . ": lights only")
        set xlabel "training steps"
        set ylabel (view eq "advance" ? "share of steps that advance the car, so far" : "average cumulative reward per step")
        if (view eq "advance") {
          set yrange [0:1.05]
          # One key, in the first panel's empty lower half; the curves are the same everywhere.
          if (r eq "passing" && w eq "obstacles") { set key inside bottom right } else { unset key }
          plot file using 4:(pick(w, r, "nearest_neighbor", ycol)) with lines lw 2 lc 1 title "nearest neighbor", \
               file using 4:(pick(w, r, "greatest_mass", ycol)) with lines lw 2 lc 2 title "greatest mass", \
               file using 4:(pick(w, r, "nearest_neighbor+merging", ycol)) with lines lw 2 lc 3 title "nearest neighbor + merging", \
               file using 4:(pick(w, r, "greatest_mass+merging", ycol)) with lines lw 2 dt 2 lc 4 title "greatest mass + merging", \
               file using 4:(pick(w, r, "stop_on_red", ycol)) with lines lw 1 dt 3 lc rgb "black" title "scripted: stop_on_red", \
               file using 4:(pick(w, r, "always_forward", ycol)) with lines lw 1 dt 4 lc rgb "gray40" title "scripted: always_forward"
          set yrange [*:*]
          set key
        } else { if (view eq "long") {
          plot file using 4:(pick(w, r, "nearest_neighbor", 6)):(pick(w, r, "nearest_neighbor", 7)) with filledcurves fs transparent solid 0.25 lc 1 notitle, \
               file using 4:(pick(w, r, "nearest_neighbor", 5)) with lines lw 2 lc 1 title "nearest neighbor", \
               file using 4:(pick(w, r, "greatest_mass", 6)):(pick(w, r, "greatest_mass", 7)) with filledcurves fs transparent solid 0.25 lc 2 notitle, \
               file using 4:(pick(w, r, "greatest_mass", 5)) with lines lw 2 lc 2 title "greatest mass", \
               file using 4:(pick(w, r, "nearest_neighbor+merging", 6)):(pick(w, r, "nearest_neighbor+merging", 7)) with filledcurves fs transparent solid 0.25 lc 3 notitle, \
               file using 4:(pick(w, r, "nearest_neighbor+merging", 5)) with lines lw 2 lc 3 title "nearest neighbor + merging", \
               file using 4:(pick(w, r, "greatest_mass+merging", 6)):(pick(w, r, "greatest_mass+merging", 7)) with filledcurves fs transparent solid 0.25 lc 4 notitle, \
               file using 4:(pick(w, r, "greatest_mass+merging", 5)) with lines lw 2 dt 2 lc 4 title "greatest mass + merging", \
               file using 4:(pick(w, r, "stop_on_red", 5)) with lines lw 1 dt 3 lc rgb "black" title "scripted: stop_on_red", \
               file using 4:(pick(w, r, "always_forward", 5)) with lines lw 1 dt 4 lc rgb "gray40" title "scripted: always_forward"
        } else {
          plot file using 4:(pick(w, r, "nearest_neighbor", 6)):(pick(w, r, "nearest_neighbor", 7)) with filledcurves fs transparent solid 0.25 lc 1 notitle, \
               file using 4:(pick(w, r, "nearest_neighbor", 5)) with lines lw 2 lc 1 title "nearest neighbor", \
               file using 4:(pick(w, r, "greatest_mass", 6)):(pick(w, r, "greatest_mass", 7)) with filledcurves fs transparent solid 0.25 lc 2 notitle, \
               file using 4:(pick(w, r, "greatest_mass", 5)) with lines lw 2 lc 2 title "greatest mass", \
               file using 4:(pick(w, r, "stop_on_red", 5)) with lines lw 1 dt 3 lc rgb "black" title "scripted: stop_on_red", \
               file using 4:(pick(w, r, "always_forward", 5)) with lines lw 1 dt 4 lc rgb "gray40" title "scripted: always_forward"
        } }
      }
    }
    unset multiplot
    unset output
  }
}
