#!/usr/bin/env bash
# The learning curve of a training run measured on fixed evaluation episodes: every policy the run
# kept with `apnav train --snapshots N` (RUN/snapshots/policy_<iteration>.pt) is evaluated with
# `apnav eval` on the same episodes, and each row gets the run's env steps and wall time at that
# iteration (metrics.csv). With THRESHOLD set (a success rate, e.g. 0.9), the first snapshot at or
# above it is named: the wall-clock time to that success rate.
#   scripts/snapshot_curve.sh RUN SCENARIO [apnav eval options: --obstacles, --episodes, --seed, --set ...]
# Evaluations go to RUN/snapshot_curve/<iteration>/ and are not redone when the script is run again
# (so it can follow a run that is still training; other options than theirs are refused); the table
# goes to RUN/snapshot_curve.md too.
# APNAV: the apnav binary (default build/bin/apnav); EVERY=K: only the snapshots of iterations that
# are multiples of K (and iteration 0, the network the run started from).
set -euo pipefail
run=${1:?usage: scripts/snapshot_curve.sh RUN SCENARIO [apnav eval options]}
scenario=${2:?usage: scripts/snapshot_curve.sh RUN SCENARIO [apnav eval options]}
shift 2
apnav=${APNAV:-build/bin/apnav}
threshold=${THRESHOLD:-}
every=${EVERY:-1}
[[ $every =~ ^[1-9][0-9]*$ ]] || { echo "EVERY: expected a positive integer, got '$every'" >&2; exit 2; }
csv=$run/metrics.csv
[[ -f $csv ]] || { echo "$csv: no such file (a run directory of apnav train?)" >&2; exit 2; }
[[ -d $run/snapshots ]] || { echo "$run/snapshots: no such directory (train with apnav train --snapshots N)" >&2; exit 2; }
[[ -z $threshold || $threshold =~ ^(0(\.[0-9]+)?|1(\.0+)?)$ ]] ||
  { echo "THRESHOLD: expected a success rate in [0, 1], got '$threshold'" >&2; exit 2; }
shopt -s nullglob
snapshots=("$run"/snapshots/policy_*.pt)
(( ${#snapshots[@]} > 0 )) || { echo "$run/snapshots: no policy_<iteration>.pt in it yet" >&2; exit 2; }

# Cached evaluations are only comparable under the same options: refuse to mix.
options="--scenarios $scenario $*"
stamp=$run/snapshot_curve/options.txt
if [[ -f $stamp && "$(cat "$stamp")" != "$options" ]]; then
  echo "$run/snapshot_curve: evaluated with other options ($(cat "$stamp")); remove the directory or pass those" >&2
  exit 2
fi
mkdir -p "$run/snapshot_curve"
printf '%s' "$options" > "$stamp"

table=$run/snapshot_curve.md
{
  echo "Evaluation: apnav eval $options (mean actions unless the options say otherwise)"
  echo
  echo "| iteration | env steps | training wall time (s) | success % | time-out % | crash % |"
  echo "|---|---|---|---|---|---|"
} > "$table.tmp"
crossed=""
for snap in "${snapshots[@]}"; do
  name=${snap##*/policy_}; name=${name%.pt}
  iteration=$((10#$name))
  (( iteration % every == 0 )) || continue
  dir=$run/snapshot_curve/$name
  if [[ ! -f $dir/table.md ]]; then
    rm -rf "$dir"
    "$apnav" eval --scenarios "$scenario" "$@" --set "policy.model=$(realpath "$snap")" --out "$dir" --no-progress > /dev/null
  fi
  # The table's row: | variant | success | time-out | crash | exploration |
  row=$(grep '%' "$dir/table.md" | head -1)
  IFS='|' read -r _ _ success timeout crash _ <<< "$row"
  success=${success//[ %]/}; timeout=${timeout//[ %]/}; crash=${crash//[ %]/}
  steps=0 wall=0  # iteration 0: the network the run started from (--init), before any step of it
  if (( iteration > 0 )); then
    read -r steps wall < <(awk -F, -v it="$iteration" 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
      $col["iteration"] == it { print $col["env_steps"], $col["wall_s"]; found = 1; exit }
      END { if (!found) print "? ?" }' "$csv")
  fi
  echo "| $iteration | ${steps:-?} | ${wall:-?} | $success | $timeout | $crash |" >> "$table.tmp"
  if [[ -n $threshold && -z $crossed ]] && awk -v s="$success" -v t="$threshold" 'BEGIN { exit !(s / 100 >= t) }'; then
    crossed="first snapshot at or above $(awk -v t="$threshold" 'BEGIN { print 100 * t }') % success: iteration $iteration, ${steps:-?} env steps, ${wall:-?} s of training"
  fi
done
if [[ -n $threshold ]]; then
  echo >> "$table.tmp"
  echo "${crossed:-no snapshot reached $(awk -v t="$threshold" 'BEGIN { print 100 * t }') % success}" >> "$table.tmp"
fi
mv "$table.tmp" "$table"
cat "$table"
