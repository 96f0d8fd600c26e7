#!/usr/bin/env python3
"""Runs perception_mosd_origin_bench at every sub-grid phase and sums the counts.

The organized path segments every step-th pixel (step 3 on the mOSD scenes), so
where that sub-grid starts is an accident of the image's origin. A change to the
perception is real only when it holds over every phase; this script runs the
bench with --phase-shift X,Y for X, Y in 0..step-1 (empty columns / rows before
the image; for an unorganized cloud, before its re-grid: test56 and test58 are
measured at every phase too, since session 10) and prints, per category and
summed over the phases, found / false / origin-right / estimates (truth by
object), then every scene whose counts differ between phases.

Usage: mosd_phase_sweep.py BENCH_BINARY [MOSD_DIR] [--step 3] [-- extra bench args]
  MOSD_DIR: default ../shared/data/real/mosd beside the source tree (the bench's own default).
"""
import argparse
import collections
import os
import subprocess
import sys

CATEGORY_ORDER = ["boxes", "stacked", "occluded", "cylinders", "mixed", "complex"]


def parse_scene_rows(text):
    """Returns {scene: (category, objects, found, false, right, estimates)}."""
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 6 or cells[0] in ("scene", "---") or "/" not in cells[3]:
            continue
        try:
            found, false = (int(v) for v in cells[3].split("/"))
            right, estimates = (int(v) for v in cells[4].split("/"))
            objects = int(cells[2])
        except ValueError:
            continue
        rows[cells[0]] = (cells[1], objects, found, false, right, estimates)
    return rows


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("bench")
    parser.add_argument("mosd_dir", nargs="?", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "data", "real", "mosd"))
    parser.add_argument("--step", type=int, default=3)
    parser.add_argument("extra", nargs="*")
    args = parser.parse_args()

    per_phase = {}
    for y in range(args.step):
        for x in range(args.step):
            command = [args.bench, args.mosd_dir, "--no-pcl", "--phase-shift", f"{x},{y}"] + args.extra
            result = subprocess.run(command, capture_output=True, text=True)
            if result.returncode != 0:
                sys.exit(f"mosd_phase_sweep: {' '.join(command)} exited {result.returncode}:\n{result.stderr}")
            rows = parse_scene_rows(result.stdout)
            if not rows:
                sys.exit(f"mosd_phase_sweep: no scene rows in the output of {' '.join(command)}")
            per_phase[(x, y)] = rows
            print(f"phase {x},{y}: {len(rows)} scenes", file=sys.stderr, flush=True)

    phases = sorted(per_phase)
    scenes = sorted(per_phase[phases[0]])
    print(f"| phase | objects | found | false | origins right / estimates |")
    print("|---|---|---|---|---|")
    totals = collections.Counter()
    for phase in phases:
        c = collections.Counter()
        for s in scenes:
            _, objects, found, false, right, estimates = per_phase[phase][s]
            c.update(objects=objects, found=found, false=false, right=right, estimates=estimates)
        totals.update(c)
        print(f"| {phase[0]},{phase[1]} | {c['objects']} | {c['found']} | {c['false']} | {c['right']}/{c['estimates']} |")
    print(f"| sum | {totals['objects']} | {totals['found']} | {totals['false']} | {totals['right']}/{totals['estimates']} |")

    print()
    print("| category (sum over phases) | objects | found | false per object | origin recall | origin precision |")
    print("|---|---|---|---|---|---|")
    categories = sorted({per_phase[phases[0]][s][0] for s in scenes},
                        key=lambda c: (CATEGORY_ORDER.index(c) if c in CATEGORY_ORDER else 99, c))
    for category in ["all"] + categories:
        for split in (("learn", "test") if category != "all" else ("",)):
            c = collections.Counter()
            for phase in phases:
                for s in scenes:
                    cat, objects, found, false, right, estimates = per_phase[phase][s]
                    if category != "all" and (cat != category or not s.startswith(split)):
                        continue
                    c.update(objects=objects, found=found, false=false, right=right, estimates=estimates)
            if c["objects"] == 0:
                continue
            name = category if category == "all" else f"{split} {category}"
            print(f"| {name} | {c['objects'] // len(phases)} | {c['found'] / c['objects']:.3f} | "
                  f"{c['false'] / c['objects']:.3f} | {c['right'] / c['objects']:.3f} | "
                  f"{(c['right'] / c['estimates']) if c['estimates'] else 0:.3f} |")

    print()
    print("scenes whose counts depend on the phase (found/false right/estimates per phase, in the order above):")
    for s in scenes:
        values = [per_phase[p][s][2:] for p in phases]
        if len(set(values)) > 1:
            print(f"  {s}: " + "  ".join(f"{v[0]}/{v[1]} {v[2]}/{v[3]}" for v in values))


if __name__ == "__main__":
    main()
