#!/usr/bin/python3
"""The PLC bridge (plc_bridge_modbus) over Modbus TCP, driven by clients
nobody here wrote: Debian's python3-pymodbus and mbpoll, plus raw sockets for
the malformed frames. Each test starts its own graph (fake_cell.yaml: the
bridge and a stand-in controller, inproc) with `vacgrasp run` on the port in
PLC_TEST_PORT; register map and handshake: docs/plc.md."""
import os
import signal
import socket
import struct
import subprocess
import sys
import time
import unittest

from pymodbus.client import ModbusTcpClient

EXE = os.environ["VACGRASP_EXE"]
GRAPH = os.environ["PLC_TEST_GRAPH"]
PORT = int(os.environ["PLC_TEST_PORT"])
MBPOLL = os.environ.get("MBPOLL", "mbpoll")
HOST = os.environ.get("PLC_TEST_HOST", "127.0.0.1")

CONTROL, REQUEST_ID, PLC_HEARTBEAT = 0, 1, 2
STATUS, HEARTBEAT, ERROR_CODE, RESULTS_QUEUED, RESULTS_LOST = 100, 101, 102, 103, 104
RESULT_ID, RESULT_REQUEST_ID, RESULT_CODE, OBJECT_COUNT, PICK_COUNT = 200, 201, 202, 203, 204
FRAME_TIME_S, FRAME_TIME_MS, PROCESSING_MS, PICKS, GUARD = 205, 207, 208, 210, 410
TRIGGER, RESULT_ACK, RESET = 1, 2, 4
READY, BUSY, ACQUIRED, RESULT_VALID, ERROR, QUEUE_OVERFLOW, HB_LOST, TRIGGER_ACK = (1 << i for i in range(8))
WAIT_S = 10.0


def s16(v):
    return v - 65536 if v >= 32768 else v


def u32(words, at, big=True):
    hi, lo = (words[at], words[at + 1]) if big else (words[at + 1], words[at])
    return (hi << 16) | lo


def i32(words, at, big=True):
    v = u32(words, at, big)
    return v - (1 << 32) if v >= (1 << 31) else v


class Cell:
    """One graph: the bridge and the stand-in controller, in a child process."""

    def __init__(self, sets=()):
        args = [EXE, "run", GRAPH, "--set", "plc.port=%d" % PORT, "--set", "plc.address=%s" % HOST]
        for s in sets:
            args += ["--set", s]
        self.log = open(os.path.join(os.environ.get("TMPDIR", "/tmp"), "plc_test_%d.log" % PORT), "w+")
        self.proc = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT)
        deadline = time.time() + 30
        while True:
            if self.proc.poll() is not None:
                raise RuntimeError("vacgrasp run exited %s:\n%s" % (self.proc.returncode, self.text()))
            try:
                socket.create_connection((HOST, PORT), timeout=0.5).close()
                break
            except OSError:
                if time.time() > deadline:
                    raise RuntimeError("no Modbus server on %s:%d after 30 s:\n%s" % (HOST, PORT, self.text()))
                time.sleep(0.05)

    def text(self):
        self.log.flush()
        self.log.seek(0)
        return self.log.read()

    def close(self):
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()


class Plc:
    """What a PLC program does, on pymodbus."""

    def __init__(self):
        self.c = ModbusTcpClient(HOST, port=PORT, timeout=2)
        assert self.c.connect(), "cannot connect to %s:%d" % (HOST, PORT)
        self.control = 0

    def read(self, address, count=1, input_registers=False):
        f = self.c.read_input_registers if input_registers else self.c.read_holding_registers
        r = f(address, count, slave=1)
        assert not r.isError(), "read %d x%d: %s" % (address, count, r)
        return list(r.registers)

    def status(self):
        return self.read(STATUS)[0]

    def write(self, address, values):
        r = self.c.write_registers(address, values, slave=1)
        assert not r.isError(), "write %d %s: %s" % (address, values, r)

    def set_control(self, bits, on):
        self.control = (self.control | bits) if on else (self.control & ~bits)
        self.write(CONTROL, [self.control])

    def wait(self, what, pred, timeout=WAIT_S):
        deadline = time.time() + timeout
        while True:
            s = self.status()
            if pred(s):
                return s
            if time.time() > deadline:
                raise AssertionError("timed out waiting for %s; STATUS=0x%02x ERROR_CODE=%d"
                                     % (what, s, s16(self.read(ERROR_CODE)[0])))
            time.sleep(0.01)

    def wait_ready(self):
        return self.wait("READY", lambda s: s & READY)

    def trigger(self, request_id):
        """Rising edge with the request id in the same write; returns STATUS after the edge."""
        self.control |= TRIGGER
        self.write(CONTROL, [self.control, request_id])
        return self.status()

    def untrigger(self):
        self.set_control(TRIGGER, False)

    def job(self, request_id):
        """trigger -> TRIGGER_ACK -> BUSY falls (the result exists) -> trigger falls."""
        self.trigger(request_id)
        self.wait("TRIGGER_ACK", lambda s: s & TRIGGER_ACK)
        self.wait("BUSY=0", lambda s: not s & BUSY)
        self.untrigger()

    def result_block(self):
        """200..410 in chunks of <= 125 registers, as a PLC reads it."""
        words = self.read(200, 125) + self.read(325, 86)
        return {200 + i: w for i, w in enumerate(words)}

    def ack(self):
        self.set_control(RESULT_ACK, True)
        self.wait("RESULT_VALID=0", lambda s: not s & RESULT_VALID)
        self.set_control(RESULT_ACK, False)

    def close(self):
        self.c.close()


def mbpoll(*args):
    r = subprocess.run([MBPOLL, "-m", "tcp", "-p", str(PORT), "-0", "-1", *args],
                       capture_output=True, text=True, timeout=20)
    return r.returncode, r.stdout + r.stderr


def mbpoll_values(out):
    vals = []
    for line in out.splitlines():
        line = line.strip()
        if line.startswith("[") and "]:" in line:
            vals.append(line.split("]:", 1)[1].strip())
    return vals


def mbap(tid, pdu, unit=1, protocol=0):
    return struct.pack(">HHHB", tid, protocol, len(pdu) + 1, unit) + pdu


def recv_frame(sock):
    head = b""
    while len(head) < 7:
        chunk = sock.recv(7 - len(head))
        if not chunk:
            raise AssertionError("connection closed after %d bytes" % len(head))
        head += chunk
    tid, proto, length, unit = struct.unpack(">HHHB", head)
    body = b""
    while len(body) < length - 1:
        chunk = sock.recv(length - 1 - len(body))
        if not chunk:
            raise AssertionError("connection closed mid-frame")
        body += chunk
    return tid, unit, body


class PlcModbusTest(unittest.TestCase):
    sets = ()

    def start(self, *sets):
        self.cell = Cell(sets)
        self.addCleanup(self.stop_cell)
        self.plc = Plc()
        self.addCleanup(self.plc.close)
        self.plc.wait_ready()
        return self.plc

    def stop_cell(self):
        text = self.cell.text()
        self.cell.close()
        if sys.exc_info()[0] is not None or os.environ.get("PLC_TEST_VERBOSE"):
            print(text)

    # --- the handshake ---------------------------------------------------------------
    def test_full_handshake_echoes_the_request_id_and_guard(self):
        plc = self.start()
        self.assertEqual(plc.read(RESULT_ID)[0], 0, "no result yet")
        s = plc.trigger(4711)
        self.assertTrue(s & TRIGGER_ACK and s & BUSY, "STATUS after the edge: 0x%02x" % s)
        self.assertFalse(s & ACQUIRED)
        plc.wait("ACQUIRED", lambda s: s & ACQUIRED)
        s = plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        self.assertFalse(s & BUSY)
        b = plc.result_block()
        self.assertEqual(b[RESULT_ID], 1)
        self.assertEqual(b[GUARD], b[RESULT_ID])
        self.assertEqual(b[RESULT_REQUEST_ID], 4711)
        self.assertEqual(s16(b[RESULT_CODE]), 0)
        self.assertEqual(b[OBJECT_COUNT], 3)
        self.assertEqual(b[PICK_COUNT], 3)
        words = [b[200 + i] for i in range(211)]
        frame_s = u32(words, FRAME_TIME_S - 200)
        self.assertGreater(frame_s, 1600000000)
        self.assertLess(b[FRAME_TIME_MS], 1000)
        self.assertGreater(b[PROCESSING_MS], 0)
        p0 = PICKS - 200
        self.assertEqual(words[p0 + 0], 0)                    # object id
        self.assertEqual(words[p0 + 1], 1)                    # feasible
        self.assertEqual(i32(words, p0 + 2), 500000)          # X um
        self.assertEqual(i32(words, p0 + 4), -250000)         # Y um
        self.assertEqual(i32(words, p0 + 6), 12346)           # Z um (12.3456 mm rounded)
        self.assertEqual(i32(words, p0 + 8), 90000)           # A mdeg
        self.assertEqual(i32(words, p0 + 10), 0)              # B
        self.assertEqual(abs(i32(words, p0 + 12)), 180000)    # C
        self.assertEqual(words[p0 + 14], 2)                   # level II of paper_two_cup.yaml
        self.assertEqual(words[p0 + 15], 800)                 # setpoint mbar
        self.assertEqual(i32(words, p0 + 16), 5200)           # F_v,min mN
        self.assertEqual(words[p0 + 18], 544)                 # mass g
        self.assertEqual(words[p0 + 19], 0)                   # reason ok
        p1 = p0 + 20
        self.assertEqual(words[p1 + 1], 1 | 2 | 8)            # feasible, merged suspected, few points
        p2 = p1 + 20
        self.assertEqual(words[p2 + 1] & 1, 0)                # infeasible
        self.assertEqual(words[p2 + 14], 0)                   # no vacuum level
        self.assertEqual(words[p2 + 19], 3)                   # REJECT_FORCE
        self.assertEqual(words[p2 + 20:GUARD - 200], [0] * (GUARD - 200 - p2 - 20), "unused records are zero")
        plc.untrigger()
        plc.wait("TRIGGER_ACK falls with TRIGGER", lambda s: not s & TRIGGER_ACK)
        plc.ack()
        s = plc.trigger(4712)
        self.assertFalse(s & ACQUIRED, "ACQUIRED is cleared by the next trigger")
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        b = plc.result_block()
        self.assertEqual((b[RESULT_ID], b[GUARD], b[RESULT_REQUEST_ID]), (2, 2, 4712))

    def test_result_stays_unchanged_until_ack_while_new_results_queue(self):
        plc = self.start()
        plc.job(1)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        first = plc.result_block()
        plc.job(2)
        plc.job(3)
        self.assertEqual(plc.read(RESULTS_QUEUED)[0], 2)
        self.assertEqual(plc.result_block(), first, "the presented block changed before the ack")
        self.assertTrue(plc.status() & RESULT_VALID)
        plc.set_control(RESULT_ACK, True)
        plc.wait("RESULT_VALID=0", lambda s: not s & RESULT_VALID)
        self.assertEqual(plc.result_block(), first, "the next result is presented only when RESULT_ACK falls")
        plc.set_control(RESULT_ACK, False)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        b = plc.result_block()
        self.assertEqual((b[RESULT_ID], b[GUARD], b[RESULT_REQUEST_ID]), (2, 2, 2))
        self.assertEqual(plc.read(RESULTS_QUEUED)[0], 1)
        plc.ack()
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        self.assertEqual(plc.result_block()[RESULT_REQUEST_ID], 3)

    def test_queue_overflow_counts_results_lost(self):
        plc = self.start("plc.result_queue_depth=2")
        for rid in range(1, 6):
            plc.job(rid)
        s = plc.status()
        self.assertTrue(s & QUEUE_OVERFLOW)
        self.assertTrue(s & READY, "an overflow is not an error")
        regs = plc.read(RESULTS_QUEUED, 3)
        self.assertEqual(regs[0], 2)
        self.assertEqual(u32(regs, 1), 2, "RESULTS_LOST")
        self.assertEqual(plc.result_block()[RESULT_REQUEST_ID], 1, "the oldest result stays presented")
        plc.ack()
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        self.assertEqual(plc.result_block()[RESULT_REQUEST_ID], 2)
        plc.ack()
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        self.assertEqual(plc.result_block()[RESULT_REQUEST_ID], 3, "4 and 5 were dropped")

    def test_reset_clears_error_queue_and_presented_result(self):
        plc = self.start("plc.result_queue_depth=1", "controller.plan_delay_s=0.5")
        plc.job(1)
        plc.job(2)
        plc.job(3)                        # dropped: queue full
        plc.trigger(4)                    # a job running ...
        plc.wait("BUSY", lambda s: s & BUSY)
        plc.untrigger()
        plc.trigger(5)                    # ... and a trigger while busy: error 10
        plc.untrigger()
        s = plc.status()
        self.assertTrue(s & ERROR and s & QUEUE_OVERFLOW and s & RESULT_VALID, "0x%02x" % s)
        self.assertEqual(s16(plc.read(ERROR_CODE)[0]), 10)
        plc.set_control(RESET, True)
        s = plc.wait("reset", lambda s: not s & (ERROR | QUEUE_OVERFLOW | RESULT_VALID | BUSY))
        self.assertTrue(s & READY)
        regs = plc.read(ERROR_CODE, 4)
        self.assertEqual(regs[0], 0)
        self.assertEqual(regs[1], 0, "queue cleared")
        self.assertEqual(u32(regs, 2), 1, "RESULTS_LOST keeps counting")
        b = plc.result_block()
        self.assertEqual(b[RESULT_ID], 1, "RESULT_ID keeps the last presented id")
        self.assertEqual(b[GUARD], 1)
        self.assertEqual([b[a] for a in range(201, 410)], [0] * 209, "presented result cleared")
        plc.set_control(RESET, False)
        time.sleep(0.8)                   # the aborted job's plan time passes: it must not answer
        self.assertFalse(plc.status() & RESULT_VALID, "an aborted job gave a result")
        plc.job(6)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        b = plc.result_block()
        self.assertEqual((b[RESULT_ID], b[RESULT_REQUEST_ID]), (3, 6), "ids count on: 2 went with the queue")

    def test_trigger_while_busy_latches_error_10(self):
        plc = self.start("controller.plan_delay_s=1.0")
        plc.trigger(1)
        plc.untrigger()
        self.assertTrue(plc.status() & BUSY)
        s = plc.trigger(2)
        self.assertFalse(s & TRIGGER_ACK, "a rejected trigger gets no TRIGGER_ACK")
        self.assertTrue(s & ERROR)
        self.assertFalse(s & READY, "the error is latched: READY=0")
        self.assertEqual(s16(plc.read(ERROR_CODE)[0]), 10)
        plc.untrigger()
        plc.wait("the first job's result", lambda s: s & RESULT_VALID)
        self.assertEqual(plc.result_block()[RESULT_REQUEST_ID], 1, "no job was started for the rejected trigger")
        self.assertEqual(plc.read(RESULTS_QUEUED)[0], 0)
        s = plc.trigger(3)
        self.assertTrue(s & ERROR and not s & TRIGGER_ACK, "not READY until RESET")
        plc.untrigger()
        plc.set_control(RESET, True)
        plc.set_control(RESET, False)
        plc.wait_ready()
        self.assertEqual(plc.read(ERROR_CODE)[0], 0)

    def test_job_timeout_gives_code_minus_1(self):
        plc = self.start("plc.job_timeout_s=0.5", "controller.silent_request_ids=[666]")
        plc.trigger(666)
        plc.wait("ACQUIRED", lambda s: s & ACQUIRED)
        s = plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        b = plc.result_block()
        self.assertEqual(s16(b[RESULT_CODE]), -1)
        self.assertEqual(b[RESULT_REQUEST_ID], 666)
        self.assertEqual(b[PICK_COUNT], 0)
        self.assertGreaterEqual(b[PROCESSING_MS], 500)
        self.assertTrue(s & READY, "a timeout is a result, not a latched error")

    def test_stale_grasp_command_never_becomes_a_result(self):
        plc = self.start("plc.job_timeout_s=0.8", "controller.stale_request_ids=[77]")
        plc.job(1)                         # a good job leaves its GraspCommand in the history
        plc.ack()
        plc.untrigger()
        plc.trigger(77)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        b = plc.result_block()
        self.assertEqual((b[RESULT_REQUEST_ID], s16(b[RESULT_CODE]), b[PICK_COUNT]), (77, -1, 0))

    def test_frame_older_than_the_trigger_never_becomes_a_result(self):
        plc = self.start("plc.job_timeout_s=0.8", "controller.old_frame_request_ids=[78]")
        plc.trigger(78)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        b = plc.result_block()
        self.assertEqual((b[RESULT_REQUEST_ID], s16(b[RESULT_CODE]), b[PICK_COUNT]), (78, -1, 0))

    def test_late_grasp_command_completes_the_job(self):
        plc = self.start("controller.late_grasp_request_ids=[79]")
        plc.trigger(79)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        b = plc.result_block()
        self.assertEqual((b[RESULT_REQUEST_ID], s16(b[RESULT_CODE]), b[PICK_COUNT]), (79, 0, 3))

    def test_controller_failure_code_is_the_result_code(self):
        plc = self.start("controller.failed_request_ids=[5]")
        plc.trigger(5)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        b = plc.result_block()
        self.assertEqual((b[RESULT_REQUEST_ID], s16(b[RESULT_CODE])), (5, -2))

    def test_controller_rejection_latches_error_10(self):
        plc = self.start("controller.reject_request_ids=[9]")
        plc.trigger(9)
        s = plc.wait("ERROR", lambda s: s & ERROR)
        self.assertFalse(s & BUSY)
        self.assertFalse(s & RESULT_VALID)
        self.assertEqual(s16(plc.read(ERROR_CODE)[0]), 10)

    def test_plc_heartbeat_loss_and_recovery(self):
        self.cell = Cell(["plc.plc_heartbeat_timeout_s=0.5"])
        self.addCleanup(self.stop_cell)
        plc = self.plc = Plc()
        self.addCleanup(plc.close)
        deadline = time.time() + WAIT_S
        beat = 1
        while not plc.status() & READY:   # READY needs a live PLC heartbeat
            beat += 1
            plc.write(PLC_HEARTBEAT, [beat])
            self.assertLess(time.time(), deadline, "never READY")
            time.sleep(0.05)
        for i in range(5):
            plc.write(PLC_HEARTBEAT, [beat + i + 1])
            time.sleep(0.1)
        self.assertFalse(plc.status() & HB_LOST)
        s = plc.wait("PLC_HEARTBEAT_LOST", lambda s: s & HB_LOST)
        self.assertFalse(s & READY)
        self.assertEqual(s16(plc.read(ERROR_CODE)[0]), 11)
        s = plc.trigger(1)
        self.assertFalse(s & TRIGGER_ACK, "no job while the PLC heartbeat is lost")
        plc.untrigger()
        plc.write(PLC_HEARTBEAT, [100])
        s = plc.status()
        self.assertFalse(s & HB_LOST, "clears by itself when the heartbeat changes")
        self.assertEqual(s16(plc.read(ERROR_CODE)[0]), 10, "the rejected trigger stays latched")
        plc.set_control(RESET, True)
        plc.set_control(RESET, False)
        plc.write(PLC_HEARTBEAT, [101])
        plc.wait_ready()
        self.assertEqual(plc.read(ERROR_CODE)[0], 0)

    def test_bridge_heartbeat_counts(self):
        plc = self.start()
        a = plc.read(HEARTBEAT)[0]
        time.sleep(1.2)
        self.assertNotEqual(plc.read(HEARTBEAT)[0], a)

    # --- word order, mbpoll ----------------------------------------------------------
    def word_order_case(self, order, mbpoll_flags):
        plc = self.start("plc.word_order=%s" % order)
        regs = plc.read(120, 4)
        if order == "big":
            self.assertEqual(regs, [0x000F, 0x4240, 0x3F80, 0x0000])
        else:
            self.assertEqual(regs, [0x4240, 0x000F, 0x0000, 0x3F80])
        rc, out = mbpoll("-r", "120", "-t", "4:int", *mbpoll_flags, HOST)
        self.assertEqual(rc, 0, out)
        self.assertEqual(mbpoll_values(out), ["1000000"], out)
        rc, out = mbpoll("-r", "122", "-t", "4:float", *mbpoll_flags, HOST)
        self.assertEqual(rc, 0, out)
        self.assertEqual(float(mbpoll_values(out)[0]), 1.0, out)

    def test_big_word_order_test_registers_with_mbpoll(self):
        self.word_order_case("big", ["-B"])

    def test_little_word_order_test_registers_with_mbpoll(self):
        self.word_order_case("little", [])   # mbpoll's default is the low word first

    def test_mbpoll_drives_a_handshake(self):
        self.start()
        rc, out = mbpoll("-r", "1", HOST, "4242")
        self.assertEqual(rc, 0, out)
        rc, out = mbpoll("-r", "0", HOST, "1")
        self.assertEqual(rc, 0, out)
        deadline = time.time() + WAIT_S
        while True:
            rc, out = mbpoll("-r", "100", HOST)
            self.assertEqual(rc, 0, out)
            if int(mbpoll_values(out)[0]) & RESULT_VALID:
                break
            self.assertLess(time.time(), deadline, out)
            time.sleep(0.02)
        rc, out = mbpoll("-r", "200", "-c", "5", HOST)
        self.assertEqual(rc, 0, out)
        self.assertEqual(mbpoll_values(out), ["1", "4242", "0", "3", "3"], out)
        rc, out = mbpoll("-r", "410", HOST)
        self.assertEqual(mbpoll_values(out), ["1"], out)
        self.assertEqual(mbpoll("-r", "0", HOST, "2")[0], 0)   # TRIGGER falls, RESULT_ACK rises
        rc, out = mbpoll("-r", "100", HOST)
        self.assertEqual(int(mbpoll_values(out)[0]) & (RESULT_VALID | TRIGGER_ACK), 0, out)

    # --- several clients ---------------------------------------------------------------
    def test_two_clients_at_once(self):
        plc = self.start()
        other = Plc()
        self.addCleanup(other.close)
        plc.trigger(31)
        other.wait("RESULT_VALID seen by the other client", lambda s: s & RESULT_VALID)
        self.assertEqual(other.result_block()[RESULT_REQUEST_ID], 31)
        other.control = plc.control
        other.set_control(RESULT_ACK, True)
        plc.wait("RESULT_VALID=0", lambda s: not s & RESULT_VALID)

    def test_client_killed_mid_cycle_does_not_stop_the_cycle(self):
        plc = self.start("controller.plan_delay_s=0.5")
        script = ("from pymodbus.client import ModbusTcpClient\nimport time\n"
                  "c = ModbusTcpClient(%r, port=%d, timeout=2); c.connect()\n"
                  "c.write_registers(0, [1, 555], slave=1)\nprint('triggered', flush=True)\n"
                  "while True:\n  c.read_holding_registers(100, 1, slave=1)\n") % (HOST, PORT)
        child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
        self.assertEqual(child.stdout.readline().strip(), "triggered")
        plc.wait("TRIGGER_ACK", lambda s: s & TRIGGER_ACK)
        child.kill()                        # mid-cycle: the job runs, nobody acknowledges
        child.wait()
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        self.assertEqual(plc.result_block()[RESULT_REQUEST_ID], 555)
        plc.control = TRIGGER               # what the dead client left in CONTROL
        plc.untrigger()
        plc.ack()
        plc.job(556)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        self.assertEqual(plc.result_block()[RESULT_REQUEST_ID], 556)

    # --- the protocol ------------------------------------------------------------------
    def test_malformed_requests_get_the_proper_exceptions(self):
        self.start()
        sock = socket.create_connection((HOST, PORT), timeout=3)
        self.addCleanup(sock.close)
        cases = [
            (b"\x07", 0x87, 1),                                      # unknown function code
            (b"\x01\x00\x00\x00\x01", 0x81, 1),                      # coils: not served
            (b"\x83\x00\x00\x00\x01", 0x83, 1),                      # an exception code as a request
            (struct.pack(">BHH", 3, 600, 1), 0x83, 2),               # address out of range
            (struct.pack(">BHH", 3, 499, 2), 0x83, 2),               # runs past 499
            (struct.pack(">BHH", 4, 500, 1), 0x84, 2),
            (struct.pack(">BHH", 3, 0, 0), 0x83, 3),                 # count 0
            (struct.pack(">BHH", 3, 0, 126), 0x83, 3),               # count > 125
            (struct.pack(">BHH", 6, 600, 1), 0x86, 2),
            (struct.pack(">BHHB", 16, 0, 124, 248) + b"\0" * 248, 0x90, 3),  # write > 123
            (struct.pack(">BHHB", 16, 0, 2, 3) + b"\0" * 3, 0x90, 3),        # byte count mismatch
            (struct.pack(">BHH", 6, 150, 1), 0x86, 2),               # the bridge's registers are read-only
        ]
        for i, (pdu, fn, ex) in enumerate(cases):
            sock.sendall(mbap(100 + i, pdu))
            tid, unit, body = recv_frame(sock)
            self.assertEqual((tid, body[0], body[1]), (100 + i, fn, ex), "case %d: %s" % (i, pdu.hex()))
        sock.sendall(mbap(200, struct.pack(">BHH", 4, 0, 125), unit=7))  # the largest read, any unit id
        tid, unit, body = recv_frame(sock)
        self.assertEqual((tid, unit, body[0], body[1]), (200, 7, 4, 250))
        two = mbap(201, struct.pack(">BHH", 3, 100, 1)) + mbap(202, struct.pack(">BHH", 3, 120, 2))
        sock.sendall(two)                                                 # pipelined in one segment
        self.assertEqual(recv_frame(sock)[0], 201)
        tid, unit, body = recv_frame(sock)
        self.assertEqual((tid, body[2:6]), (202, b"\x00\x0f\x42\x40"))
        r = self.plc.c.read_holding_registers(600, 1, slave=1)
        self.assertTrue(r.isError())
        self.assertEqual(r.exception_code, 2)

    def test_half_frame_and_garbage_do_not_block_other_clients(self):
        plc = self.start("plc.request_timeout_s=1.5")
        truncated = socket.create_connection((HOST, PORT), timeout=5)
        half = socket.create_connection((HOST, PORT), timeout=5)
        garbage = socket.create_connection((HOST, PORT), timeout=5)
        for s in (truncated, half, garbage):
            self.addCleanup(s.close)
        truncated.sendall(b"\x00\x01\x00")                               # truncated MBAP header
        half.sendall(mbap(1, struct.pack(">BHH", 3, 100, 1))[:9])        # MBAP + half the PDU
        garbage.sendall(b"GET / HTTP/1.0\r\n\r\n")                        # not Modbus
        worst = 0.0
        for _ in range(30):
            t0 = time.monotonic()
            plc.status()
            worst = max(worst, time.monotonic() - t0)
        print("worst answer while three clients misbehave: %.1f ms" % (worst * 1e3))
        self.assertEqual(garbage.recv(100), b"", "a non-Modbus stream is closed")
        self.assertEqual(truncated.recv(100), b"", "a truncated header is closed after request_timeout_s")
        self.assertEqual(half.recv(100), b"", "a half frame is closed after request_timeout_s")
        plc.job(12)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        self.assertIn("not a Modbus TCP stream", self.cell.text())

    def test_input_registers_mirror_holding_registers(self):
        plc = self.start()
        plc.job(3)
        plc.wait("RESULT_VALID", lambda s: s & RESULT_VALID)
        for address, count in ((0, 125), (100, 125), (200, 125), (325, 125), (450, 50)):
            self.assertEqual(plc.read(address, count, input_registers=True), plc.read(address, count),
                             "at %d" % address)

    def test_gripper_registers(self):
        plc = self.start()
        self.assertEqual(plc.read(110, 5), [2, 4, 781, 792, 7])

    def test_writes_to_bridge_registers_are_refused(self):
        plc = self.start()
        for address, values in ((100, [1]), (98, [0, 0, 0]), (200, [5])):
            r = plc.c.write_registers(address, values, slave=1)
            self.assertTrue(r.isError(), address)
            self.assertEqual(r.exception_code, 2)
        self.assertEqual(plc.read(200)[0], 0)


if __name__ == "__main__":
    unittest.main(verbosity=2)
