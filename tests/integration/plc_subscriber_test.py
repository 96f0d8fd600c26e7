#!/usr/bin/python3
"""deploy/subscriber (the standalone C program on Cyclone DDS) against live
graphs over real DDS (Fast DDS writers, loopback, private domains 61 and 62).

  plc_subscriber_test.py demo     the vision graph (config/graphs/vision.yaml, the former demo): GraspCommand and VacuumStatus lines, CSV,
                                  silence detection (the graph stopped with SIGSTOP), the lost
                                  publisher (the graph ended) and exit code 3
  plc_subscriber_test.py cell     the cell graph (needs cell_controller): a PLC job over Modbus
                                  shows as CELL lines up to PLANNED, and its GraspCommand's seq
"""
import os
import re
import select
import signal
import socket
import subprocess
import sys
import time

EXE = os.environ["VACGRASP_EXE"]
SUB = os.environ["VACGRASP_SUBSCRIBER"]
SRC = os.environ["VACGRASP_SOURCE_DIR"]
STAMP = r"-?\d+\.\d{9}"
GRASPS = re.compile(r"^%s GRASPS  seq=\d+ src=%s n=\d+( first: obj=\d+ feasible=[01] x=-?\d+\.\d{6} y=-?\d+\.\d{6} "
                    r"z=-?\d+\.\d{6} level=\S+ p_bar=\d+\.\d{3})?$" % (STAMP, STAMP))
GRIPPER = re.compile(r"^%s GRIPPER seq=\d+ state=(IDLE|EVACUATING|HOLDING|RELEASED|FAULT) cup1_bar=\d+\.\d{4} "
                     r"cup2_bar=\d+\.\d{4} seal=[01][01] part=[01] fault=\d+$" % STAMP)
CELL = re.compile(r"^%s CELL    seq=(\d+) job=(\d+) req=(\d+) state=(\w+) code=(-?\d+) objects=(\d+) "
                  r"grasp_seq=(\d+) frame=%s$" % (STAMP, STAMP))


class Lines:
    """A child's stdout, line by line, with a deadline."""

    def __init__(self, proc):
        self.proc = proc
        self.buf = b""
        self.seen = []

    def next(self, timeout):
        deadline = time.time() + timeout
        while b"\n" not in self.buf:
            left = deadline - time.time()
            if left <= 0:
                return None
            r, _, _ = select.select([self.proc.stdout], [], [], left)
            if not r:
                return None
            chunk = os.read(self.proc.stdout.fileno(), 4096)
            if not chunk:
                return None
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        text = line.decode()
        self.seen.append(text)
        return text

    def until(self, pred, timeout, what):
        deadline = time.time() + timeout
        while True:
            line = self.next(max(0.0, deadline - time.time()))
            if line is not None and pred(line):
                return line
            if line is None or time.time() > deadline:
                raise AssertionError("no %s within %.0f s; got:\n%s" % (what, timeout, "\n".join(self.seen[-30:])))


def subscriber(domain, *extra):
    return subprocess.Popen([SUB, "--domain", str(domain), "--peer", "127.0.0.1", "--interface", "127.0.0.1", *extra],
                            stdout=subprocess.PIPE, stderr=sys.stderr)


def graph(path, domain, *sets):
    args = [EXE, "run", path, "--domain", str(domain)]
    for s in sets:
        args += ["--set", s]
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def stop(p):
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def check(cond, text):
    if not cond:
        raise AssertionError(text)


def demo():
    domain = 61
    sub = subscriber(domain, "--silence-s", "2", "--exit-on-lost")
    g = graph(os.path.join(SRC, "config/graphs/vision.yaml"), domain)
    try:
        out = Lines(sub)
        out.until(lambda l: "MATCHED topic=/vacgrasp/grasps" in l, 30, "MATCHED /vacgrasp/grasps")
        grasps = gripper = 0
        while grasps < 2 or gripper < 4:
            line = out.until(lambda l: " GRASPS " in l or " GRIPPER " in l, 20, "samples")
            if " GRASPS " in line:
                check(GRASPS.match(line), "GRASPS line format: " + line)
                grasps += 1
            else:
                check(GRIPPER.match(line), "GRIPPER line format: " + line)
                gripper += 1
        g.send_signal(signal.SIGSTOP)            # the publisher is still there, but silent
        out.until(lambda l: re.match(r"^%s SILENT  topic=/vacgrasp/grasps for_s=" % STAMP, l), 15, "SILENT /vacgrasp/grasps")
        g.send_signal(signal.SIGCONT)
        out.until(lambda l: " GRASPS " in l, 20, "samples after SIGCONT")
        stop(g)                                   # the publisher goes away
        out.until(lambda l: "LOST    topic=" in l, 30, "LOST")
        sub.wait(timeout=15)
        check(sub.returncode == 3, "exit code on a lost publisher with --exit-on-lost: %s" % sub.returncode)
    finally:
        g.send_signal(signal.SIGCONT) if g.poll() is None else None
        stop(g)
        stop(sub)
    # CSV: a header, then rows of a fixed column count.
    sub = subscriber(domain, "--csv", "--count", "6", "--duration", "40")
    g = graph(os.path.join(SRC, "config/graphs/vision.yaml"), domain)
    try:
        out = Lines(sub)
        header = out.next(10)
        check(header == "kind,stamp_s,seq,source_stamp_s,state,code,id,count,x,y,z,flags,level,value,text",
              "CSV header: %s" % header)
        rows = 0
        while rows < 6:
            line = out.until(lambda l: l.startswith(("GRASPS,", "GRIPPER,")), 30, "CSV rows")
            fields = re.findall(r'("(?:[^"]|"")*"|[^,]*)(?:,|$)', line)[:-1]
            check(len(fields) == 15, "CSV row with %d fields: %s" % (len(fields), line))
            rows += 1
        sub.wait(timeout=15)
        check(sub.returncode == 0, "exit code after --count: %s" % sub.returncode)
    finally:
        stop(g)
        stop(sub)


def cell():
    from pymodbus.client import ModbusTcpClient
    domain, port = 62, 15055
    sub = subscriber(domain)
    g = graph(os.path.join(SRC, "config/graphs/cell.yaml"), domain, "plc.port=%d" % port)
    try:
        out = Lines(sub)
        deadline = time.time() + 30
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
                break
            except OSError:
                check(time.time() < deadline, "no Modbus server")
                time.sleep(0.1)
        c = ModbusTcpClient("127.0.0.1", port=port, timeout=2)
        check(c.connect(), "connect")
        deadline = time.time() + 30
        while not c.read_holding_registers(100, 1, slave=1).registers[0] & 1:
            check(time.time() < deadline, "bridge never READY")
            time.sleep(0.05)
        c.write_registers(0, [1, 5150], slave=1)
        planned = out.until(lambda l: (m := CELL.match(l)) and m.group(3) == "5150" and m.group(4) == "PLANNED",
                            30, "CELL ... req=5150 state=PLANNED")
        grasp_seq = CELL.match(planned).group(7)
        states = [CELL.match(l).group(4) for l in out.seen if CELL.match(l) and CELL.match(l).group(3) == "5150"]
        check("WAIT_PLAN" in states, "the job's WAIT_PLAN line: %s" % states)
        check(any(re.match(r"^%s GRASPS  seq=%s " % (STAMP, grasp_seq), l) for l in out.seen) or
              out.until(lambda l: re.match(r"^%s GRASPS  seq=%s " % (STAMP, grasp_seq), l), 10, "the job's GRASPS"),
              "GRASPS seq=%s" % grasp_seq)
        c.close()
    finally:
        stop(g)
        stop(sub)


if __name__ == "__main__":
    {"demo": demo, "cell": cell}[sys.argv[1]]()
    print("ok")
