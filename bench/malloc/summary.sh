#!/bin/sh
# Paired ratios B / A of ab.sh's train.txt (or its first version's output, kinds train and up): mean, sample
# standard deviation (n - 1) and a 95 % t interval of the mean.
# usage: bench/malloc/summary.sh FILE
awk '
  /^#/ || NF < 4 { next }
  { v[$2, $1, $3] = $4; kinds[$2] = 1; if ($1 + 1 > n[$2]) n[$2] = $1 + 1 }
  END {
    # t(0.975, df) for df 1 … 30; 1.96 beyond.
    split("12.706 4.303 3.182 2.776 2.571 2.447 2.365 2.306 2.262 2.228 2.201 2.179 2.160 2.145 2.131 " \
          "2.120 2.110 2.101 2.093 2.086 2.080 2.074 2.069 2.064 2.060 2.056 2.052 2.048 2.045 2.042", t, " ")
    for (k in kinds) {
      m = 0; c = 0; list = ""
      for (i = 0; i < n[k]; ++i) if ((k, i, "A") in v && (k, i, "B") in v && v[k, i, "A"] > 0) {
        r[c++] = v[k, i, "B"] / v[k, i, "A"]; m += r[c - 1]; list = list sprintf(" %.3f", r[c - 1])
      }
      if (c < 2) { printf "%s: %d pairs, too few\n", k, c; continue }
      m /= c; s = 0
      for (i = 0; i < c; ++i) s += (r[i] - m) ^ 2
      sd = sqrt(s / (c - 1)); h = (c - 1 <= 30 ? t[c - 1] : 1.96) * sd / sqrt(c)
      printf "%s: B / A %.3f +- %.3f (95 %% interval %.3f ... %.3f), %d pairs:%s\n", k, m, sd, m - h, m + h, c, list
    }
  }' "$1"
