#!/usr/bin/python3
"""Trigger-to-RESULT_VALID latency at the PLC side of plc_bridge_modbus.

A pymodbus client plays the PLC: TRIGGER with a request id, then polls STATUS
every --poll-ms until RESULT_VALID, reads the result block, acknowledges. Over
the same run `vacgrasp topic echo` records /cell/status, /vacgrasp/objects and
/vacgrasp/grasps, so each job's perception time (ObjectEstimate.perception_ms),
planning time (max Grasp.solve_ms) and the controller's own time
(PLANNED.stamp - WAIT_FRAME.stamp) stand next to its PLC-side latency, and

  bridge_added_ms = PROCESSING_MS (the bridge's trigger edge -> result presented)
                    - (PLANNED.stamp - WAIT_FRAME.stamp)

is what the bridge adds: its 2 ms tick before /cell/trigger goes out, the DDS
hops in and out, the match and the block write (ms resolution).

  bench/plc/plc_latency.py BUILD_DIR [--graph config/graphs/cell.yaml] [--cycles 200]

The graph is run over Fast DDS on loopback, domain 64, bridge on port 15059.
Without cell_controller in the build, --graph tests/components/plc_bridge_modbus/fake_cell.yaml
(the stand-in controller: no perception, fixed delays) measures the bridge alone.
"""
import argparse
import json
import os
import re
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

from pymodbus.client import ModbusTcpClient

READY, RESULT_VALID = 1, 8


def pct(values, p):
    v = sorted(values)
    if not v:
        return float("nan")
    k = min(len(v) - 1, max(0, int(round(p / 100.0 * (len(v) - 1)))))
    return v[k]


def ns(t):
    return int(t["sec"]) * 1000000000 + int(t["nanosec"])


def loopback_graph(path, domain):
    text = open(path).read()
    base = os.path.dirname(os.path.abspath(path))
    text = re.sub(r"(\.\./)+[\w/.*]+", lambda m: os.path.normpath(os.path.join(base, m.group(0))), text)
    text = re.sub(r"(?m)^dds:.*(\n  .*)*",
                  "dds:\n  middleware: fastdds\n  domain_id: %d\n  interfaces: [127.0.0.1]\n  initial_peers: [127.0.0.1]"
                  % domain, text, count=1)
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(text)
    f.close()
    return f.name


class Echo:
    """`vacgrasp topic echo --format json` in the background, every sample kept."""

    def __init__(self, exe, topic, domain):
        self.samples = []
        self.proc = subprocess.Popen([exe, "topic", "echo", topic, "--format", "json", "--domain", str(domain),
                                      "--loopback", "--max-elements", "16", "--wait", "5"],
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        self.thread = threading.Thread(target=self.read, daemon=True)
        self.thread.start()

    def read(self):
        for line in self.proc.stdout:
            try:
                self.samples.append(json.loads(line))
            except ValueError:
                pass

    def stop(self):
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build", nargs="?", default="build")
    ap.add_argument("--graph", default="config/graphs/cell.yaml")
    ap.add_argument("--cycles", type=int, default=200)
    ap.add_argument("--poll-ms", type=float, default=10.0)
    ap.add_argument("--port", type=int, default=15059)
    ap.add_argument("--domain", type=int, default=64)
    ap.add_argument("--json", help="write every cycle's numbers here")
    a = ap.parse_args()
    exe = os.path.join(a.build, "bin", "vacgrasp")
    env = dict(os.environ)
    env.setdefault("VACGRASP_PLUGIN_PATH", os.path.join(a.build, "test_plugins"))
    graph = loopback_graph(a.graph, a.domain)
    run = subprocess.Popen([exe, "run", graph, "--set", "plc.port=%d" % a.port], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    echoes = {t: Echo(exe, t, a.domain) for t in ("/cell/status", "/vacgrasp/objects", "/vacgrasp/grasps")}
    rows = []
    try:
        c = ModbusTcpClient("127.0.0.1", port=a.port, timeout=2)
        deadline = time.time() + 60
        while not c.connect():
            assert time.time() < deadline, "no Modbus server"
            time.sleep(0.2)
        st = lambda: c.read_holding_registers(100, 1, slave=1).registers[0]
        while not st() & READY:
            assert time.time() < deadline, "never READY"
            time.sleep(0.05)
        time.sleep(3)  # discovery of the echo readers
        poll = a.poll_ms / 1000.0
        for i in range(a.cycles):
            rid = 1000 + i
            t0 = time.monotonic()
            c.write_registers(0, [1, rid], slave=1)
            while True:
                s = st()
                if s & RESULT_VALID:
                    break
                if time.monotonic() - t0 > 10:
                    raise RuntimeError("cycle %d: no result in 10 s (STATUS 0x%x)" % (i, s))
                time.sleep(poll)
            t1 = time.monotonic()
            b = c.read_holding_registers(200, 9, slave=1).registers
            assert b[1] == rid, "cycle %d: result of request %d" % (i, b[1])
            rows.append({"request_id": rid, "plc_ms": (t1 - t0) * 1e3, "code": b[2] - 65536 if b[2] > 32767 else b[2],
                         "processing_ms": b[8]})
            c.write_registers(0, [2], slave=1)   # TRIGGER falls, RESULT_ACK rises
            while st() & RESULT_VALID:
                time.sleep(0.002)
            c.write_registers(0, [0], slave=1)
        c.close()
        time.sleep(1.5)
    finally:
        for e in echoes.values():
            e.stop()
        run.send_signal(signal.SIGINT)
        try:
            run.wait(timeout=20)
        except subprocess.TimeoutExpired:
            run.kill()
        os.unlink(graph)
    # Join each cycle with its statuses, estimate and plan.
    status = echoes["/cell/status"].samples
    objects = {ns(o["header"]["source_stamp"]): o for o in echoes["/vacgrasp/objects"].samples}
    grasps = {int(g["header"]["seq"]): g for g in echoes["/vacgrasp/grasps"].samples}
    for r in rows:
        mine = [s for s in status if int(s["request_id"]) == r["request_id"]]
        wf = [s for s in mine if s["state"] in ("CELL_WAIT_FRAME", 1)]
        pl = [s for s in mine if s["state"] in ("CELL_PLANNED", 3)]
        if wf and pl:
            r["controller_ms"] = (ns(pl[0]["header"]["stamp"]) - ns(wf[0]["header"]["stamp"])) / 1e6
            r["bridge_added_ms"] = r["processing_ms"] - r["controller_ms"]
            o = objects.get(ns(pl[0]["frame_stamp"]))
            if o:
                r["perception_ms"] = float(o["perception_ms"])
            g = grasps.get(int(pl[0]["grasp_seq"]))
            if g and g["grasps"]:
                r["planning_ms"] = max(float(x["solve_ms"]) for x in g["grasps"])
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)
    load = open("/proc/loadavg").read().split()[:3]
    print("plc_latency: %d cycles on %s, pymodbus polling every %.0f ms, load average %s"
          % (len(rows), a.graph, a.poll_ms, " ".join(load)))
    print("%-28s %8s %8s %8s %8s  n" % ("ms", "median", "p99", "min", "max"))
    for key, label in (("plc_ms", "trigger -> RESULT_VALID (PLC)"), ("processing_ms", "PROCESSING_MS register"),
                       ("controller_ms", "controller WAIT_FRAME->PLANNED"), ("perception_ms", "perception_ms"),
                       ("planning_ms", "planning (max solve_ms)"), ("bridge_added_ms", "bridge added")):
        v = [r[key] for r in rows if key in r]
        if v:
            print("%-28s %8.1f %8.1f %8.1f %8.1f  %d" % (label, statistics.median(v), pct(v, 99), min(v), max(v), len(v)))
    codes = sorted(set(r["code"] for r in rows))
    print("result codes:", codes)


if __name__ == "__main__":
    main()
