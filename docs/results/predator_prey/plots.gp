set terminal pngcairo size 840,360 font 'Sans,10'
set output 'docs/results/predator_prey/curves.png'
set multiplot layout 1,2 title 'PREDATOR_PREY, 1 seeds' noenhanced
set xlabel 'environment steps (millions)'
set ylabel 'mean episode return (last 100 episodes)'
set key bottom right
set grid
set title 'level 0'
plot 'docs/results/predator_prey/curve_baseline_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#1f77b4' notitle, 'docs/results/predator_prey/curve_baseline_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#1f77b4' title 'baseline', 'docs/results/predator_prey/curve_pse_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#d62728' notitle, 'docs/results/predator_prey/curve_pse_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#d62728' title 'pse', 'docs/results/predator_prey/curve_pse-d4_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#2ca02c' notitle, 'docs/results/predator_prey/curve_pse-d4_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#2ca02c' title 'pse-d4', 'docs/results/predator_prey/curve_se_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#9467bd' notitle, 'docs/results/predator_prey/curve_se_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#9467bd' title 'se'
set title 'level 8'
plot 'docs/results/predator_prey/curve_baseline_l8.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#1f77b4' notitle, 'docs/results/predator_prey/curve_baseline_l8.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#1f77b4' title 'baseline', 'docs/results/predator_prey/curve_pse_l8.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#d62728' notitle, 'docs/results/predator_prey/curve_pse_l8.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#d62728' title 'pse', 'docs/results/predator_prey/curve_pse-d4_l8.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#2ca02c' notitle, 'docs/results/predator_prey/curve_pse-d4_l8.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#2ca02c' title 'pse-d4', 'docs/results/predator_prey/curve_se_l8.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#9467bd' notitle, 'docs/results/predator_prey/curve_se_l8.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#9467bd' title 'se'
unset multiplot
set terminal pngcairo size 520,380 font 'Sans,10'
set output 'docs/results/predator_prey/final_vs_level.png'
set title 'final return against symmetry-breaking level (mean ± std over seeds)'
set xlabel 'level'
set ylabel 'final mean episode return'
set key bottom left
set offsets 0.3,0.3,0,0
plot '< grep "^baseline " docs/results/predator_prey/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '#1f77b4' title 'baseline', '< grep "^pse " docs/results/predator_prey/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '#d62728' title 'pse', '< grep "^pse-d4 " docs/results/predator_prey/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '#2ca02c' title 'pse-d4', '< grep "^se " docs/results/predator_prey/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '#9467bd' title 'se'
