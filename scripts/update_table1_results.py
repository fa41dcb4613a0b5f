#!/usr/bin/env python3
"""Rewrites a Table I block of docs/RESULTS.md (between its two marker lines in its section: the
table and the paper's conclusions checked, scripts/table1_table.py's output) from its results
folder, so the document shows what has landed. campaign (the default): the section "Table I: the
campaign" from docs/results/table1/; paper: the section "Table I under the paper's episode rule"
from docs/results/table1_paper/ (scripts/table1_all.sh with PROTOCOL=paper).
  scripts/update_table1_results.py [campaign|paper]
"""
import subprocess
import sys

DOC = "docs/RESULTS.md"
BLOCKS = {
    "campaign": ("## Table I: the campaign", "table1", "docs/results/table1"),
    "paper": ("## Table I under the paper's episode rule", "table1_paper", "docs/results/table1_paper"),
}


def main():
    which = sys.argv[1] if len(sys.argv) > 1 else "campaign"
    if which not in BLOCKS or len(sys.argv) > 2:
        print(f"update_table1_results.py: expected one of {', '.join(BLOCKS)}, got {' '.join(sys.argv[1:])}",
              file=sys.stderr)
        return 2
    SECTION, marker, folder = BLOCKS[which]
    BEGIN = f"<!-- {marker}: scripts/update_table1_results.py writes from here -->"
    END = f"<!-- {marker}: to here -->"
    table = subprocess.run([sys.executable, "scripts/table1_table.py", folder], capture_output=True, text=True,
                           check=True).stdout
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
