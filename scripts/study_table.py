#!/usr/bin/env python3
"""Prints the camera study's table (docs/LEARNING.md) from the runs' evaluations, so every figure in
it comes from a file a rerun writes: summary.json of each evaluation and metrics.csv of each run.
  scripts/study_table.py ARM[=LABEL] ...   (ratios to the first)
ARM: a camera-study arm (runs/ws_ARM, evaluated in runs/ws_ARM_eval) or a run directory with a "/"
in its name (RUN, evaluated in RUN_eval); each evaluation's first cell is read.
"""
import csv
import json
import sys


def pct(x):
    return f"{100 * x:.1f} %"


def main(args):
    if not args:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    rows, base = [], None
    for a in args:
        arm, _, label = a.partition("=")
        run = arm.rstrip("/") if "/" in arm else f"runs/ws_{arm}"
        try:
            cell = json.load(open(f"{run}_eval/summary.json"))["cells"][0]
        except (OSError, KeyError, IndexError, ValueError) as e:
            print(f"study_table.py: {run}_eval/summary.json: {e}", file=sys.stderr)
            return 1
        wall = ""
        try:
            with open(f"{run}/metrics.csv") as f:
                last = list(csv.DictReader(f))[-1]
                wall = f"{float(last['wall_s']):,.0f} s ({int(last['iteration'])} it.)"
        except (OSError, IndexError, KeyError, ValueError):
            pass
        # Exploration of the successful episodes alone: a crash ends an episode early, so the mean over
        # all episodes mixes how well a policy looks with how long it lives.
        try:
            with open(f"{run}_eval/episodes.csv") as f:
                won = [float(r["explored_fraction_reference"]) for r in csv.DictReader(f) if r["outcome"] == "success"]
            won_text = pct(sum(won) / len(won)) if won else "–"
        except (OSError, KeyError, ValueError):
            won_text = "?"
        ref = cell["exploration_reference"]["mean"]
        base = ref if base is None else base
        rows.append(
            f"| {label or arm} | {pct(cell['success']['rate'])} [{100 * cell['success']['ci95_low']:.1f}, "
            f"{100 * cell['success']['ci95_high']:.1f}] | {pct(cell['crash']['rate'])} | {pct(cell['timeout']['rate'])} | "
            f"{pct(cell['exploration']['mean'])} | {pct(ref)} [{100 * cell['exploration_reference']['ci95_low']:.1f}, "
            f"{100 * cell['exploration_reference']['ci95_high']:.1f}] | {ref / base:.2f} | {won_text} | "
            f"{pct(cell['camera_off_axis_share']['mean'])} | {cell['camera_off_axis_deg']['mean']:.1f}° | {wall} |")
    print("| run | success | crash | time-out | explored (apnav) | explored (authors') | authors' / first row "
          "| authors', successes only | camera > 20° off | mean angle | training wall time |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
