#!/usr/bin/env python3
"""Prints Table I (docs/RESULTS.md) from the campaign's evaluations (scripts/table1.sh): for every
variant and seed in docs/results/table1/VARIANT_seedS.json, success / time-out / crash at 0, 10, 20
and 30 obstacles with 95 % Wilson intervals, and at 30 obstacles both exploration measures; the
paper's row under each variant. Variants not evaluated yet are listed as pending. Then the paper's
four conclusions, each checked on seed 0's evaluations at 30 obstacles: for every pair of variants
the conclusion compares, apnav's two figures with their 95 % intervals and a verdict (reproduced:
the paper's direction and the intervals separate; not reproduced: they overlap; reversed: the other
direction and they separate).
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


# The paper's four conclusions from Table I (section IV-A) and the pairs of variants each rests on:
# (better, worse, measure, the paper's claim): measure "crash" is lower-is-better, "success" and
# "exploration_reference" higher-is-better; claim "not_lower": the first must not be worse
# (the paper: n_t "does not compromise navigation performance").
CONCLUSIONS = [
    ("An actuated camera makes flight safer than a body-fixed one", [
        ("active", "static", "crash", "better"), ("active_fov", "static_fov", "crash", "better"),
        ("active_grid", "static_grid", "crash", "better"), ("active_grid_fov", "static_grid_fov", "crash", "better")]),
    ("An actuated camera explores more than a body-fixed one", [
        ("active", "static", "exploration_reference", "better"),
        ("active_fov", "static_fov", "exploration_reference", "better"),
        ("active_grid", "static_grid", "exploration_reference", "better"),
        ("active_grid_fov", "static_grid_fov", "exploration_reference", "better")]),
    ("The local grid lowers crashes in every ablation", [
        ("static_grid", "static", "crash", "better"), ("static_grid_fov", "static_fov", "crash", "better"),
        ("active_grid", "active", "crash", "better"), ("active_grid_fov", "active_fov", "crash", "better")]),
    ("Constraining the motion to the camera's field of view gives modest gains without the grid", [
        ("static_fov", "static", "success", "better"), ("active_fov", "active", "success", "better")]),
    ("n_t raises exploration without costing success", [
        ("active_grid_nt", "active_grid", "exploration_reference", "better"),
        ("active_grid_nt", "active_grid", "success", "not_lower")]),
]
MEASURE = {"crash": ("crash", 2), "success": ("success", 0), "exploration_reference": ("explored (authors')", 4)}


def figure(cell, measure):
    """(value, low, high) in % of a cell's measure."""
    r = cell[measure]
    v = r["rate"] if "rate" in r else r["mean"]
    return 100 * v, 100 * r["ci95_low"], 100 * r["ci95_high"]


def paper_figure(variant, measure):
    p = PAPER[variant]
    return p[4] if measure == "exploration_reference" else p[3][MEASURE[measure][1]]


def verdict(a, b, measure, claim):
    """a, b: (value, low, high); the paper says a is better than b (or, 'not_lower', not worse)."""
    lower_better = measure == "crash"
    a_better = a[0] < b[0] if lower_better else a[0] > b[0]
    separate = a[2] < b[1] or b[2] < a[1]
    if claim == "not_lower":
        return "reversed" if separate and not a_better else "reproduced"
    if not separate:
        return "not reproduced"
    return "reproduced" if a_better else "reversed"


def conclusions(folder):
    lines = ["### The paper's conclusions, checked (seed 0, 30 obstacles)", ""]
    for claim_text, pairs in CONCLUSIONS:
        parts, verdicts = [], []
        for a, b, measure, claim in pairs:
            fa, fb = (os.path.join(folder, f"{v}_seed0.json") for v in (a, b))
            if not (os.path.exists(fa) and os.path.exists(fb)):
                parts.append(f"{LABELS[a]} against {LABELS[b]}: pending")
                continue
            ca, cb = (cells_by_density(json.load(open(f))).get(30) for f in (fa, fb))
            if ca is None or cb is None:
                parts.append(f"{LABELS[a]} against {LABELS[b]}: no 30-obstacle cell")
                continue
            x, y = figure(ca, measure), figure(cb, measure)
            v = verdict(x, y, measure, claim)
            verdicts.append(v)
            parts.append(f"{LABELS[a]} {x[0]:.1f} [{x[1]:.1f}, {x[2]:.1f}] against {LABELS[b]} "
                         f"{y[0]:.1f} [{y[1]:.1f}, {y[2]:.1f}] % {MEASURE[measure][0]} "
                         f"(paper {paper_figure(a, measure):.1f} against {paper_figure(b, measure):.1f}): **{v}**")
        if not verdicts:
            overall = "pending"
        elif all(v == "reproduced" for v in verdicts):
            overall = "reproduced" + ("" if len(verdicts) == len(pairs) else " so far")
        elif all(v == "reversed" for v in verdicts):
            overall = "reversed" + ("" if len(verdicts) == len(pairs) else " so far")
        else:
            overall = "mixed: " + ", ".join(f"{verdicts.count(k)} {k}" for k in ("reproduced", "not reproduced", "reversed")
                                           if verdicts.count(k))
        lines.append(f"- **{claim_text}**: {overall}. " + "; ".join(parts) + ".")
    return lines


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
    print()
    print("\n".join(conclusions(folder)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
