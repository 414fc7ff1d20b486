#!/usr/bin/env python3
"""Plots of kpam2 result directories (matplotlib, Debian's python3-matplotlib).

  python3 scripts/plot_results.py DIR [DIR ...] --out PLOTS_DIR

Writes into PLOTS_DIR:
  failure_rates.png  failure rate per instance and method with 95 % Wilson intervals, one panel
                     per task (from each DIR/trials.jsonl);
  forces.png         when the runs have per-trial logs (kpam2 run --log ...): the paper's Fig. 6
                     claim — the wrist torque as measured varies with the object and the grasp,
                     the same torque re-expressed at the keypoint is alike across instances. One
                     line per logged trial, time from its first contact.
"""
import argparse
import csv
import glob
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


def read_log(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows


def norm3(row, a, b, c):
    return math.sqrt(float(row[a]) ** 2 + float(row[b]) ** 2 + float(row[c]) ** 2)


def plot_forces(logs, instance_of, out):
    fig, (ax_s, ax_k) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for path in logs:
        rows = read_log(path)
        if not rows:
            continue
        contact = next((i for i, r in enumerate(rows) if float(r["true_contact_N"]) > 0.5), None)
        if contact is None:
            continue
        t0 = float(rows[contact]["t_s"])
        t = [float(r["t_s"]) - t0 for r in rows[contact:]]
        # Torques about the sensor and about the keypoint, minus their value just before contact
        # (gravity and bias), so that only what the contact adds is compared.
        base = rows[max(0, contact - 1)]
        ts = [math.dist([float(r[k]) for k in ("FS_tx_Nm", "FS_ty_Nm", "FS_tz_Nm")],
                        [float(base[k]) for k in ("FS_tx_Nm", "FS_ty_Nm", "FS_tz_Nm")]) for r in rows[contact:]]
        tk = [math.dist([float(r[k]) for k in ("FK_tx_Nm", "FK_ty_Nm", "FK_tz_Nm")],
                        [float(base[k]) for k in ("FK_tx_Nm", "FK_ty_Nm", "FK_tz_Nm")]) for r in rows[contact:]]
        label = instance_of.get(os.path.basename(path), os.path.basename(path))
        ax_s.plot(t, ts, lw=0.8, label=label)
        ax_k.plot(t, tk, lw=0.8, label=label)
    ax_s.set_title("contact torque at the wrist sensor (raw)")
    ax_k.set_title("the same, re-expressed at the keypoint")
    for ax in (ax_s, ax_k):
        ax.set_xlabel("time from first contact (s)")
        ax.grid(alpha=0.3)
    ax_s.set_ylabel("|torque change| (N·m)")
    ax_k.legend(fontsize=7, loc="upper right")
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
    instance_of = {"%s_%d.csv" % (r["method"], r["trial"]): "%s (%s)" % (r["instance"], r["method"]) for r in records}
    logs = sorted(p for d in a.dirs for p in glob.glob(os.path.join(d, "logs", "*.csv")))
    if logs:
        plot_forces(logs, instance_of, os.path.join(a.out, "forces.png"))
        written.append("forces.png")
    print("plot_results: %s in %s" % (", ".join(written), a.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
