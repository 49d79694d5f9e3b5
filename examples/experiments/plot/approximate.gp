# The approximate decomposition's figure (docs/experiments.md) from approximate_grid_curve.csv
# and approximate_sid_curve.csv. Left: equation 6's grid world, the greedy policy's mean steps
# over the shortest tour's (median and quartiles over the seeds; an unfinished episode counts
# its 1,000 steps), against training steps on a log axis. Right: SID with one coupled term,
# the spec's reward per step since the previous point (mean of the seeds, 95% bootstrap band).
# gnuplot -e "data='DIR'; out='DIR'" approximate.gp
if (!exists("data")) data = "experiments-out"
if (!exists("out")) out = "docs/figures"
set datafile separator ","
grid_file = data . "/approximate_grid_curve.csv"
sid_file = data . "/approximate_sid_curve.csv"
grid_agents = "eq7 eq6_exact eq6_approx eq6_approx_merge eq6_approx_merge_preactivate"
sid_agents = "sid_exact sid_approx sid_approx_merge sid_approx_merge_preactivate"
pick(a, col) = strcol(1) eq a ? column(col) : NaN
do for [t in "svg pngcairo"] {
  if (t eq "svg") { set terminal svg size 1200,500 dynamic font "sans,12"; set output out . "/approximate.svg" }
  if (t eq "pngcairo") { set terminal pngcairo size 1200,500 font "sans,11"; set output out . "/approximate.png" }
  set multiplot layout 1,2
  set grid
  set key center right
  set logscale x
  set xrange [800:4e6]
  set format x "10^{%L}"
  set logscale y
  set xlabel "training steps"
  set ylabel "greedy mean steps / shortest tour"
  set yrange [0.9:20]
  set title "Equation 6 grid world, 10 goals (median, quartiles; 10 seeds)"
  plot for [i=1:words(grid_agents)] grid_file using 2:(pick(word(grid_agents, i), 5)):(pick(word(grid_agents, i), 4)):(pick(word(grid_agents, i), 6)) with yerrorlines lw 2 pt i lc i title word(grid_agents, i) noenhanced, \
    1 / 0.9 with lines dt 3 lc rgb "gray40" title "criterion (1/0.9)"
  unset logscale x
  unset logscale y
  set autoscale x
  set autoscale y
  set format x "%g"
  set xlabel "training steps (millions)"
  set ylabel "spec reward per step (window)"
  set key bottom right
  set title "SID with one coupled term (mean, 95% bootstrap band; 10 seeds)"
  plot for [i=1:words(sid_agents)] sid_file using ($2/1e6):(pick(word(sid_agents, i), 5)):(pick(word(sid_agents, i), 6)) with filledcurves fs transparent solid 0.2 lc i notitle, \
    for [i=1:words(sid_agents)] sid_file using ($2/1e6):(pick(word(sid_agents, i), 4)) with lines lw 2 lc i title word(sid_agents, i) noenhanced
  unset multiplot
  unset output
}
