#!/usr/bin/env python3
"""Prints the mesh-world table of docs/RESULTS.md from docs/results/mesh_worlds/WORLD.json
(scripts/mesh_worlds.sh): per world and policy, success / crash / time-out with 95 % Wilson intervals,
both exploration measures with their intervals, and the paper's figures where it gives them.
  scripts/mesh_worlds_table.py [RESULTS_DIR]   (default docs/results/mesh_worlds)
"""
import json
import os
import sys

LABELS = {"active_grid": "Active+Grid", "active_grid_nt": "Active+Grid+n_t", "static_fov": "Static+FOV"}
# The paper (section IV-B, the Gazebo station: 5 runs each, share of the environment discovered; the
# T-corridor is a real-world run, no figures).
PAPER = {("station_hall", "active_grid"): "~47.5 % explored", ("station_hall", "active_grid_nt"): "~61 % explored",
         ("t_corridor", "static_fov"): "got stuck, then (two panels removed) crashed mid-way",
         ("t_corridor", "active_grid_nt"): "reached the goal"}


def rate(r):
    return f"{100 * r['rate']:.1f} [{100 * r['ci95_low']:.1f}, {100 * r['ci95_high']:.1f}]"


def mean(r):
    return f"{100 * r['mean']:.1f} [{100 * r['ci95_low']:.1f}, {100 * r['ci95_high']:.1f}]"


def main(args):
    folder = args[0] if args else "docs/results/mesh_worlds"
    print("| world | policy | runs | success | crash | time-out | explored (apnav: the world's box) | "
          "explored (authors' box) | camera > 20° off | the paper |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for world in ("station_hall", "t_corridor"):
        f = os.path.join(folder, world + ".json")
        if not os.path.exists(f):
            print(f"| {world} | not run yet (scripts/mesh_worlds.sh {world}) | | | | | | | | |")
            continue
        try:
            cells = [c for c in json.load(open(f))["cells"] if c["column"] == world]
        except (OSError, ValueError, KeyError) as e:
            print(f"mesh_worlds_table.py: {f}: {e}", file=sys.stderr)
            return 1
        for c in cells:
            v = c["variant"]
            off = c.get("camera_off_axis_share")
            off_text = f"{100 * off['mean']:.1f} %" if off else ""
            print(f"| {world} | {LABELS.get(v, v)} | {c['episodes']} | {rate(c['success'])} | {rate(c['crash'])} | "
                  f"{rate(c['timeout'])} | {mean(c['exploration'])} | {mean(c['exploration_reference'])} | "
                  f"{off_text} | {PAPER.get((world, v), '')} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
