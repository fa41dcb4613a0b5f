#!/usr/bin/env python3
"""How the crashes of a trajectory happened: speed and commanded speed at the contact, direction of
travel against the camera's axis, whether the robot was braking, and the velocity loop's response.

  apnav run SCENARIO --episodes 400 --steps 100000 --envs 16 --trajectory traj.csv
  python3 scripts/crash_report.py traj.csv [--hfov-deg 87]

Reads `apnav run --trajectory` CSVs (docs/TASK.md); standard library only.
"""
import argparse
import csv
import math
import statistics
import sys


def yaw_of(row):
    qx, qy, qz, qw = (float(row[c]) for c in ("qx", "qy", "qz", "qw"))
    return math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def travel_off_camera_deg(row):
    """Horizontal angle between the direction of travel and the camera's optical axis."""
    heading = math.atan2(float(row["vy"]), float(row["vx"]))
    return math.degrees(wrap(heading - yaw_of(row) - float(row["camera_yaw"])))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trajectory")
    ap.add_argument("--hfov-deg", type=float, default=87.0, help="the camera's horizontal field of view")
    ap.add_argument("--window", type=int, default=10, help="control steps before the contact to look at")
    a = ap.parse_args()

    episodes = {}
    try:
        with open(a.trajectory, newline="") as f:
            reader = csv.DictReader(f)
            need = {"episode", "vx", "vy", "qx", "qy", "qz", "qw", "camera_yaw", "cmd_vx", "cmd_vy", "outcome"}
            missing = need - set(reader.fieldnames or [])
            if missing:
                sys.exit(f"{a.trajectory}: not an apnav trajectory CSV: no column(s) {', '.join(sorted(missing))}")
            for row in reader:
                episodes.setdefault(row["episode"], []).append(row)
    except OSError as e:
        sys.exit(f"{a.trajectory}: {e.strerror}")

    # The velocity loop: the fraction of a forward-velocity error (command minus flown, in the yaw-only
    # frame) closed in one control step, least squares over the steps with an error above 0.2 m/s.
    num = den = 0.0
    for rows in episodes.values():
        for a_row, b_row in zip(rows, rows[1:]):
            c, s_ = math.cos(yaw_of(a_row)), math.sin(yaw_of(a_row))
            v0 = c * float(a_row["vx"]) + s_ * float(a_row["vy"])
            v1 = c * float(b_row["vx"]) + s_ * float(b_row["vy"])
            err = float(b_row["cmd_vx"]) - v0  # b_row's command acted during b_row's step
            if abs(err) > 0.2:
                num += (v1 - v0) * err
                den += err * err
    ended = [rows for rows in episodes.values() if rows[-1]["outcome"] != "running"]
    crashes = [rows for rows in ended if rows[-1]["outcome"] == "crash"]
    print(f"{a.trajectory}: {len(ended)} finished episodes, {len(crashes)} crashes")
    if den > 0:
        print(f"forward-velocity error closed per control step (all episodes): {num / den:.2f}")
    if not crashes:
        return
    half = a.hfov_deg / 2
    speed = [math.hypot(float(r[-1]["vx"]), float(r[-1]["vy"])) for r in crashes]
    cmd = [math.hypot(float(r[-1]["cmd_vx"]), float(r[-1]["cmd_vy"])) for r in crashes]
    off = [abs(travel_off_camera_deg(r[-1])) for r in crashes]
    in_view = sum(all(abs(travel_off_camera_deg(q)) < half for q in r[-a.window:]) for r in crashes)
    braking = sum(c < s - 0.1 for c, s in zip(cmd, speed))
    q = lambda xs: " / ".join(f"{x:.2f}" for x in statistics.quantiles(xs, n=4)) if len(xs) > 1 else f"{xs[0]:.2f}"
    print(f"horizontal speed at the contact (m/s), quartiles: {q(speed)}")
    print(f"commanded horizontal speed at the contact (m/s), quartiles: {q(cmd)}")
    print(f"travel direction off the camera's axis at the contact (deg), quartiles: {q(off)}")
    print(f"travelling inside the camera's {a.hfov_deg:g} deg field of view for the last {a.window} steps: "
          f"{in_view} of {len(crashes)}")
    print(f"commanding at least 0.1 m/s less than flown at the contact (braking): {braking} of {len(crashes)}")


if __name__ == "__main__":
    main()
