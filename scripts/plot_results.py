#!/usr/bin/env python3
"""Plots of kpam2 result directories (matplotlib, Debian's python3-matplotlib).

  python3 scripts/plot_results.py DIR [DIR ...] --out PLOTS_DIR

Writes into PLOTS_DIR:
  failure_rates.png  failure rate per instance and method with 95 % Wilson intervals, one panel
                     per task (from each DIR/trials.jsonl);
  forces.png         when closed-loop trials made contact: the paper's Fig. 6 claim from the
                     records' contact profiles — the wrist wrench as measured varies with the
                     object and the grasp, re-expressed at the keypoint it is alike. Per task the
                     median and 25-75 % band over trials, from first contact.
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METHODS = {"closed_loop": "closed loop", "open_loop": "open loop", "pose_6dof": "6-DOF pose"}
COLOURS = {"closed_loop": "#2a6fdb", "open_loop": "#d9822b", "pose_6dof": "#7d4cb3"}


def wilson(failures, n, z=1.959964):
    if n == 0:
        return 0.0, 0.0
    p = failures / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def read_trials(dirs):
    records = []
    for d in dirs:
        path = os.path.join(d, "trials.jsonl")
        with open(path) as f:
            for line in f:
                if line.strip():
                    records.append(json.loads(line))
    return records


def plot_failure_rates(records, out):
    tasks = sorted({r["task"] for r in records})
    fig, axes = plt.subplots(len(tasks), 1, figsize=(11, 3.6 * len(tasks)), squeeze=False)
    for ax, task in zip(axes[:, 0], tasks):
        rs = [r for r in records if r["task"] == task]
        instances = sorted({r["instance"] for r in rs})
        methods = [m for m in METHODS if any(r["method"] == m for r in rs)]
        width = 0.8 / max(1, len(methods))
        for k, m in enumerate(methods):
            xs, ys, lo, hi = [], [], [], []
            for i, inst in enumerate(instances):
                cell = [r for r in rs if r["instance"] == inst and r["method"] == m]
                if not cell:
                    continue
                f = sum(1 for r in cell if not r["success"])
                a, b = wilson(f, len(cell))
                xs.append(i + (k - (len(methods) - 1) / 2) * width)
                ys.append(f / len(cell))
                lo.append(f / len(cell) - a)
                hi.append(b - f / len(cell))
            ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, color=COLOURS[m], label=METHODS[m], alpha=0.85)
        ax.set_xticks(range(len(instances)))
        ax.set_xticklabels(instances, rotation=30, ha="right", fontsize=8)
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("failure rate")
        ax.set_title(task.replace("_", " ") + ": failure rate per instance (95 % Wilson intervals)")
        ax.legend(fontsize=8, loc="upper right")
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


PERIOD_S = 0.1  # kContactProfilePeriod_s (lib/results/trial_record.h)


def quantiles(values, qs):
    v = sorted(values)
    out = []
    for q in qs:
        x = q * (len(v) - 1)
        i = int(math.floor(x))
        j = min(i + 1, len(v) - 1)
        out.append(v[i] + (v[j] - v[i]) * (x - i))
    return out


def plot_forces(records, out):
    """The paper's Fig. 6 from the records' contact profiles: per task (rows), the size of the
    contact force and torque change since first contact (columns), raw at the wrist and
    re-expressed at the keypoint, closed-loop trials: the median over trials and the band from the
    25th to the 75th percentile. A narrow band is a profile alike across instances and grasps."""
    rs = [r for r in records if r.get("contact_profile") and r["method"] == "closed_loop"]
    tasks = sorted({r["task"] for r in rs})
    fig, axes = plt.subplots(len(tasks), 2, figsize=(11, 3.2 * len(tasks)), squeeze=False)
    for row, task in zip(axes, tasks):
        cell = [r["contact_profile"] for r in rs if r["task"] == task]
        for col, (sl, unit, what) in enumerate(((slice(3, 6), "N", "force"), (slice(0, 3), "N·m", "torque"))):
            ax = row[col]
            for key, label, colour in (("wrist", "raw, at the wrist sensor", "#d9822b"),
                                       ("keypoint", "at the keypoint (the agent's input)", "#2a6fdb")):
                t, med, lo, hi = [], [], [], []
                for k in range(max(len(p[key]) for p in cell)):
                    v = [math.sqrt(sum(x * x for x in p[key][k][sl])) for p in cell if len(p[key]) > k]
                    if len(v) < 3:
                        continue
                    a, m, b = quantiles(v, (0.25, 0.5, 0.75))
                    t.append((k + 1) * PERIOD_S)
                    med.append(m)
                    lo.append(a)
                    hi.append(b)
                ax.fill_between(t, lo, hi, color=colour, alpha=0.25, lw=0)
                ax.plot(t, med, color=colour, lw=1.6, label=label)
            ax.set_title("%s: contact %s change (%d closed-loop trials)%s" % (
                task.replace("_", " "), what, len(cell),
                "\nthe same size raw and at the keypoint: one vector in two frames" if what == "force" else ""),
                fontsize=9)
            ax.set_xlabel("time from first contact (s)")
            ax.set_ylabel("|change| (%s)" % unit)
            ax.grid(alpha=0.3)
            if col == 1:
                ax.legend(fontsize=7, loc="upper right")
    fig.suptitle("Median and 25-75 % band over trials (instances and grasps); the spread figure is in table.md",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    try:
        records = read_trials(a.dirs)
    except (OSError, ValueError) as e:
        print("plot_results: %s" % e, file=sys.stderr)
        return 2
    os.makedirs(a.out, exist_ok=True)
    plot_failure_rates(records, os.path.join(a.out, "failure_rates.png"))
    written = ["failure_rates.png"]
    if any(r.get("contact_profile") and r["method"] == "closed_loop" for r in records):
        plot_forces(records, os.path.join(a.out, "forces.png"))
        written.append("forces.png")
    print("plot_results: %s in %s" % (", ".join(written), a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
