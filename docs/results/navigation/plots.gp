set terminal pngcairo size 1260,360 font 'Sans,10'
set output 'docs/results/navigation/curves.png'
set multiplot layout 1,3 title 'NAVIGATION, 2 seeds' noenhanced
set xlabel 'environment steps (millions)'
set ylabel 'mean episode return (last 100 episodes)'
set key bottom right
set grid
set title 'level 0'
plot 'docs/results/navigation/curve_baseline_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#1f77b4' notitle, 'docs/results/navigation/curve_baseline_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#1f77b4' title 'baseline', 'docs/results/navigation/curve_pse_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#d62728' notitle, 'docs/results/navigation/curve_pse_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#d62728' title 'pse', 'docs/results/navigation/curve_pse-d4_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#2ca02c' notitle, 'docs/results/navigation/curve_pse-d4_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#2ca02c' title 'pse-d4', 'docs/results/navigation/curve_se_l0.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#9467bd' notitle, 'docs/results/navigation/curve_se_l0.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#9467bd' title 'se'
set title 'level 4'
plot 'docs/results/navigation/curve_baseline_l4.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#1f77b4' notitle, 'docs/results/navigation/curve_baseline_l4.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#1f77b4' title 'baseline', 'docs/results/navigation/curve_pse_l4.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#d62728' notitle, 'docs/results/navigation/curve_pse_l4.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#d62728' title 'pse', 'docs/results/navigation/curve_pse-d4_l4.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#2ca02c' notitle, 'docs/results/navigation/curve_pse-d4_l4.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#2ca02c' title 'pse-d4', 'docs/results/navigation/curve_se_l4.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#9467bd' notitle, 'docs/results/navigation/curve_se_l4.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#9467bd' title 'se'
set title 'level 8'
plot 'docs/results/navigation/curve_baseline_l8.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#1f77b4' notitle, 'docs/results/navigation/curve_baseline_l8.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#1f77b4' title 'baseline', 'docs/results/navigation/curve_pse_l8.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#d62728' notitle, 'docs/results/navigation/curve_pse_l8.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#d62728' title 'pse', 'docs/results/navigation/curve_pse-d4_l8.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#2ca02c' notitle, 'docs/results/navigation/curve_pse-d4_l8.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#2ca02c' title 'pse-d4', 'docs/results/navigation/curve_se_l8.dat' using ($1/1e6):($2-$3):($2+$3) with filledcurves fs transparent solid 0.2 lc rgb '#9467bd' notitle, 'docs/results/navigation/curve_se_l8.dat' using ($1/1e6):2 with lines lw 2 lc rgb '#9467bd' title 'se'
unset multiplot
set terminal pngcairo size 520,380 font 'Sans,10'
set output 'docs/results/navigation/final_vs_level.png'
set title 'final return against symmetry-breaking level (mean ± std over seeds)'
set xlabel 'level'
set ylabel 'final mean episode return'
set key bottom left
set offsets 0.3,0.3,0,0
plot '< grep "^baseline " docs/results/navigation/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '#1f77b4' title 'baseline', '< grep "^pse " docs/results/navigation/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '#d62728' title 'pse', '< grep "^pse-d4 " docs/results/navigation/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '#2ca02c' title 'pse-d4', '< grep "^se " docs/results/navigation/final_vs_level.dat' using 2:3:4 with yerrorlines lw 2 lc rgb '#9467bd' title 'se'
