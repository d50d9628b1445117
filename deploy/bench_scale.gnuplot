# Steps per second of the lockstep DDS run against the number of agent processes (skein-bench
# --e2e writes datafile). Usage: gnuplot -e "datafile='bench_scale.dat'; outfile='x.png'" this
set terminal pngcairo size 1000,650 font ",12" noenhanced
set output outfile
set title "Lockstep mission, one process per UAV on 2 cores: steps per second against N"
set xlabel "agent processes N"
set ylabel "steps per second (400 steps)"
set logscale xy
set grid
set key top right
set xtics (5, 10, 20, 50)
set xrange [4:60]
set y2label "CPU seconds per step (all processes)"
set y2tics
set logscale y2
plot datafile using 1:2 with linespoints lw 2 pt 7 title "steps/s, simple discovery", \
     datafile using 1:3 with linespoints lw 2 pt 5 title "steps/s, discovery server", \
     datafile using 1:4 axes x1y2 with linespoints dt 2 pt 6 title "CPU s/step, simple (right axis)"
