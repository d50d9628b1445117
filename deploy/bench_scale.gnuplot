# Steps per second of the lockstep DDS run against the number of agent processes (skein-bench
# --e2e writes datafile: n, steps/s of relayed/simple, relayed/server, direct/simple,
# direct/server, then CPU s/step in the same order). Usage:
#   gnuplot -e "datafile='bench_scale.dat'; outfile='x.png'" this
set terminal pngcairo size 1000,650 font ",12" noenhanced
set output outfile
set title "Lockstep mission, one process per UAV on 2 cores: steps per second against N"
set xlabel "agent processes N"
set ylabel "steps per second (400 steps)"
set logscale xy
set grid
set key bottom left
set xtics (5, 10, 20, 50)
set xrange [4:60]
set y2label "CPU seconds per step (all processes)"
set y2tics
set logscale y2
plot datafile using 1:2 with linespoints lw 2 pt 7 lc 1 title "steps/s, plans relayed, simple discovery", \
     datafile using 1:3 with linespoints lw 2 pt 5 lc 2 title "steps/s, plans relayed, discovery server", \
     datafile using 1:4 with linespoints lw 2 pt 7 lc 3 title "steps/s, plans direct, simple discovery", \
     datafile using 1:5 with linespoints lw 2 pt 5 lc 4 title "steps/s, plans direct, discovery server", \
     datafile using 1:6 axes x1y2 with linespoints dt 2 pt 6 lc 1 title "CPU s/step, relayed, simple (right axis)", \
     datafile using 1:8 axes x1y2 with linespoints dt 2 pt 6 lc 3 title "CPU s/step, direct, simple (right axis)"
