#!/usr/bin/env python3
"""Rewrites the Table I block of docs/RESULTS.md (the lines of scripts/table1_table.py's output in the
section "Table I: the campaign") from docs/results/table1/, so the document shows what has landed.
  scripts/update_table1_results.py
"""
import subprocess
import sys

DOC = "docs/RESULTS.md"
SECTION = "## Table I: the campaign"


def main():
    table = subprocess.run([sys.executable, "scripts/table1_table.py"], capture_output=True, text=True, check=True).stdout
    lines = open(DOC).read().split("\n")
    try:
        start = next(i for i, l in enumerate(lines) if l.startswith(SECTION))
        first = next(i for i in range(start, len(lines)) if lines[i].startswith("| variant"))
    except StopIteration:
        print(f"update_table1_results.py: {DOC}: no '{SECTION}' section with a table", file=sys.stderr)
        return 1
    last = first
    while last < len(lines) and (lines[last].startswith("|") or lines[last].startswith("Not evaluated yet") or
                                 (lines[last] == "" and last + 1 < len(lines) and lines[last + 1].startswith("Not evaluated"))):
        last += 1
    lines[first:last] = table.rstrip("\n").split("\n")
    open(DOC, "w").write("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
