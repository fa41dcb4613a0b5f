#!/usr/bin/env python3
"""Rewrites the Table I block of docs/RESULTS.md (between its two marker lines in the section "Table I:
the campaign": the table and the paper's conclusions checked, scripts/table1_table.py's output) from
docs/results/table1/, so the document shows what has landed.
  scripts/update_table1_results.py
"""
import subprocess
import sys

DOC = "docs/RESULTS.md"
SECTION = "## Table I: the campaign"


BEGIN = "<!-- table1: scripts/update_table1_results.py writes from here -->"
END = "<!-- table1: to here -->"


def main():
    table = subprocess.run([sys.executable, "scripts/table1_table.py"], capture_output=True, text=True, check=True).stdout
    lines = open(DOC).read().split("\n")
    try:
        start = next(i for i, l in enumerate(lines) if l.startswith(SECTION))
        first = next(i for i in range(start, len(lines)) if lines[i] == BEGIN)
        last = next(i for i in range(first, len(lines)) if lines[i] == END)
    except StopIteration:
        print(f"update_table1_results.py: {DOC}: no '{SECTION}' section with the lines '{BEGIN}' and '{END}'",
              file=sys.stderr)
        return 1
    lines[first + 1:last] = table.rstrip("\n").split("\n")
    open(DOC, "w").write("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
