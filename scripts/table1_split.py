#!/usr/bin/env python3
"""Splits an evaluation's summary.json with several variants (scripts/table1_all.sh) into one summary
per variant, OUT_DIR/VARIANT_seed0.json, in the form scripts/table1.sh writes (what
scripts/table1_table.py reads), each written whole under a temporary name first.
  scripts/table1_split.py SUMMARY OUT_DIR
"""
import json
import os
import sys


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    path, out = sys.argv[1], sys.argv[2]
    try:
        summary = json.load(open(path))
        cells = summary["cells"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"table1_split.py: {path}: not an evaluation summary with 'cells' ({e})", file=sys.stderr)
        return 1
    by_variant = {}
    for c in cells:
        by_variant.setdefault(c["variant"], []).append(c)
    for variant, vcells in by_variant.items():
        part = {k: v for k, v in summary.items() if k != "cells"}
        part["cells"] = vcells
        target = os.path.join(out, f"{variant}_seed0.json")
        tmp = target + ".tmp"
        with open(tmp, "w") as f:
            json.dump(part, f, indent=2)
            f.write("\n")
        os.replace(tmp, target)
        print(f"{target}: {len(vcells)} cells")
    return 0


if __name__ == "__main__":
    sys.exit(main())
