# The fruit collection figure under HRA's protocol. Left, from fruit_hra_curve.csv: steps per
# greedy evaluation episode (on HRA's own evaluation layouts, the same for every agent and
# seed) against training episodes, the mean of the seeds with its 95% bootstrap interval, for
# HRA's tabular agent written out by hand, HRA's configuration in rewardc (plain, relabelled,
# relabelled and replayed), a tuned agent relabelled and replayed, and greatest mass with Q;
# the optimal tour's mean over HRA's 50 final layouts as a line. Right, from fruit_hra_paired.csv: each agent's steps over the
# optimal tour minus hra_reference's, paired by seed and layout, with its 95% interval, on
# HRA's 50 final layouts and on the fresh set.
# gnuplot -e "data='DIR'; out='DIR'" fruit_hra.gp
if (!exists("data")) data = "experiments-out"
if (!exists("out")) out = "docs/figures"
set datafile separator ","
file = data . "/fruit_hra_curve.csv"
paired = data . "/fruit_hra_paired.csv"
stats paired using (strcol(1) eq "hra" ? column(5) : NaN) name "opt" nooutput
stats paired using (strcol(1) eq "hra" ? 1 : NaN) name "rows" nooutput
agents = "hra_reference hra_configuration hra_configuration_relabel hra_configuration_relabel_replay nearest_neighbor_mean_relabel_replay greatest_mass_q"
pick(a, col) = strcol(1) eq a ? column(col) : NaN
# The paired panel's rows: one per agent, in the CSV's order, the first agent on top.
row(n) = rows_records - 1 - (n < rows_records ? n : n - rows_records)
hra(col) = strcol(1) eq "hra" ? column(col) : NaN
fresh(col) = strcol(1) eq "fresh" ? column(col) : NaN
do for [t in "svg pngcairo"] {
  if (t eq "svg") { set terminal svg size 1500,600 dynamic font "sans,12"; set output out . "/fruit_hra.svg" }
  if (t eq "pngcairo") { set terminal pngcairo size 1500,600 font "sans,11"; set output out . "/fruit_hra.png" }
  set termoption noenhanced
  set multiplot
  set size 0.55, 1
  set origin 0, 0
  set key top right
  set xlabel "training episodes (each of at most 300 steps)"
  set ylabel "steps per greedy evaluation episode (300: fruit left)"
  set logscale y
  set yrange [18:320]
  set xrange [*:*]
  set xtics autofreq
  unset ytics
  set ytics (20, 25, 30, 40, 60, 100, 200, 300)
  set grid
  set title "Fruit collection mini on HRA's protocol and evaluation layouts" noenhanced
  plot for [i=1:words(agents)] file using 2:(pick(word(agents, i), 4)):(pick(word(agents, i), 5)) \
         with filledcurves fs transparent solid 0.15 noborder lc i notitle, \
       for [i=1:words(agents)] file using 2:(pick(word(agents, i), 3)) with lines lw 2 lc i \
         title word(agents, i) noenhanced, \
       opt_mean with lines dt 2 lc rgb "black" \
         title sprintf("optimal tour, HRA's 50 final layouts (mean %.2f)", opt_mean) noenhanced
  set size 0.45, 1
  set origin 0.55, 0
  set rmargin 4
  unset logscale y
  set yrange [-3.2:rows_records - 0.3]
  set xrange [-0.04:0.06]
  set xtics 0.02
  unset ytics
  set ytics () font ",10"
  set xlabel "ratio minus hra_reference's (95%)" noenhanced
  unset ylabel
  set key bottom right
  set title "Paired against hra_reference" noenhanced
  set arrow 1 from 0, graph 0 to 0, graph 1 nohead lc rgb "black" dt 2
  plot paired every ::1 using (hra(11)):(row($0) + 0.15):(hra(12)):(hra(13)):ytic(2) \
         with xerrorbars pt 7 lc rgb "#1f77b4" title "HRA's 50 final layouts", \
       paired every ::1 using (fresh(11)):(row($0) - 0.15):(fresh(12)):(fresh(13)) \
         with xerrorbars pt 5 lc rgb "#d62728" title "500 fresh layouts"
  unset arrow 1
  unset rmargin
  unset multiplot
  unset output
}
