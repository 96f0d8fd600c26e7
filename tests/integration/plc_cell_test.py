#!/usr/bin/python3
"""config/graphs/cell.yaml as a PLC sees it: the real cell_controller (vision
mode), the triggered file camera, perception and the grasp solver on the demo
frames, the bridge on port 15056, Fast DDS on loopback, domain 65. Two jobs
through the whole handshake with pymodbus; each result comes from a frame
taken after its trigger and carries the demo's three objects."""
import os
import signal
import socket
import subprocess
import sys
import time

from pymodbus.client import ModbusTcpClient

EXE = os.environ["VACGRASP_EXE"]
SRC = os.environ["VACGRASP_SOURCE_DIR"]
PORT, DOMAIN = 15056, 65
READY, BUSY, ACQUIRED, RESULT_VALID, ERROR, TRIGGER_ACK = 1, 2, 4, 8, 16, 128


def main():
    run = subprocess.Popen([EXE, "run", os.path.join(SRC, "config/graphs/cell.yaml"), "--domain", str(DOMAIN),
                            "--set", "plc.port=%d" % PORT], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.time() + 60
        while True:
            try:
                socket.create_connection(("127.0.0.1", PORT), timeout=0.5).close()
                break
            except OSError:
                assert run.poll() is None, "the cell graph exited: " + run.stdout.read()
                assert time.time() < deadline, "no Modbus server"
                time.sleep(0.1)
        c = ModbusTcpClient("127.0.0.1", port=PORT, timeout=2)
        assert c.connect()
        st = lambda: c.read_holding_registers(100, 1, slave=1).registers[0]

        def wait(what, pred, timeout=20):
            t = time.time() + timeout
            while True:
                s = st()
                if pred(s):
                    return s
                assert time.time() < t, "timed out waiting for %s: STATUS 0x%02x ERROR_CODE %d" % (
                    what, s, c.read_holding_registers(102, 1, slave=1).registers[0])
                time.sleep(0.01)

        wait("READY", lambda s: s & READY, 60)
        frames = []
        for job, rid in enumerate((11, 12), start=1):
            c.write_registers(0, [1, rid], slave=1)
            wait("TRIGGER_ACK", lambda s: s & TRIGGER_ACK)
            s = wait("RESULT_VALID", lambda s: s & RESULT_VALID)
            assert s & ACQUIRED and not s & BUSY and not s & ERROR, "STATUS 0x%02x" % s
            block = c.read_holding_registers(200, 125, slave=1).registers + c.read_holding_registers(325, 86, slave=1).registers
            result_id, request_id, code, objects, picks = block[:5]
            assert (result_id, block[210]) == (job, job), "RESULT_ID and its guard: %d %d" % (result_id, block[210])
            assert request_id == rid
            assert code == 0, "RESULT_CODE %d" % code
            assert objects == 3, "the demo frames hold three objects, got %d" % objects
            assert 1 <= picks <= 10
            p = block[10:30]
            assert p[1] & 1, "pick 0 is feasible"
            assert 1 <= p[14] <= 3, "level index in paper_two_cup.yaml: %d" % p[14]
            assert p[18] > 0, "estimated mass"
            frames.append(((block[5] << 16) | block[6]) * 1000 + block[7])
            c.write_registers(0, [2], slave=1)          # TRIGGER falls, RESULT_ACK rises
            wait("RESULT_VALID=0", lambda s: not s & (RESULT_VALID | TRIGGER_ACK))
            c.write_registers(0, [0], slave=1)
        assert frames[1] > frames[0], "each job has its own, later frame: %s" % frames
        g = c.read_holding_registers(110, 5, slave=1).registers
        assert g[0] <= 4, "GRIPPER_STATE %d" % g[0]
        c.close()
    finally:
        run.send_signal(signal.SIGINT)
        try:
            run.wait(timeout=20)
        except subprocess.TimeoutExpired:
            run.kill()
    print("ok")


if __name__ == "__main__":
    main()
