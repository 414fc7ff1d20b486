#!/usr/bin/env python3
"""A study's section of results/studies/SUMMARY.md from a kpam2 sweep directory (sweep.csv,
sweep.json, sweep.md), in Markdown: a heading, what was varied, a sentence per method made from
the numbers (the failure rate at every point, in the sweep's order, and where it crosses each
reference rate), and the sweep's table.

  python3 scripts/sweep_summary.py DIR --title TEXT [--about TEXT] [--reference METHOD=RATE …]

--reference open_loop=0.95: where that method's curve reaches that failure rate (a paper's figure).
"""
import argparse
import csv
import json
import os
import re
import sys

NAMES = {"closed_loop": "closed loop", "open_loop": "open loop", "pose_6dof": "6-DOF pose"}


def crossing(xs, ys, rate):
    """The first x where the piecewise-linear rate curve reaches `rate`, or None."""
    for (x0, y0), (x1, y1) in zip(zip(xs, ys), zip(xs[1:], ys[1:])):
        if (y0 - rate) * (y1 - rate) <= 0 and y0 != y1:
            return x0 + (rate - y0) * (x1 - x0) / (y1 - y0)
        if y0 == rate:
            return x0
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--title", required=True)
    ap.add_argument("--about", default="")
    ap.add_argument("--reference", action="append", default=[], metavar="METHOD=RATE")
    a = ap.parse_args()
    try:
        manifest = json.load(open(os.path.join(a.dir, "sweep.json")))
        rows = list(csv.DictReader(open(os.path.join(a.dir, "sweep.csv"), newline="")))
        table = [l for l in open(os.path.join(a.dir, "sweep.md")) if l.startswith("|")]
    except (OSError, ValueError) as e:
        print("sweep_summary: %s" % e, file=sys.stderr)
        return 2
    first = manifest["vary"][0]["pointer"]
    values = manifest["vary"][0]["values"]
    varied = ", ".join("`%s` = %s" % (v["pointer"], ", ".join(v["values"])) for v in manifest["vary"])
    print("\n## %s (`%s`, `kpam2 sweep`)\n" % (a.title, a.dir))
    if a.about:
        print(a.about + "\n")
    print("Varied (%s): %s. Plot: [%s](%s).\n" % (
        "paired" if manifest["mode"] == "zip" else "grid", varied, "sweep", os.path.join(
            os.path.basename(a.dir.rstrip("/")), "plots",
            "sweep_%s.png" % (re.sub(r"[^A-Za-z0-9.+-]+", "_", first).strip("_") or "key"))))
    methods = [m for m in NAMES if any(r["method"] == m for r in rows)]
    methods += sorted({r["method"] for r in rows} - set(methods))
    sentences = []
    for m in methods:
        rs = [r for r in rows if r["method"] == m]
        if len(manifest["vary"]) > 1 and manifest["mode"] == "grid":
            continue  # a grid: the table and the heat map say it
        rs.sort(key=lambda r: values.index(r[first]))
        rates = [float(r["rate"]) for r in rs]
        text = "%s fails %s" % (NAMES.get(m, m), " → ".join(
            "%d/%d" % (int(r["failures"]), int(r["trials"])) for r in rs))
        try:
            xs = [float(v.lstrip("x")) for v in [r[first] for r in rs]]
        except ValueError:
            xs = None
        for ref in a.reference:
            method, _, rate = ref.rpartition("=")
            if method != m:
                continue
            x = crossing(xs, rates, float(rate)) if xs else None
            text += " (the paper's %.0f %% %s)" % (100 * float(rate),
                                                  "at about %s = %.3g" % (first, x) if x is not None
                                                  else "is not reached in this range")
        sentences.append(text)
    if sentences:
        print("What it shows, from the numbers (at %s = %s in turn): %s.\n" % (first, ", ".join(values),
                                                                           "; ".join(sentences)))
    sys.stdout.write("".join(table))
    return 0


if __name__ == "__main__":
    sys.exit(main())
