#!/usr/bin/env python3
"""Prints Table I (docs/RESULTS.md) from the campaign's evaluations (scripts/table1.sh): for every
variant and seed in docs/results/table1/VARIANT_seedS.json, success / time-out / crash at 0, 10, 20
and 30 obstacles with 95 % Wilson intervals, and at 30 obstacles both exploration measures; the
paper's row under each variant. Variants not evaluated yet are listed as pending.
  scripts/table1_table.py [RESULTS_DIR]   (default docs/results/table1)
"""
import glob
import json
import os
import sys

VARIANTS = ["static", "static_fov", "static_grid", "static_grid_fov", "active", "active_fov", "active_grid",
            "active_grid_fov", "active_grid_nt", "active_grid_nt_dce"]
LABELS = {"static": "Static", "static_fov": "Static+FOV", "static_grid": "Static+Grid",
          "static_grid_fov": "Static+Grid+FOV", "active": "Active", "active_fov": "Active+FOV",
          "active_grid": "Active+Grid", "active_grid_fov": "Active+Grid+FOV", "active_grid_nt": "Active+Grid+n_t",
          "active_grid_nt_dce": "Active+Grid+n_t, DCE latent"}
# The paper's Table I: (success, timeout, crash) at 0/10/20/30 obstacles, exploration at 30.
PAPER = {
    "static": [(99.3, 0.1, 0.6), (82.4, 7.2, 10.4), (70.7, 4.8, 24.5), (65.3, 2.3, 32.4), 26.5],
    "static_fov": [(99.4, 0.6, 0.0), (90.4, 2.2, 6.6), (79.6, 3.2, 17.2), (71.5, 8.9, 19.6), 24.0],
    "static_grid": [(99.6, 0.4, 0.0), (91.3, 6.7, 2.0), (82.4, 14.7, 2.9), (85.5, 9.7, 4.8), 29.6],
    "static_grid_fov": [(99.8, 0.2, 0.0), (91.4, 4.4, 4.2), (87.2, 5.7, 7.1), (86.0, 8.9, 5.1), 28.3],
    "active": [(99.7, 0.2, 0.1), (92.5, 1.7, 5.8), (86.4, 0.4, 14.0), (83.2, 0.5, 16.3), 41.5],
    "active_fov": [(99.9, 0.1, 0.0), (97.8, 1.7, 0.5), (95.9, 2.1, 2.0), (94.9, 2.4, 2.7), 41.2],
    "active_grid": [(99.9, 0.0, 0.1), (98.4, 0.9, 0.7), (96.2, 1.6, 2.2), (95.4, 2.0, 2.6), 43.4],
    "active_grid_fov": [(99.8, 0.2, 0.0), (98.2, 1.5, 0.3), (95.9, 2.0, 2.1), (95.0, 2.5, 2.5), 42.6],
    "active_grid_nt": [(99.9, 0.1, 0.0), (97.4, 1.5, 1.1), (96.0, 1.7, 2.3), (94.3, 2.8, 2.9), 63.4],
}
PAPER["active_grid_nt_dce"] = PAPER["active_grid_nt"]  # the paper's method is the DCE pipeline
DENSITIES = [0, 10, 20, 30]


def rate(c, key):
    r = c[key]
    return f"{100 * r['rate']:.1f} [{100 * r['ci95_low']:.1f}, {100 * r['ci95_high']:.1f}]"


def cells_by_density(summary):
    out = {}
    for c in summary["cells"]:
        # "column" since the evaluation sweeps any key; "obstacles" in summaries written before.
        column = c["column"] if "column" in c else str(c.get("obstacles", -1))
        if column.lstrip("-").isdigit():
            out[int(column)] = c
    return out


def main(args):
    folder = args[0] if args else "docs/results/table1"
    header = ["variant"]
    for d in DENSITIES:
        header += [f"{d}: success", "time-out", "crash"]
    header += ["30: explored (authors')", "explored (apnav)", "episodes"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    pending = []
    for v in VARIANTS:
        files = sorted(glob.glob(os.path.join(folder, f"{v}_seed*.json")))
        if not files:
            pending.append(LABELS[v])
        for f in files:
            seed = f.rsplit("_seed", 1)[1][:-5]
            try:
                cells = cells_by_density(json.load(open(f)))
            except (OSError, ValueError, KeyError) as e:
                print(f"table1_table.py: {f}: {e}", file=sys.stderr)
                return 1
            row = [f"{LABELS[v]} (seed {seed})"]
            for d in DENSITIES:
                c = cells.get(d)
                row += [rate(c, "success"), f"{100 * c['timeout']['rate']:.1f}", f"{100 * c['crash']['rate']:.1f}"] if c \
                    else ["–", "–", "–"]
            c = cells.get(30)
            if c:
                ref, own = c["exploration_reference"], c["exploration"]
                row += [f"{100 * ref['mean']:.1f} [{100 * ref['ci95_low']:.1f}, {100 * ref['ci95_high']:.1f}]",
                        f"{100 * own['mean']:.1f}", str(c["episodes"])]
            else:
                row += ["–", "–", "–"]
            print("| " + " | ".join(row) + " |")
        p = PAPER[v]
        row = [f"*paper: {LABELS[v]}*"]
        for s, t, c in p[:4]:
            row += [f"*{s:.1f}*", f"*{t:.1f}*", f"*{c:.1f}*"]
        row += [f"*{p[4]:.1f}*", "", ""]
        print("| " + " | ".join(row) + " |")
    if pending:
        print(f"\nNot evaluated yet: {', '.join(pending)} (scripts/table1.sh).")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
