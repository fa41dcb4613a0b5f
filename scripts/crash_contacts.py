#!/usr/bin/env python3
"""What the crashes of evaluations had seen: one table row per evaluation (and cell) from the
`crash_contact_` fields of its episodes.csv (docs/EVALUATION.md, "What a crash had seen").

  python3 scripts/crash_contacts.py runs/A[=LABEL] [runs/B[=LABEL] ...]

Standard library only. A cell's crashes without a located contact (files begun before the fields)
are counted apart.
"""
import csv
import math
import statistics
import sys


def wilson(k, n, z=1.96):
    if n == 0:
        return 0.0, 0.0
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def quartiles(xs, digits=2):
    if len(xs) < 2:
        return " / ".join(f"{x:.{digits}f}" for x in xs) or "-"
    return " / ".join(f"{q:.{digits}f}" for q in statistics.quantiles(xs, n=4))


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        sys.exit(__doc__)
    lines = ["| evaluation | crashes | contact shown by some frame | last shown before the contact (s): mean; quartiles "
          "| own map at the last frame: occupied / free / unknown | contact > 43.5° off the optical axis "
          "| velocity against the touched surface's normal (deg; 0 head-on, 90 grazing): quartiles |", "|---|---|---|---|---|---|---|"]
    for arg in sys.argv[1:]:
        run, _, label = arg.partition("=")
        path = f"{run}/episodes.csv"
        try:
            with open(path, newline="") as f:
                reader = csv.DictReader(f)
                if "crash_contact_seen" not in (reader.fieldnames or []):
                    sys.exit(f"{path}: no crash_contact_seen column (written before the crash fields; evaluate again)")
                cells = {}
                for r in reader:
                    if r["outcome"] == "crash":
                        cells.setdefault((r["variant"], r["column"]), []).append(r)
        except OSError as e:
            sys.exit(f"{path}: {e.strerror}")
        for (variant, column), crashes in cells.items():
            located = [r for r in crashes if r["crash_contact_seen"] != ""]
            n = len(located)
            seen = [float(r["crash_contact_last_seen_s"]) for r in located if r["crash_contact_seen"] == "1"]
            lo, hi = wilson(len(seen), n)
            maps = [sum(r["crash_contact_own_map"] == s for r in located) for s in ("occupied", "free", "unknown")]
            off_axis = sum(float(r["crash_contact_off_axis_deg"]) > 43.5 for r in located)
            off_travel = [float(r["crash_contact_off_travel_deg"]) for r in located]
            name = label or f"{run} ({variant}, {column})"
            unlocated = f" ({len(crashes) - n} not located)" if len(crashes) > n else ""
            pct = lambda k: f"{100 * k / n:.0f} %" if n else "-"
            mean = f"{statistics.fmean(seen):.2f}" if seen else "-"
            lines.append(f"| {name} | {len(crashes)}{unlocated} | {100 * len(seen) / max(n, 1):.1f} [{100 * lo:.1f}, {100 * hi:.1f}] % "
                  f"| {mean}; {quartiles(seen)} | {' / '.join(map(str, maps))} | {pct(off_axis)} | {quartiles(off_travel, 0)} |")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
