#!/usr/bin/env python3
"""Summarises study result directories (trials.jsonl): per method the outcomes (successes and the
failure reasons, the pick's among them) and the detection's keypoint errors, median and 95th
percentile (nearest rank) over the trials that got a detection, in Markdown."""
import collections
import json
import math
import sys

PICK_FAILURES = {"grasp_failed", "object_dropped", "ik_failed", "collision_in_transit"}


def percentile(values, q):
    v = sorted(values)
    return v[max(0, math.ceil(q * len(v)) - 1)] if v else float("nan")


def main(dirs):
    print("# Studies beside the paper's tables\n")
    for d in dirs:
        rows = [json.loads(line) for line in open(f"{d}/trials.jsonl")]
        name = json.load(open(f"{d}/scenario.resolved.json")).get("name", d)
        print(f"## {name} (`{d}`)\n")
        print("| Method | Trials | Success | Reached the closed-loop start | Failures |")
        print("|---|---|---|---|---|")
        for method in sorted({r["method"] for r in rows}):
            rs = [r for r in rows if r["method"] == method]
            fails = collections.Counter(r["failure"] for r in rs if not r["success"])
            reached = sum(1 for r in rs if r["failure"] not in PICK_FAILURES)
            text = "; ".join(f"{n} {k.replace('_', ' ')}" for k, n in fails.most_common()) or "—"
            print(f"| {method} | {len(rs)} | {sum(r['success'] for r in rs)} | {reached} | {text} |")
        # The detection happens before the grasp: every trial that got one (not a failed detection).
        det = [r for r in rows if r["method"] == rows[0]["method"] and r["peg_keypoint_error_mm"] is not None
               and not (r["failure"] == "grasp_failed" and "no keypoint detection" in r["failure_detail"])]
        mm = [r["peg_keypoint_error_mm"] for r in det]
        deg = [r["peg_keypoint_error_deg"] for r in det]
        print(f"\nDetection error over {len(det)} detections ({rows[0]['method']} trials; the other methods "
              "see the same draws): position median "
              f"{percentile(mm, 0.5):.2f} mm, 95th percentile {percentile(mm, 0.95):.2f} mm (max {max(mm):.2f}); "
              f"angle (up to the section's symmetry) median {percentile(deg, 0.5):.2f} deg, "
              f"95th percentile {percentile(deg, 0.95):.2f} deg (max {max(deg):.2f}).\n")


if __name__ == "__main__":
    main(sys.argv[1:])
