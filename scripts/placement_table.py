#!/usr/bin/env python3
"""Failure rate by hole placement (paper Sec. II-D: retargeting by the nominal frame).

Reads DIR/trials.jsonl and prints, per method, the failure rate in terciles of the hole's x, y
and yaw, with 95 % Wilson intervals. If the nominal frame makes the agent placement-invariant,
the rates agree within their intervals.

Usage: scripts/placement_table.py DIR [DIR ...]
"""
import json
import math
import sys


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def main(dirs):
    records = []
    for d in dirs:
        with open(f"{d}/trials.jsonl") as f:
            records += [json.loads(line) for line in f if line.strip()]
    methods = sorted({r["method"] for r in records})
    keys = [("placement_x_mm", "x (mm)"), ("placement_y_mm", "y (mm)"), ("placement_yaw_deg", "yaw (deg)")]
    print("| Method | Placement | Bin | Failures/Trials | Rate | 95 % Wilson |")
    print("|---|---|---|---|---|---|")
    for m in methods:
        rs = [r for r in records if r["method"] == m]
        for key, label in keys:
            values = sorted(r[key] for r in rs)
            if not values:
                continue
            cuts = [values[len(values) // 3], values[2 * len(values) // 3]]
            bins = [[], [], []]
            for r in rs:
                b = 0 if r[key] < cuts[0] else (1 if r[key] < cuts[1] else 2)
                bins[b].append(r)
            edges = [values[0], cuts[0], cuts[1], values[-1]]
            for b in range(3):
                n = len(bins[b])
                k = sum(1 for r in bins[b] if not r["success"])
                lo, hi = wilson(k, n)
                rate = 100.0 * k / n if n else 0.0
                print(f"| {m} | {label} | {edges[b]:.0f} – {edges[b + 1]:.0f} | {k}/{n} | {rate:.0f}% | {100 * lo:.0f}–{100 * hi:.0f}% |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    main(sys.argv[1:])
