#!/usr/bin/env python3
"""bench/hmi: how long the demo cell's threads waited for a core (scheduling
delay: woken or preempted, runnable, not running), from `perf sched record`
files of sched_delay.sh, per variant and thread group. A viewer that takes a
core from the pipeline shows as more delay on camera / perception /
grasp_solver / plan-w*; other agents' load shows in both variants.

Usage: sched_delay.py DIR   (files DIR/sched.VARIANT.PAIR.PID.data)"""
import collections
import glob
import math
import os
import re
import subprocess
import sys

LINE = re.compile(r"^\s*[\d.]+\s+\[\d+\]\s+(.*?)\[(\d+)/(\d+)\]\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s*$")
PIPELINE = ["camera", "perception", "grasp_solver", "plan-w*"]


def group(name):
    return "plan-w*" if name.startswith("plan-w") else name


def quantile(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, max(0, math.ceil(len(v) * q) - 1))] if v else float("nan")


def main():
    d = sys.argv[1]
    by = collections.defaultdict(lambda: collections.defaultdict(list))  # variant -> group -> [(delay, run)]
    windows = collections.Counter()
    for path in sorted(glob.glob(os.path.join(d, "sched.*.data"))):
        _, variant, _, pid, _ = os.path.basename(path).split(".")
        out = subprocess.run(["perf", "sched", "timehist", "-i", path], capture_output=True, text=True).stdout
        times = []
        for line in out.splitlines():
            m = LINE.match(line)
            if not m:
                continue
            times.append(float(line.split()[0]))
            if m.group(3) != pid:
                continue
            by[variant][group(m.group(1))].append((float(m.group(5)), float(m.group(6))))
        if times:
            windows[variant] += times[-1] - times[0]
    print("| variant | thread group | times scheduled in | sched delay mean / p99 / max ms | delay total, ms per s | ran, % of a core |")
    print("|---|---|---|---|---|---|")
    for variant in sorted(by):
        w = windows[variant] or float("nan")
        groups = sorted(by[variant], key=lambda g: (g not in PIPELINE, PIPELINE.index(g) if g in PIPELINE else 0, g))
        for g in groups:
            ev = by[variant][g]
            delays = [e[0] for e in ev]
            print(f"| {variant} | {g} | {len(ev)} | {sum(delays) / len(delays):.3f} / {quantile(delays, 0.99):.3f} / {max(delays):.3f} | "
                  f"{sum(delays) / w:.2f} | {100 * sum(e[1] for e in ev) / 1000 / w:.1f} |")


if __name__ == "__main__":
    main()
