#!/usr/bin/env python3
"""Two evaluations of the same episodes, side by side, episode by episode (apnav eval pairs them:
episode k of a seed has the same world, start and goal in every cell). Prints the outcomes of A
against B's, per outcome of A the camera's off-axis share and the final goal distance, where both
succeed the path and time of A against B, and on A's time-outs how long B took.

  scripts/paired_episodes.py A_EPISODES.csv[:VARIANT[:COLUMN]] B_EPISODES.csv[:VARIANT[:COLUMN]]

VARIANT and COLUMN pick rows of episodes.csv (its `variant` and `column` fields); left out, the file
must hold one cell. E.g. the shipped policy against the expert at 30 obstacles:
  scripts/paired_episodes.py runs/results_fast_paper_protocol/episodes.csv::30 runs/expert_paper_protocol_30/episodes.csv
"""
import collections
import csv
import statistics
import sys


def load(spec):
    path, _, rest = spec.partition(":")
    variant, _, column = rest.partition(":")
    try:
        with open(path) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"paired_episodes.py: {path}: cannot read ({e.strerror})")
    need = {"variant", "column", "episode", "outcome", "duration_s", "path_length_m", "final_goal_distance_m",
            "camera_off_axis_share"}
    if rows and not need <= rows[0].keys():
        sys.exit(f"paired_episodes.py: {path}: not an apnav episodes.csv (missing {sorted(need - rows[0].keys())})")
    rows = [r for r in rows if (not variant or r["variant"] == variant) and (not column or r["column"] == column)]
    cells = {(r["variant"], r["column"]) for r in rows}
    if len(cells) != 1:
        sys.exit(f"paired_episodes.py: {spec}: {len(cells)} cells match (name one as FILE:VARIANT:COLUMN): "
                 + ", ".join(f"{v}:{c}" for v, c in sorted(cells)))
    return {r["episode"]: r for r in rows}, "{}:{}".format(*cells.pop())


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def quantile(xs, q):
    xs = sorted(xs)
    return xs[int(q * (len(xs) - 1))] if xs else float("nan")


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    (a, a_name), (b, b_name) = load(argv[0]), load(argv[1])
    common = sorted(set(a) & set(b), key=int)
    if not common:
        sys.exit("paired_episodes.py: the two cells share no episode")
    print(f"A = {a_name} ({argv[0]}), B = {b_name} ({argv[1]}), {len(common)} episodes in both")
    cross = collections.Counter((a[k]["outcome"], b[k]["outcome"]) for k in common)
    outcomes = ["success", "timeout", "crash"]
    print("outcomes, A (rows) against B (columns): " + " / ".join(outcomes))
    for o in outcomes:
        print(f"  {o:8s} " + " ".join(f"{cross[(o, p)]:6d}" for p in outcomes))
    plural = {"success": "successes", "timeout": "time-outs", "crash": "crashes"}
    for o in outcomes:
        rs = [a[k] for k in common if a[k]["outcome"] == o]
        if rs:
            d = [float(r["final_goal_distance_m"]) for r in rs]
            print(f"A's {plural[o]} ({len(rs)}): camera > 20 deg off in {100 * statistics.mean(float(r['camera_off_axis_share']) for r in rs):.1f} % "
                  f"of the steps; final goal distance median {median(d):.2f} m (from {min(d):.2f} to {max(d):.2f})")
    both = [k for k in common if a[k]["outcome"] == "success" and b[k]["outcome"] == "success"]
    if both:
        f = lambda r, key: float(r[key])
        print(f"both succeed ({len(both)}): path A / B median {median([f(a[k], 'path_length_m') / f(b[k], 'path_length_m') for k in both]):.3f}; "
              f"mean speed median A {median([f(a[k], 'path_length_m') / f(a[k], 'duration_s') for k in both]):.3f} m/s, "
              f"B {median([f(b[k], 'path_length_m') / f(b[k], 'duration_s') for k in both]):.3f} m/s; "
              f"A arrives a median {median([f(a[k], 'duration_s') - f(b[k], 'duration_s') for k in both]):.2f} s after B; "
              f"the same number of steps in {sum(a[k]['steps'] == b[k]['steps'] for k in both)}")
    late = [float(b[k]["duration_s"]) for k in common if a[k]["outcome"] == "timeout" and b[k]["outcome"] == "success"]
    if late:
        print(f"on A's time-outs that B succeeds in ({len(late)}): B's duration median {median(late):.2f} s, "
              f"90th percentile {quantile(late, 0.9):.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
