#!/usr/bin/env python3
"""Cell-decision diagnosis of a grid CSV written by `camploc eval geo --grid`
(docs/geometric.md, grid section). For each file: location accuracy of the
vote, of the answer, of "the cell nearest the continuous position" and of
"the cell of the verified view a pure rotation explains best" (needs the
rotation inliers in the `verified` column, i.e. --standpoint-cells); whether
the true cell is among the verified views; the distance of the continuous
position from the true cell centre on the vote's misses; the vote margins.

    python3 docs/geometric/grid_diagnose.py docs/geometric/grid-garage-1ft-clean.csv
"""
import collections
import csv
import math
import sys


def pct(k, n):
    return "%.1f%%" % (100.0 * k / max(1, n))


for fn in sys.argv[1:]:
    rows = list(csv.DictReader(open(fn)))
    pts = collections.defaultdict(list)
    for r in rows:
        pts[int(r["cell"])].append((float(r["truth_x_m"]), float(r["truth_y_m"])))
    centre = {c: (sum(p[0] for p in v) / len(v), sum(p[1] for p in v) / len(v))
              for c, v in pts.items()}
    n = len(rows)
    count = collections.Counter()
    miss_dist, margin_wrong, margin_right = [], [], []
    for r in rows:
        if r["fix"] != "1":
            continue
        c, vote = int(r["cell"]), int(r["vote_cell"])
        count["vote"] += vote == c
        count["answer"] += int(r["est_cell"]) == c
        near = vote
        if r["continuous"] == "1":
            x, y = float(r["est_x_m"]), float(r["est_y_m"])
            near = min(centre, key=lambda k: (centre[k][0] - x) ** 2 + (centre[k][1] - y) ** 2)
            if vote != c:
                miss_dist.append(math.hypot(x - centre[c][0], y - centre[c][1]))
        count["nearest to continuous position"] += near == c
        views = [t.split(":") for t in r["verified"].split()]
        views = [(int(a[0]), int(a[1]), int(a[2])) for a in views]
        count["true cell verified"] += any(v[0] == c for v in views)
        best = max(views, key=lambda v: v[2]) if views else None
        count["most pure-rotation inliers"] += (best[0] if best and best[2] > 0 else vote) == c
        margin = int(r["cell_matches"]) - int(r["second_cell_matches"])
        (margin_right if vote == c else margin_wrong).append(margin)
    print(fn, n, "queries")
    for k, v in count.items():
        print("  %-32s %s" % (k, pct(v, n)))
    for name, v in (("continuous position to true centre on vote misses (m)", miss_dist),
                    ("vote margin, vote wrong", margin_wrong),
                    ("vote margin, vote right", margin_right)):
        v.sort()
        if v:
            print("  %s: median %.3g, p10 %.3g, p90 %.3g" % (name, v[len(v) // 2], v[len(v) // 10],
                                                             v[9 * len(v) // 10]))
