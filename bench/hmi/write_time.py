#!/usr/bin/env python3
"""bench/hmi: how long each DataWriter::write() call took on the demo cell's
threads (uprobe on entry and return, recorded by write_time.sh), per variant
and thread. Fast DDS delivers a sample to the readers of the same process
inside write(), on the writer's thread: a viewer's reader costs the camera,
perception and the solver what its delivery costs there, and if the viewer's
thread (at cpu_priority idle) held the reader's lock when it was preempted,
the writer waits for it. Either shows as longer writes in `both`.

Usage: write_time.py DIR   (files DIR/w.VARIANT.PAIR.PID.data)"""
import collections
import glob
import math
import os
import re
import subprocess

EVENT = re.compile(r"^\s*(.*?)\s+(\d+)\s+([\d.]+):\s+vgbench_write:(w|wr):")
import sys


def quantile(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, max(0, math.ceil(len(v) * q) - 1))] if v else float("nan")


def main():
    d = sys.argv[1]
    by = collections.defaultdict(lambda: collections.defaultdict(list))  # variant -> thread -> [ms]
    for path in sorted(glob.glob(os.path.join(d, "w.*.data"))):
        variant = os.path.basename(path).split(".")[1]
        out = subprocess.run(["perf", "script", "-i", path, "-F", "comm,tid,time,event"], capture_output=True, text=True).stdout
        entry = {}
        for line in out.splitlines():
            m = EVENT.match(line)  # "      camera 18895 54747.727403:  vgbench_write:w: "
            if not m:
                continue
            comm, tid, t, ev = m.group(1), m.group(2), float(m.group(3)), m.group(4)
            if ev == "w":
                entry[tid] = (comm, t)
            elif tid in entry:
                c, t0 = entry.pop(tid)
                by[variant][c].append(1000 * (t - t0))
    print("| variant | thread | writes | write() mean / p50 / p99 / max ms |")
    print("|---|---|---|---|")
    for variant in sorted(by):
        for c in sorted(by[variant]):
            v = by[variant][c]
            print(f"| {variant} | {c} | {len(v)} | {sum(v) / len(v):.3f} / {quantile(v, 0.5):.3f} / {quantile(v, 0.99):.3f} / {max(v):.3f} |")


if __name__ == "__main__":
    main()
