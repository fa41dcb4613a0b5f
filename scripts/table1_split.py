#!/usr/bin/env python3
"""Splits an evaluation's summary.json with several variants (scripts/table1_all.sh: the nine shipped
policies, all of training seed 0) into one summary per variant, OUT_DIR/VARIANT_seed0.json, in the
form scripts/table1.sh writes (what scripts/table1_table.py reads), each written whole under a
temporary name first. A summary with no cells, or cells without a variant, is refused and nothing
is written.
  scripts/table1_split.py SUMMARY OUT_DIR
"""
import json
import os
import sys


def fail(message):
    print(f"table1_split.py: {message}", file=sys.stderr)
    return 1


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    path, out = sys.argv[1], sys.argv[2]
    try:
        summary = json.load(open(path))
    except (OSError, ValueError) as e:
        return fail(f"{path}: not readable as JSON ({e})")
    cells = summary.get("cells") if isinstance(summary, dict) else None
    if not isinstance(cells, list) or not cells:
        return fail(f"{path}: expected an evaluation summary with a non-empty list 'cells'")
    by_variant = {}
    for i, c in enumerate(cells):
        if not isinstance(c, dict) or not isinstance(c.get("variant"), str) or not c["variant"]:
            return fail(f"{path}: cells[{i}] has no 'variant' name")
        by_variant.setdefault(c["variant"], []).append(c)
    os.makedirs(out, exist_ok=True)
    for variant, vcells in by_variant.items():
        part = {k: v for k, v in summary.items() if k != "cells"}
        part["cells"] = vcells
        # A row "scenario/policy" names a file as apnav eval's pictures do.
        target = os.path.join(out, variant.replace("/", "-") + "_seed0.json")
        tmp = target + ".tmp"
        try:
            with open(tmp, "w") as f:
                json.dump(part, f, indent=2)
                f.write("\n")
            os.replace(tmp, target)
        except OSError as e:
            if os.path.exists(tmp):
                os.remove(tmp)
            return fail(f"{target}: could not be written ({e})")
        print(f"{target}: {len(vcells)} cells")
    return 0


if __name__ == "__main__":
    sys.exit(main())
