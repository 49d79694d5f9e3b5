# Figure 1 from figure1.csv: median training steps to the criterion (bars: quartiles) against
# the number of goals. gnuplot -e "data='DIR'; out='DIR'" figure1.gp  (writes figure1.png/.svg)
if (!exists("data")) data = "experiments-out"
if (!exists("out")) out = "docs/figures"
set datafile separator ","
set key outside right top box
set logscale y
# Log x: 1 .. 10 goals (every agent) take half the width, 20 .. 50 (modular only) the rest.
set logscale x
set xtics (1, 2, 3, 5, 10, 20, 30, 50)
set xrange [0.9:55]
# A censored run counts at its cap: medians on this line are lower bounds.
set arrow from graph 0, first 2000000 to graph 1, first 2000000 nohead dt 2 lc rgb "gray40"
set label "modular cap (2,000,000): censored" at first 1, first 2600000 tc rgb "gray40"
# figure1.csv marks these points unallocatable; the size is MonolithicAgent's refusal (note).
set label "monolithic Q, 20 to 50 goals: its table cannot be allocated\n(12.5 GiB at 20 goals; the limit is 4 GiB)" at first 5, first 17000 tc rgb "#9400d3"
set xlabel "number of goals"
set ylabel "training steps to criterion (median; bars: quartiles)"
set title "Grid world 20 x 20: time to criterion (90% of the perfect nearest-neighbor agent)"
set grid
file = data . "/figure1.csv"
agents = "mono_q nn_q gm_q nn_sarsa gm_sarsa nn_gg gm_gg"
titles = "'monolithic Q' 'nearest neighbor, Q' 'greatest mass, Q' 'nearest neighbor, Sarsa' 'greatest mass, Sarsa' 'nearest neighbor, global greedy' 'greatest mass, global greedy'"
pick(a, col) = (strcol(1) eq a && strcol(10) ne "") ? column(col) : NaN
do for [t in "svg pngcairo"] {
  if (t eq "svg") { set terminal svg size 1100,600 dynamic font "sans,12"; set output out . "/figure1.svg" }
  if (t eq "pngcairo") { set terminal pngcairo size 1100,600 font "sans,11"; set output out . "/figure1.png" }
  plot for [i=1:words(agents)] file using 2:(pick(word(agents, i), 10)):(pick(word(agents, i), 9)):(pick(word(agents, i), 11)) \
       with yerrorlines lw 2 pt i title word(titles, i)
  unset output
}
