#!/bin/sh
# The paper's Figure 6 (wildlife monitoring: MPN, EQ-MPN, MPN-PSE at levels 0, 4, 8) on the
# current build, with settings chosen on seeds nobody reports (issue 32):
#   bench/wildlife_fig6.sh tune OUT      # seeds 1-2: MPN and MPN-PSE with three beta settings (~15 min, 2 cores)
#   bench/wildlife_fig6.sh heldout OUT   # seeds 3-7 on configs/wildlife.pbtxt as committed (~40 min)
# tune writes OUT/tune/{A,B,C}.pbtxt (configs/wildlife.pbtxt with beta at the default 1e-3/5e-4,
# half and double; d_threshold 0.6 keeps PSE on at every level) and one grid per setting under OUT/tune;
# compare their summary.json, freeze the choice in configs/wildlife.pbtxt, then run heldout, which
# records seeds 1-2 as the tuning seeds in OUT/heldout/summary.json. Both run two jobs at a time, so
# wall times compare within a grid. Reproduce a single run: pse train --config configs/wildlife.pbtxt
# --variant mpn-pse --level 4 --seed 3 (every random stream derives from the seed).
set -eu
STAGE=$1
OUT=${2:-runs/wildlife_fig6}
PSE=${PSE:-build/bin/pse}
case "$STAGE" in
  tune)
    mkdir -p "$OUT/tune"
    for setting in A:0.001:0.0005 B:0.0005:0.00025 C:0.002:0.001; do
      name=${setting%%:*}; betas=${setting#*:}; b1=${betas%%:*}; b2=${betas#*:}
      # The config's own beta lines out, the setting's in after d_threshold (a field given twice is an error).
      sed -e '/^  beta_augment:/d' -e '/^  beta_loss:/d' \
          -e "s/^  d_threshold: 0.6$/  d_threshold: 0.6\n  beta_augment: $b1\n  beta_loss: $b2/" \
          configs/wildlife.pbtxt > "$OUT/tune/$name.pbtxt"
      [ "$(grep -c '^  beta_' "$OUT/tune/$name.pbtxt")" = 2 ] && grep -q "^  beta_augment: $b1$" "$OUT/tune/$name.pbtxt" ||
        { echo "wildlife_fig6: could not set beta in $OUT/tune/$name.pbtxt (no 'd_threshold: 0.6' line?)" >&2; exit 1; }
      variants=mpn-pse
      [ "$name" = A ] && variants=mpn,mpn-pse
      "$PSE" experiment --config "$OUT/tune/$name.pbtxt" --variants "$variants" --levels 0,4,8 --seeds 2 --jobs 2 \
        --out "$OUT/tune/$name"
    done ;;
  heldout)
    "$PSE" experiment --config configs/wildlife.pbtxt --variants mpn,eq-mpn,mpn-pse --levels 0,4,8 --seeds 5 \
      --first-seed 3 --tuned-on 1,2 --jobs 2 --out "$OUT/heldout" ;;
  *) echo "usage: bench/wildlife_fig6.sh tune|heldout [OUT]" >&2; exit 2 ;;
esac
