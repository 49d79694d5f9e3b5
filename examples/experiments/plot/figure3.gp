# Figure 3 from figure3.csv: average cumulative reward per step over training, nearest neighbor
# against greatest mass, and each with merging when the CSV has them (figure3 --merge auto),
# in the obstacles world and in the lights-only world (mean of the seeds; band: quartiles). gnuplot -e "data='DIR'; out='DIR'" figure3.gp
if (!exists("data")) data = "experiments-out"
if (!exists("out")) out = "docs/figures"
set datafile separator ","
set key bottom right box opaque
set xlabel "training steps"
set ylabel "average cumulative reward per step"
set grid
set format x "%.0s%c"
file = data . "/figure3.csv"
pick(w, a, col) = (strcol(1) eq w && strcol(2) eq a) ? column(col) : NaN
do for [t in "svg pngcairo"] {
  if (t eq "svg") { set terminal svg size 1100,500 dynamic font "sans,12"; set output out . "/figure3.svg" }
  if (t eq "pngcairo") { set terminal pngcairo size 1100,500 font "sans,11"; set output out . "/figure3.png" }
  set multiplot layout 1,2
  do for [w in "obstacles lights"] {
    set title (w eq "obstacles" ? "SID: road and obstacles, no lights" : "SID: lights only")
    plot file using 3:(pick(w, "nearest_neighbor", 5)):(pick(w, "nearest_neighbor", 7)) with filledcurves fs transparent solid 0.2 lc 1 notitle, \
         file using 3:(pick(w, "nearest_neighbor", 4)) with lines lw 2 lc 1 title "nearest neighbor", \
         file using 3:(pick(w, "greatest_mass", 5)):(pick(w, "greatest_mass", 7)) with filledcurves fs transparent solid 0.2 lc 2 notitle, \
         file using 3:(pick(w, "greatest_mass", 4)) with lines lw 2 lc 2 title "greatest mass", \
         file using 3:(pick(w, "nearest_neighbor+merging", 5)):(pick(w, "nearest_neighbor+merging", 7)) with filledcurves fs transparent solid 0.2 lc 3 notitle, \
         file using 3:(pick(w, "nearest_neighbor+merging", 4)) with lines lw 2 lc 3 title "nearest neighbor + merging", \
         file using 3:(pick(w, "greatest_mass+merging", 4)) with lines lw 2 dt 2 lc 4 title "greatest mass + merging"
  }
  unset multiplot
  unset output
}
