#!/usr/bin/env bash
# Keeps a training run's resumable state in the repository, so that a run longer than one machine's
# life (a session, a cluster job's time limit) continues on another: run directories are not
# committed, this small part of one is (docs/LEARNING.md, "Runs that outlive a machine").
#   scripts/park_run.sh save RUN [NAME]     RUN's checkpoint_latest.pt, metrics.csv, scenario.yaml and
#                                     train.yaml -> models/checkpoints/NAME/ (NAME: RUN's last component unless
#                                     given, e.g. for runs/paper_architecture/policy; APNAV_PARK_DIR names
#                                     another folder than models/checkpoints)
#   scripts/park_run.sh restore RUN [NAME]  the other way, into a RUN without a checkpoint; then resume the
#                                     run with the command that started it (`apnav train ... --resume`,
#                                     or the scripts/train_shipped.sh line, which resumes by itself)
# Snapshots (RUN/snapshots) stay behind: evaluate the ones a study needs before the machine goes.
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: scripts/park_run.sh save|restore RUN [NAME]"
action=${1:?$usage}
run=${2:?$usage}
run=${run%/}
name=${3:-$(basename "$run")}
[[ $name =~ ^[A-Za-z0-9._-]+$ && $name != . && $name != .. ]] || { echo "park_run.sh: NAME '$name': expected one folder name (letters, digits, . _ -)" >&2; exit 2; }
parked=${APNAV_PARK_DIR:-models/checkpoints}/$name
files=(checkpoint_latest.pt metrics.csv scenario.yaml train.yaml)
case $action in
  save)
    for f in "${files[@]}"; do
      [[ -f $run/$f ]] || { echo "park_run.sh: $run/$f: no such file (a run directory of apnav train with a checkpoint?)" >&2; exit 2; }
    done
    mkdir -p "$parked"
    # To temporary names first: a parked copy is whole or the previous one stays.
    for f in "${files[@]}"; do cp "$run/$f" "$parked/$f.tmp"; done
    for f in "${files[@]}"; do mv "$parked/$f.tmp" "$parked/$f"; done
    iteration=$(tail -n 1 "$parked/metrics.csv" | cut -d, -f1)
    echo "park_run.sh: $run at iteration $iteration -> $parked ($(du -sh "$parked" | cut -f1)); commit it to keep it"
    ;;
  restore)
    for f in "${files[@]}"; do
      [[ -f $parked/$f ]] || { echo "park_run.sh: $parked/$f: no such file (nothing parked for $run)" >&2; exit 2; }
    done
    if [[ -e $run/checkpoint_latest.pt ]]; then
      echo "park_run.sh: $run/checkpoint_latest.pt exists: the run is here already (resume it; not overwritten)" >&2
      exit 2
    fi
    mkdir -p "$run"
    for f in "${files[@]}"; do cp "$parked/$f" "$run/$f"; done
    echo "park_run.sh: $parked -> $run at iteration $(tail -n 1 "$run/metrics.csv" | cut -d, -f1); resume it with the command that started it"
    ;;
  *) echo "park_run.sh: '$action': expected save or restore. $usage" >&2; exit 2 ;;
esac
