#!/usr/bin/env python3
"""bench/hmi: how long each DataWriter::write() call took on the demo cell's
threads (uprobe on entry and return, recorded by write_time.sh), per variant
and thread. Fast DDS delivers a sample to the readers of the same process
inside write(), on the writer's thread: a viewer's reader costs the camera,
perception and the solver what its delivery costs there, and if the viewer's
thread (at cpu_priority idle) held the reader's lock when it was preempted,
the writer waits for it. Either shows as longer writes in `both`; the
context switches recorded with them (perf --switch-events) split the time a
write() spent off the CPU into blocked (asleep: a lock) and preempted (runnable:
waiting for a core).

Usage: write_time.py DIR   (files DIR/w.VARIANT.PAIR.PID.data)"""
import collections
import glob
import math
import os
import re
import subprocess

EVENT = re.compile(r"^\s*(.*?)\s+(\d+)\s+([\d.]+):\s+(?:vgbench_write:(w|wr):|PERF_RECORD_SWITCH ((?:IN|OUT)(?: preempt)?))")
import sys


def quantile(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, max(0, math.ceil(len(v) * q) - 1))] if v else float("nan")


def main():
    d = sys.argv[1]
    # variant -> thread -> [(duration, blocked, preempted)] in ms, one per write() call
    by = collections.defaultdict(lambda: collections.defaultdict(list))
    for path in sorted(glob.glob(os.path.join(d, "w.*.data"))):
        variant = os.path.basename(path).split(".")[1]
        out = subprocess.run(["perf", "script", "-i", path, "--show-switch-events", "-F", "comm,tid,time,event"],
                             capture_output=True, text=True).stdout
        entry, off = {}, {}  # tid -> (comm, t0, blocked, preempted); tid -> (t_out, preempted?)
        for line in out.splitlines():
            m = EVENT.match(line)
            if not m:
                continue
            comm, tid, t, ev = m.group(1), m.group(2), float(m.group(3)), m.group(4) or m.group(5)
            if ev == "w":
                entry[tid] = [comm, t, 0.0, 0.0]
            elif ev == "wr" and tid in entry:
                c, t0, blocked, preempted = entry.pop(tid)
                by[variant][c].append((1000 * (t - t0), 1000 * blocked, 1000 * preempted))
            elif ev.startswith("OUT"):
                off[tid] = (t, "preempt" in ev)
            elif ev.startswith("IN") and tid in off:
                t_out, was_preempted = off.pop(tid)
                if tid in entry:  # off the CPU inside write(): waiting for a lock (or a page), or for a core
                    entry[tid][3 if was_preempted else 2] += t - t_out
    print("| variant | thread | writes | write() mean / p99 / max ms | inside write(): blocked (off-CPU, not runnable) total / max ms, "
          "writes blocked > 1 ms | inside write(): preempted (runnable) max ms |")
    print("|---|---|---|---|---|---|")
    for variant in sorted(by):
        for c in sorted(by[variant]):
            v = by[variant][c]
            dur = [x[0] for x in v]
            blocked = [x[1] for x in v]
            print(f"| {variant} | {c} | {len(v)} | {sum(dur) / len(dur):.3f} / {quantile(dur, 0.99):.3f} / {max(dur):.3f} | "
                  f"{sum(blocked):.1f} / {max(blocked):.3f}, {sum(1 for b in blocked if b > 1)} | {max(x[2] for x in v):.3f} |")


if __name__ == "__main__":
    main()
