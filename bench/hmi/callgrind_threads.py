#!/usr/bin/env python3
"""bench/hmi: instructions per thread of the demo cell under callgrind
(--separate-threads=yes: one file per thread), so the viewers' work on the
pipeline's threads (camera -> perception -> solver) can be compared base
against both without timing noise.

Usage: callgrind_threads.py OUT_PREFIX [FUNCTION_REGEX ...]
  OUT_PREFIX: the --callgrind-out-file without the thread suffix (e.g. cg/base.1234).
  Prints, per thread file: the thread's total instructions (Ir), its role (found
  from the functions it ran), and for each FUNCTION_REGEX the calls made on that
  thread to matching functions and their inclusive Ir (the cost of the calls,
  callees included), per call."""
import collections
import glob
import re
import sys

# What marks a thread's role: a function only that thread runs (first match wins).
ROLES = [
    ("camera", r"FileSensor|file_sensor"),
    ("perception", r"PerceptionComponent|vacgrasp::perception::estimate|perception::segment"),
    ("plan-w (solver worker)", r"plan_worker|PlanWorker|ThreadPool.*plan|solve_object"),
    ("grasp_solver", r"GraspSolverLp|grasp_solver"),
    ("gripper", r"VacuumGripperSim|vacuum_gripper"),
    ("hmi", r"HmiWeb|hmi_web|vacgrasp::hmi::CellView|render_frame"),
    ("foxglove", r"FoxgloveBridge|foxglove_bridge|vacgrasp::foxglove::"),
]


def parse(path):
    names = {}
    self_ir = collections.Counter()
    incl = collections.Counter()
    calls = collections.Counter()
    total = 0
    fn = cfn = None
    pending = 0

    def resolve(s):
        m = re.match(r"\((\d+)\)(?: (.*))?$", s)
        if not m:
            return s
        if m.group(2) is not None:
            names[m.group(1)] = m.group(2)
        return names.get(m.group(1), m.group(1))

    with open(path, errors="replace") as f:
        for line in f:
            c = line[:1]
            if c.isdigit() or c in "+-*":
                parts = line.split()
                ir = int(parts[1]) if len(parts) > 1 else 0
                if pending:
                    incl[cfn] += ir
                    calls[cfn] += pending
                    pending = 0
                else:
                    self_ir[fn] += ir
            elif line.startswith("fn="):
                fn = resolve(line[3:].rstrip("\n"))
            elif line.startswith("cfn="):
                cfn = resolve(line[4:].rstrip("\n"))
            elif line.startswith("calls="):
                pending = int(line[6:].split()[0])
            elif line.startswith("summary:") or line.startswith("totals:"):
                total = max(total, int(line.split()[1]))
    return total, self_ir, incl, calls


def role_of(self_ir, incl):
    seen = list(self_ir) + list(incl)
    for role, pattern in ROLES:
        if any(re.search(pattern, n) for n in seen if n):
            return role
    top = max(self_ir, key=self_ir.get) if self_ir else "?"
    return "other: " + top[:60]


def main():
    prefix, patterns = sys.argv[1], sys.argv[2:]
    files = sorted(glob.glob(prefix + "-*")) or sorted(glob.glob(prefix))
    if not files:
        sys.exit(f"callgrind_threads.py: no file {prefix}-* (expected callgrind --separate-threads=yes output)")
    print(f"| thread file | role | Ir | " + " | ".join(f"{p}: calls, Ir per call" for p in patterns) + " |")
    print("|---|---|---|" + "---|" * len(patterns))
    for path in files:
        total, self_ir, incl, calls = parse(path)
        cells = []
        for p in patterns:
            r = re.compile(p)
            n = sum(v for k, v in calls.items() if k and r.search(k))
            ir = sum(v for k, v in incl.items() if k and r.search(k))
            cells.append(f"{n}, {ir / n:,.0f}" if n else "0")
        print(f"| {path.rsplit('/', 1)[-1]} | {role_of(self_ir, incl)} | {total:,} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
