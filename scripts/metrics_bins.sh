#!/usr/bin/env bash
# Summarises a training run's metrics.csv in bins of iterations: the mean of the iterations'
# 100-episode windows (success / crash / time-out rates, return) and the env steps at the bin's end.
# The figures of docs/LEARNING.md's tables come from this script.
#   scripts/metrics_bins.sh RUN_DIR [BIN (default 20)]
set -euo pipefail
run=${1:?usage: scripts/metrics_bins.sh RUN_DIR [BIN]}
bin=${2:-20}
csv=$run/metrics.csv
[[ -f $csv ]] || { echo "$csv: no such file (a run directory of apnav train?)" >&2; exit 2; }
[[ $bin =~ ^[1-9][0-9]*$ ]] || { echo "BIN: expected a positive integer, got '$bin'" >&2; exit 2; }
awk -F, -v bin="$bin" -v file="$csv" '
  NR == 1 {
    for (i = 1; i <= NF; ++i) col[$i] = i
    split("iteration env_steps phase success_rate crash_rate timeout_rate return", need, " ")
    for (k in need) if (!(need[k] in col)) { print file ": no column " need[k] > "/dev/stderr"; exit 2 }
    print "| iterations | phase | success % | crash % | time-out % | return | env steps at the end |"
    print "|---|---|---|---|---|---|---|"
    next
  }
  {
    b = int(($col["iteration"] - 1) / bin)
    if (n[b] == 0) order[++nb] = b
    n[b]++; s[b] += $col["success_rate"]; c[b] += $col["crash_rate"]; t[b] += $col["timeout_rate"]
    r[b] += $col["return"]; steps[b] = $col["env_steps"]
    ph = $col["phase"]  # a bin across phases names them in order: "dagger/rl", "critic/rl"
    if (phase[b] == "") phase[b] = ph; else if (last[b] != ph) phase[b] = phase[b] "/" ph
    last[b] = ph
    lo[b] = (lo[b] == "" || $col["iteration"] < lo[b]) ? $col["iteration"] : lo[b]
    hi[b] = ($col["iteration"] > hi[b]) ? $col["iteration"] : hi[b]
  }
  END {
    for (k = 1; k <= nb; ++k) {
      b = order[k]
      printf "| %d-%d | %s | %.1f | %.1f | %.1f | %.1f | %d |\n", lo[b], hi[b], phase[b], 100 * s[b] / n[b],
             100 * c[b] / n[b], 100 * t[b] / n[b], r[b] / n[b], steps[b]
    }
  }' "$csv"
