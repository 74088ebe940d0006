#!/usr/bin/env python3
"""Where the demo drive's metric poses go wrong.

Reads the per-frame CSV of `camploc replay report --csv` (tools/demo.sh
writes out/demo/frames.csv) and the survey manifest the map was built from
(out/demo/survey/manifest.csv), and prints, for the frames with a metric
pose: the position error by whether the place was right, by the distance
from the true position to the nearest surveyed image, for the estimates
that sit on a surveyed image's position (a reference's own position: the
rotation-only and standpoint answers) and the others, and how often the
published sigma covers the error. With --can-json (the output of
`camploc can decode --json` on the demo's CAN log) also by inlier count.

    python3 docs/geometric/demo_pose_diagnose.py out/demo/frames.csv \\
        out/demo/survey/manifest.csv [--can-json FILE]
"""
import argparse
import csv
import json
import math
import sys


def pct(values, q):
    """Linear-interpolation percentile, as numpy's default."""
    a = sorted(values)
    if not a:
        return float("nan")
    k = (len(a) - 1) * q / 100.0
    f = int(k)
    c = min(f + 1, len(a) - 1)
    return a[f] + (a[c] - a[f]) * (k - f)


def line(name, rows):
    if not rows:
        print(f"  {name}: none")
        return
    e = [r["err"] for r in rows]
    within3 = sum(r["err"] <= 3 * r["sigma"] for r in rows if r["sigma"] is not None)
    with_sigma = sum(r["sigma"] is not None for r in rows)
    sig = [r["sigma"] for r in rows if r["sigma"] is not None]
    print(f"  {name}: {len(rows)} poses, error median {pct(e, 50):.2f} m, p90 {pct(e, 90):.2f} m; "
          f"sigma median {pct(sig, 50):.2f} m; within 3 sigma "
          f"{100.0 * within3 / max(with_sigma, 1):.1f} %")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frames", help="per-frame CSV of camploc replay report --csv")
    ap.add_argument("manifest", help="survey manifest the map was built from")
    ap.add_argument("--can-json", help="camploc can decode --json output of the same run")
    a = ap.parse_args()

    refs = []
    with open(a.manifest, newline="") as f:
        for r in csv.DictReader(f):
            if r.get("x_m"):
                refs.append((float(r["x_m"]), float(r["y_m"])))
    if not refs:
        sys.exit(f"{a.manifest}: no posed images (columns x_m, y_m)")

    inliers = {}
    if a.can_json:
        cur = None
        with open(a.can_json) as f:
            for text in f:
                j = json.loads(text)
                s = j["signals"]
                if j["message"] == "SitePosition" and s["XEast"] is not None:
                    cur = (round(s["XEast"], 3), round(s["YNorth"], 3))
                elif j["message"] == "LocalizationStatus" and cur is not None:
                    inliers[cur] = s["InlierCount"] or 0
                    cur = None

    rows = []
    with open(a.frames, newline="") as f:
        for r in csv.DictReader(f):
            if not r["position_error_m"]:
                continue
            tx, ty = float(r["truth_x_m"]), float(r["truth_y_m"])
            ex, ey = float(r["est_x_m"]), float(r["est_y_m"])
            rows.append({
                "err": float(r["position_error_m"]),
                "sigma": float(r["position_sigma_m"]) if r.get("position_sigma_m") else None,
                "place_ok": r["place_correct"] == "1",
                "truth_to_ref": min(math.hypot(tx - x, ty - y) for x, y in refs),
                "est_to_ref": min(math.hypot(ex - x, ey - y) for x, y in refs),
                "inliers": inliers.get((round(ex, 3), round(ey, 3))),
            })
    print(f"{a.frames}: {len(rows)} metric poses; {len(refs)} surveyed images in {a.manifest}")
    line("all", rows)
    print("by place:")
    line("place right", [r for r in rows if r["place_ok"]])
    line("place wrong", [r for r in rows if not r["place_ok"]])
    print("by where the estimate is:")
    line("on a surveyed image's position (< 1 cm)", [r for r in rows if r["est_to_ref"] < 0.01])
    line("elsewhere", [r for r in rows if r["est_to_ref"] >= 0.01])
    t = [r["truth_to_ref"] for r in rows]
    print(f"true position to the nearest surveyed image: median {pct(t, 50):.2f} m, "
          f"p90 {pct(t, 90):.2f} m")
    print("by the true position's distance to the nearest surveyed image:")
    for lo, hi in [(0, 1), (1, 2), (2, 5), (5, 1e9)]:
        label = f"{lo}-{hi} m" if hi < 1e9 else f">= {lo} m"
        line(label, [r for r in rows if lo <= r["truth_to_ref"] < hi])
    if inliers:
        print("by inlier count (LocalizationStatus InlierCount of the same estimate):")
        for lo, hi in [(0, 20), (20, 40), (40, 80), (80, 10**9)]:
            label = f"{lo}-{hi - 1}" if hi < 10**9 else f">= {lo}"
            line(label, [r for r in rows if r["inliers"] is not None and lo <= r["inliers"] < hi])


if __name__ == "__main__":
    main()
