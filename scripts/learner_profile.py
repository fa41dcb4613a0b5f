#!/usr/bin/env python3
"""Where a learner iteration's time went, per LibTorch operator, from `apnav train --profile-learn N`.

    python3 scripts/learner_profile.py RUN/learner_profile_000003.json [--top 25]

Self time is an operator's time less that of the operators it called (on the same thread);
"with callees" includes them. The total is the time spent inside top-level operators; code
between operators (apnav's own loops) is not in the trace.
"""
import argparse
import collections
import json
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trace", help="a learner_profile_<iteration>.json of apnav train --profile-learn")
    ap.add_argument("--top", type=int, default=25, help="operators to list (default 25)")
    a = ap.parse_args()
    try:
        with open(a.trace) as f:
            data = json.load(f)
    except OSError as e:
        sys.exit(f"learner_profile.py: {a.trace}: cannot read ({e.strerror})")
    except json.JSONDecodeError as e:
        sys.exit(f"learner_profile.py: {a.trace}: not a JSON trace ({e.msg} at line {e.lineno})")
    events = data.get("traceEvents", []) if isinstance(data, dict) else data
    spans = [e for e in events if isinstance(e, dict) and e.get("ph") == "X" and "dur" in e and "ts" in e]
    if not spans:
        sys.exit(f"learner_profile.py: {a.trace}: no operator spans (expected Chrome trace events with ph 'X')")
    spans.sort(key=lambda e: (str(e.get("tid")), e["ts"], -e["dur"]))
    own, total, count = collections.Counter(), collections.Counter(), collections.Counter()
    top_level, stack, tid = 0.0, [], None
    for e in spans:
        if e.get("tid") != tid:
            stack, tid = [], e.get("tid")
        start, dur = e["ts"], e["dur"]
        while stack and stack[-1][1] <= start + 1e-9:
            stack.pop()
        if stack:
            own[stack[-1][0]] -= dur
        else:
            top_level += dur
        own[e["name"]] += dur
        total[e["name"]] += dur
        count[e["name"]] += 1
        stack.append((e["name"], start + dur))
    print(f"{a.trace}: {top_level / 1e3:.1f} ms in top-level operators")
    print(f"{'self ms':>9} {'share':>6} {'with callees':>13} {'calls':>7}  operator")
    for name, t in own.most_common(a.top):
        print(f"{t / 1e3:9.1f} {100 * t / top_level:5.1f}% {total[name] / 1e3:13.1f} {count[name]:7d}  {name}")


if __name__ == "__main__":
    main()
