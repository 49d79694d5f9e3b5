# The fruit collection figure from fruit.csv: fruits eaten per greedy episode (of 5) against
# training episodes, mean of the seeds; the +merging agents when the CSV has them (fruit
# --merge auto). gnuplot -e "data='DIR'; out='DIR'" fruit.gp
if (!exists("data")) data = "experiments-out"
if (!exists("out")) out = "docs/figures"
set datafile separator ","
set key outside right
set xlabel "training episodes"
set ylabel "fruits eaten per greedy episode (of 5)"
set yrange [0:5.2]
set grid
set title "Fruit collection mini: modular agents (arbiter, learner) and a monolithic Q-learner"
file = data . "/fruit.csv"
agents = "nearest_neighbor_q nearest_neighbor_sarsa nearest_neighbor_global_greedy greatest_mass_q greatest_mass_sarsa greatest_mass_global_greedy min_worst_loss_q min_worst_loss_sarsa min_worst_loss_global_greedy monolithic_q nearest_neighbor_q+merging greatest_mass_q+merging min_worst_loss_q+merging"
pick(a, col) = strcol(1) eq a ? column(col) : NaN
do for [t in "svg pngcairo"] {
  if (t eq "svg") { set terminal svg size 1000,550 dynamic font "sans,12"; set output out . "/fruit.svg" }
  if (t eq "pngcairo") { set terminal pngcairo size 1000,550 font "sans,11"; set output out . "/fruit.png" }
  plot for [i=1:words(agents)] file using 2:(pick(word(agents, i), 3)) with linespoints lw 2 pt i title word(agents, i) noenhanced
  unset output
}
