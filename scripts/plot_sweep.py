#!/usr/bin/env python3
"""Plots of a kpam2 parameter sweep (kpam2 sweep; matplotlib, Debian's python3-matplotlib).

  python3 scripts/plot_sweep.py DIR [--out PLOTS_DIR] [--reference LABEL=RATE …]
                                                          (default PLOTS_DIR: DIR/plots)

Reads DIR/sweep.csv and DIR/sweep.json and writes into PLOTS_DIR:
  sweep_<key>.png   for each varied key: the failure rate against the key's values, one line per
                    method (in a grid over several keys, one per method and value of the other
                    keys), with its 95 % Wilson interval as a band. Values that are numbers (or
                    scale factors xF) are placed by value, others in their order. For a --zip
                    sweep one plot, against the first key (the others paired with it). Each
                    --reference draws a dashed line at a failure rate (e.g. a paper's figure);
  sweep_heatmap.png for a grid over two keys: the failure rate over both, one panel per method,
                    each cell labelled failures/trials.
"""
import argparse
import csv
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METHODS = {"closed_loop": "closed loop", "open_loop": "open loop", "pose_6dof": "6-DOF pose"}
COLOURS = {"closed_loop": "#2a6fdb", "open_loop": "#d9822b", "pose_6dof": "#7d4cb3"}
STYLES = ["-", "--", ":", "-."]


def safe(s):
    return re.sub(r"[^A-Za-z0-9.+-]+", "_", s).strip("_") or "key"


def numeric(values):
    """The values as numbers (a scale factor xF as F), or None when one is not a number."""
    out = []
    for v in values:
        try:
            out.append(float(v[1:] if v.startswith("x") else v))
        except ValueError:
            return None
    return out


def method_order(rows):
    seen = []
    for r in rows:
        if r["method"] not in seen:
            seen.append(r["method"])
    return sorted(seen, key=lambda m: (list(METHODS).index(m) if m in METHODS else len(METHODS), m))


def plot_key(rows, manifest, axis, out, references=()):
    pointers = [a["pointer"] for a in manifest["vary"]]
    values = manifest["vary"][axis]["values"]
    nums = numeric(values)
    pos = {v: (nums[i] if nums is not None else i) for i, v in enumerate(values)}
    others = [i for i in range(len(pointers)) if i != axis] if manifest["mode"] == "grid" else []
    fig, ax = plt.subplots(figsize=(7, 4.2))
    groups = {}
    for r in rows:
        key = (r["method"], tuple(r[pointers[i]] for i in others))
        groups.setdefault(key, []).append(r)
    combos = sorted({k[1] for k in groups})
    for m in method_order(rows):
        for c, combo in enumerate(combos):
            rs = sorted(groups.get((m, combo), []), key=lambda r: pos[r[pointers[axis]]])
            if not rs:
                continue
            xs = [pos[r[pointers[axis]]] for r in rs]
            ys = [float(r["rate"]) for r in rs]
            lo = [float(r["wilson_lo"]) for r in rs]
            hi = [float(r["wilson_hi"]) for r in rs]
            label = METHODS.get(m, m) + "".join(", %s=%s" % (pointers[i], v) for i, v in zip(others, combo))
            colour = COLOURS.get(m)
            ax.plot(xs, ys, STYLES[c % len(STYLES)], marker="o", color=colour, label=label)
            ax.fill_between(xs, lo, hi, color=colour, alpha=0.15, linewidth=0)
    for label, rate in references:
        ax.axhline(rate, color="#555555", ls="--", lw=1)
        ax.text(ax.get_xlim()[0], rate + 0.01, label, fontsize=7, color="#555555", va="bottom")
    if nums is None:
        ax.set_xticks(range(len(values)))
        ax.set_xticklabels(values, rotation=20, ha="right", fontsize=8)
    scale = all(v.startswith("x") for v in values)
    paired = "".join(", with " + pointers[i] for i in range(len(pointers)) if i != axis) \
        if manifest["mode"] == "zip" else ""
    ax.set_xlabel(pointers[axis] + (" (scale factor of the scenario's value)" if scale else "") + paired,
                  fontsize=8 if paired else 10)
    ax.set_ylabel("failure rate")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("%s: failure rate vs %s (95 %% Wilson bands)" % (manifest["scenario_name"], pointers[axis]),
                 fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def plot_heatmap(rows, manifest, out):
    (pa, va), (pb, vb) = [(a["pointer"], a["values"]) for a in manifest["vary"]]
    methods = method_order(rows)
    fig, axes = plt.subplots(1, len(methods), figsize=(1.2 + 4.2 * len(methods), 3.8), squeeze=False)
    for ax, m in zip(axes[0], methods):
        grid = [[float("nan")] * len(vb) for _ in va]
        text = [[""] * len(vb) for _ in va]
        for r in rows:
            if r["method"] == m:
                i, j = va.index(r[pa]), vb.index(r[pb])
                grid[i][j] = float(r["rate"])
                text[i][j] = "%s/%s" % (r["failures"], r["trials"])
        im = ax.imshow(grid, vmin=0, vmax=1, cmap="magma_r", aspect="auto", origin="lower")
        for i in range(len(va)):
            for j in range(len(vb)):
                ax.text(j, i, text[i][j], ha="center", va="center", fontsize=8,
                        color="white" if grid[i][j] > 0.6 else "black")
        ax.set_xticks(range(len(vb)))
        ax.set_xticklabels(vb, fontsize=8)
        ax.set_yticks(range(len(va)))
        ax.set_yticklabels(va, fontsize=8)
        ax.set_xlabel(pb)
        ax.set_ylabel(pa)
        ax.set_title("%s: failure rate" % METHODS.get(m, m), fontsize=10)
    fig.colorbar(im, ax=list(axes[0]), shrink=0.9)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--out")
    ap.add_argument("--reference", action="append", default=[], metavar="LABEL=RATE",
                    help="a dashed line at this failure rate (a fraction), labelled")
    a = ap.parse_args()
    references = []
    for r in a.reference:
        label, _, rate = r.rpartition("=")
        try:
            references.append((label, float(rate)))
        except ValueError:
            print("plot_sweep: --reference %s: expected LABEL=RATE with RATE a fraction" % r, file=sys.stderr)
            return 2
    out = a.out or os.path.join(a.dir, "plots")
    try:
        with open(os.path.join(a.dir, "sweep.json")) as f:
            manifest = json.load(f)
        with open(os.path.join(a.dir, "sweep.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, ValueError) as e:
        print("plot_sweep: %s (a finished kpam2 sweep directory?)" % e, file=sys.stderr)
        return 2
    os.makedirs(out, exist_ok=True)
    written = []
    axes = manifest["vary"][:1] if manifest["mode"] == "zip" else manifest["vary"]
    for axis, v in enumerate(axes):
        name = "sweep_%s.png" % safe(v["pointer"])
        plot_key(rows, manifest, axis, os.path.join(out, name), references)
        written.append(name)
    if manifest["mode"] == "grid" and len(manifest["vary"]) == 2:
        plot_heatmap(rows, manifest, os.path.join(out, "sweep_heatmap.png"))
        written.append("sweep_heatmap.png")
    print("plot_sweep: %s in %s" % (", ".join(written), out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
