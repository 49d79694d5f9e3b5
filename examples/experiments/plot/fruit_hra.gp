# The fruit collection figure under HRA's protocol, from fruit_hra_curve.csv: steps per greedy
# evaluation episode against training episodes, mean of the seeds with its 95% bootstrap
# interval, for HRA's tabular agent written out by hand, HRA's configuration in rewardc, and
# the best of rewardc's tuned agents, with and without relabelling; the optimal tour's mean as a line.
# gnuplot -e "data='DIR'; out='DIR'" fruit_hra.gp
if (!exists("data")) data = "experiments-out"
if (!exists("out")) out = "docs/figures"
set datafile separator ","
set key top right
set xlabel "training episodes (each of at most 300 steps)"
set ylabel "steps per greedy evaluation episode (300: fruit left)"
set logscale y
set yrange [24:320]
set ytics (25, 27, 30, 40, 60, 100, 200, 300)
set grid
set title "Fruit collection mini, HRA's protocol: 5 greedy episodes before each training episode"
file = data . "/fruit_hra_curve.csv"
summary = data . "/fruit_hra.csv"
# The optimal tour's mean over every evaluation episode: steps / ratio of the reference.
stats summary using (strcol(1) eq "hra_reference" ? column(9) / column(12) : NaN) name "opt" nooutput
agents = "hra_reference hra_configuration hra_configuration_relabel greatest_mass_mean nearest_neighbor_q_relabel greatest_mass_q"
pick(a, col) = strcol(1) eq a ? column(col) : NaN
do for [t in "svg pngcairo"] {
  if (t eq "svg") { set terminal svg size 1000,550 dynamic font "sans,12"; set output out . "/fruit_hra.svg" }
  if (t eq "pngcairo") { set terminal pngcairo size 1000,550 font "sans,11"; set output out . "/fruit_hra.png" }
  plot for [i=1:words(agents)] file using 2:(pick(word(agents, i), 4)):(pick(word(agents, i), 5)) \
         with filledcurves fs transparent solid 0.15 noborder lc i notitle, \
       for [i=1:words(agents)] file using 2:(pick(word(agents, i), 3)) with lines lw 2 lc i \
         title word(agents, i) noenhanced, \
       opt_mean with lines dt 2 lc rgb "black" title sprintf("optimal tour (mean %.2f)", opt_mean) noenhanced
  unset output
}
