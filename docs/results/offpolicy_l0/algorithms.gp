# QMIX, MADDPG and MAPPO baselines on navigation, level 0 (mean ± std over seeds).
set terminal pngcairo size 640,400 font 'Sans,10'
set output 'docs/results/offpolicy_algorithms.png'
set title 'navigation, level 0: baselines (training episodes; mean ± std over seeds)' noenhanced
set xlabel 'environment steps (millions)'
set ylabel 'mean episode return (last 100 episodes)'
set key bottom right
set grid
set xrange [0:1]
set yrange [-230:-110]
plot 'docs/results/offpolicy_l0/mappo_baseline_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#7f7f7f' notitle, \
     'docs/results/offpolicy_l0/mappo_baseline_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#7f7f7f' title 'MAPPO (3 seeds)', \
     'docs/results/offpolicy_l0/qmix/curve_baseline_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#1f77b4' notitle, \
     'docs/results/offpolicy_l0/qmix/curve_baseline_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#1f77b4' title 'QMIX (3 seeds)', \
     'docs/results/offpolicy_l0/maddpg/curve_baseline_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#ff7f0e' notitle, \
     'docs/results/offpolicy_l0/maddpg/curve_baseline_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#ff7f0e' title 'MADDPG (3 seeds)', \
     'docs/results/offpolicy_l0/maddpg_st64_baseline_l0.dat' using ($1/1e6):2 with lines lw 1 dt 3 lc rgb '#ff7f0e' title 'MADDPG before: straight-through, 64 units (1 seed)', \
     -208.8 with lines dt 2 lc rgb '#000000' title 'random (pse eval --random)'
