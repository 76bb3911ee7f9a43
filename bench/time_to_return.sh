#!/bin/sh
# Time to pse train's returns, recomputed from the runs `pse bench pipeline --keep DIR` kept, with a
# trailing window of your choice (the bench's own is max(5 s, 5 % of pse train's seconds)):
#   bench/time_to_return.sh DIR WINDOW_S [EARLY_FRACTION]
# For each seed folder DIR/0-S it reads train/train.csv (wall_s, mean_return) and up2/status.csv
# (seconds, mean_return), takes pse train's trailing means at EARLY_FRACTION (0.25) of its run and at
# its end as the targets, and prints when each run's trailing mean first reaches each target, and
# the service's time over pse train's. A long window reads a noisy curve (formation change's
# returns swing by ±50 within seconds) as its level rather than its peaks. pse train's times here leave out
# its start-up (the bench adds the few seconds before its first row), so these ratios read a few per cent
# higher than the bench's: a check of how a window changes the reading, not a replacement.
set -eu
DIR=$1
WINDOW=$2
EARLY=${3:-0.25}
for seed_dir in "$DIR"/0-*; do
  [ -f "$seed_dir/train/train.csv" ] && [ -f "$seed_dir/up2/status.csv" ] || continue
  # Both curves as "seconds return" lines, from the first row with an episode behind its return (before, the
  # return is empty; in files before 2026-12-25 it read 0): pse train's wall_s found by its name, episodes its 3rd column, mean_return its 4th; the
  # status's seconds its 1st, mean_return its 4th, trained_steps its 16th.
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "wall_s") w = i } NR > 1 && $3 > 0 { print $w, $4 }' \
    "$seed_dir/train/train.csv" > "$seed_dir/.train_curve"
  awk -F, 'NR > 1 && $16 > 0 && $4 != "" { print $1, $4 }' "$seed_dir/up2/status.csv" > "$seed_dir/.svc_curve"
  awk -v window="$WINDOW" -v early="$EARLY" -v seed="${seed_dir##*/0-}" '
    function trailing(curve, n, t,    i, sum, k) {
      sum = 0; k = 0
      for (i = 1; i <= n; ++i) if (curve == 1 ? (ts[i] <= t && ts[i] > t - window) : (ss[i] <= t && ss[i] > t - window)) {
        sum += (curve == 1 ? tr[i] : sr[i]); ++k
      }
      return k >= 3 ? sum / k : -1e300
    }
    function reach(curve, n, target,    i, t) {
      for (i = 1; i <= n; ++i) { t = (curve == 1 ? ts[i] : ss[i]); if (trailing(curve, n, t) >= target) return t }
      return -1
    }
    FNR == 1 { ++file }
    file == 1 { ++nt; ts[nt] = $1; tr[nt] = $2 }
    file == 2 { ++ns; ss[ns] = $1; sr[ns] = $2 }
    END {
      end = ts[nt]
      e = trailing(1, nt, early * end); l = trailing(1, nt, end)
      te = reach(1, nt, e); tl = reach(1, nt, l); se = reach(2, ns, e); sl = reach(2, ns, l)
      printf "seed %s, window %g s: targets %.1f (at %.0f s) and %.1f (at %.0f s); pse train reached them at %.1f s and %.1f s, ", seed, window, e, early * end, l, end, te, tl
      printf "the service at %s and %s; ratios %s and %s; service - pse train at %.0f s: %+.1f\n", \
        (se < 0 ? "never" : sprintf("%.1f s", se)), (sl < 0 ? "never" : sprintf("%.1f s", sl)), \
        (se < 0 ? sprintf("> %.2f", ss[ns] / te) : sprintf("%.2f", se / te)), (sl < 0 ? sprintf("> %.2f", ss[ns] / tl) : sprintf("%.2f", sl / tl)), \
        end, trailing(2, ns, end) - l
    }' "$seed_dir/.train_curve" "$seed_dir/.svc_curve"
  rm -f "$seed_dir/.train_curve" "$seed_dir/.svc_curve"
done
