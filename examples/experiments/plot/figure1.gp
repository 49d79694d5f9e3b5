# Figure 1 from figure1.csv: training steps to the criterion against the number of goals, the
# Kaplan-Meier median over the seeds (bars: Kaplan-Meier quartiles; a bar that ends on the cap
# line: the third quartile was not reached). Left, the headline: every agent against one
# reference, the perfect nearest-neighbor agent of its layout (the paper's criterion); middle,
# against the shortest tour; right, each agent against its own perfect agent (a modular
# agent's arbiter over the exact module values; the monolithic agent's discounted-optimal
# walk). Points without a median (not reached, converged failure) are not drawn.
#   gnuplot -e "data='DIR'; out='DIR'" figure1.gp  (writes figure1.png/.svg)
if (!exists("data")) data = "experiments-out"
if (!exists("out")) out = "docs/figures"
set datafile separator ","
set datafile missing ""
set logscale y
set logscale x
set xtics (1, 2, 3, 5, 10, 20, 30, 50)
set xrange [0.9:55]
set yrange [20000:80000000]
set format y "%.0s%c"
set grid
set xlabel "number of goals"
file = data . "/figure1.csv"
agents = "mono_q nn_q gm_q nn_sarsa gm_sarsa nn_gg gm_gg"
titles = "'monolithic Q' 'nearest neighbor, Q' 'greatest mass, Q' 'nearest neighbor, Sarsa' 'greatest mass, Sarsa' 'nearest neighbor, global greedy' 'greatest mass, global greedy'"
# Column numbers of figure1.csv.
c_cap = 8; c_q1 = 9; c_med = 10; c_q3 = 11
c_own_med = 16; c_own_q1 = 17; c_own_q3 = 18
c_nn_med = 30; c_nn_q1 = 31; c_nn_q3 = 32
num(c) = strcol(c) eq "" ? NaN : column(c)
upper(c) = strcol(c) eq "" ? column(c_cap) : column(c)
pick(a, c) = strcol(1) eq a ? num(c) : NaN
pickup(a, c) = strcol(1) eq a ? upper(c) : NaN
do for [t in "svg pngcairo"] {
  if (t eq "svg") { set terminal svg size 1800,620 dynamic font "sans,12"; set output out . "/figure1.svg" }
  if (t eq "pngcairo") { set terminal pngcairo size 1800,620 font "sans,11"; set output out . "/figure1.png" }
  set multiplot layout 1,3 title "Grid world 20 x 20, each agent at its best (alpha, epsilon): training steps until the greedy policy's steps are within 1/0.9 of the reference, 3 evaluations in a row" noenhanced
  set arrow 1 from graph 0, first 2000000 to graph 1, first 2000000 nohead dt 2 lc rgb "gray40"
  set label 1 "modular cap 2M" at first 1, first 2500000 tc rgb "gray40"
  set arrow 2 from graph 0, first 50000000 to graph 1, first 50000000 nohead dt 3 lc rgb "gray40"
  set label 2 "monolithic cap 50M" at first 1, first 62000000 tc rgb "gray40"
  set title "headline, one reference: the perfect nearest-neighbor agent (the paper's)" noenhanced
  set ylabel "training steps to criterion (Kaplan-Meier median; bars: quartiles)"
  set key top left box opaque font ",10"
  plot for [i=1:words(agents)] file using 2:(pick(word(agents, i), c_nn_med)):(pick(word(agents, i), c_nn_q1)):(pickup(word(agents, i), c_nn_q3)) \
       with yerrorlines lw 2 pt i title word(titles, i) noenhanced
  set title "reference: the shortest tour (grid distances)" noenhanced
  unset ylabel
  set key off
  plot for [i=1:words(agents)] file using 2:(pick(word(agents, i), c_med)):(pick(word(agents, i), c_q1)):(pickup(word(agents, i), c_q3)) \
       with yerrorlines lw 2 pt i title word(titles, i) noenhanced
  set title "reference: each agent's own perfect agent (its exact values)" noenhanced
  plot for [i=1:words(agents)] file using 2:(pick(word(agents, i), c_own_med)):(pick(word(agents, i), c_own_q1)):(pickup(word(agents, i), c_own_q3)) \
       with yerrorlines lw 2 pt i title word(titles, i) noenhanced
  unset multiplot
  unset output
}
