"""`ats run` against a chamber controller ATS did not write: the Watlow-F4T-like
peer on pymodbus (f4t_peer.py, its own Modbus stack and word order), with ATS's
own watlow-f4t map. A controller set to the other word order is refused at
connect with a message naming the word order and nothing written to it (mbpoll,
a third Modbus client, confirms what it still holds); a matching controller
gets exactly one write before the run needs the scanner: the test write of the
setpoint it already holds. The runs under way (panel Off, stops, rate limits)
are in tests/chamber_foreign_peer_test.cpp."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.environ.get("ATS_BIN_DIR", os.path.join(HERE, "..", "..", "build", "bin"))
SRC = os.environ.get("ATS_SOURCE_DIR", os.path.join(HERE, "..", ".."))
ATS = os.path.join(BIN, "ats")
PLAN = os.path.join(SRC, "fixtures", "plans", "e2e-short.toml")
READY_TIMEOUT_S = 20  # the peer imports pymodbus and asyncio: about a second, longer on a loaded machine


class Peer:
    def __init__(self, tmp, word_order, setpoint_c=20.0):
        self.log = os.path.join(tmp, "writes-%s.jsonl" % word_order)
        self.proc = subprocess.Popen(
            ["/usr/bin/python3", os.path.join(HERE, "f4t_peer.py"), "--word-order", word_order,
             "--setpoint", str(setpoint_c), "--log", self.log],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        self.port = json.loads(line)["port"]

    def writes(self):
        if not os.path.exists(self.log):
            return []
        with open(self.log) as f:
            return [json.loads(l) for l in f if l.strip()]

    def stop(self):
        self.proc.terminate()
        self.proc.wait(timeout=10)


class ForeignChamberAtConnect(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        with open(PLAN) as f:
            text = f.read().replace("/tmp/ats-rig-e2e", self.tmp.name)  # no scanner there: the run stops at it
        self.plan = os.path.join(self.tmp.name, "plan.toml")
        with open(self.plan, "w") as f:
            f.write(text)
        self.peers = []

    def tearDown(self):
        for p in self.peers:
            p.stop()
        self.tmp.cleanup()

    def run_ats(self, peer):
        return subprocess.run([ATS, "run", self.plan, "--db", os.path.join(self.tmp.name, "ats.db"),
                               "--chamber", "tcp://127.0.0.1:%d" % peer.port, "--clock", "real"],
                              capture_output=True, text=True, timeout=120)

    def test_a_controller_set_to_high_low_is_refused_naming_the_word_order_and_nothing_is_written(self):
        peer = Peer(self.tmp.name, "high-low", setpoint_c=25.0)
        self.peers.append(peer)
        r = self.run_ats(peer)
        self.assertEqual(r.returncode, 3, r.stdout + r.stderr)
        self.assertIn("word order", r.stderr)
        self.assertIn('word_order "big"', r.stderr)  # what to set in the map (or on the controller)
        self.assertEqual(peer.writes(), [], "the refused controller received a write")
        if shutil.which("mbpoll"):  # an independent client: the setpoint is still +25 °C in ABCD
            m = subprocess.run(["mbpoll", "-m", "tcp", "-p", str(peer.port), "-a", "1", "-0", "-1", "-t", "4:float",
                                "-B", "-r", "2782", "-c", "1", "127.0.0.1"], capture_output=True, text=True, timeout=30)
            self.assertIn("[2782]: \t25", m.stdout, m.stdout + m.stderr)

    def test_a_matching_controller_gets_only_the_test_write_of_the_setpoint_it_holds(self):
        peer = Peer(self.tmp.name, "low-high", setpoint_c=23.5)
        self.peers.append(peer)
        r = self.run_ats(peer)
        self.assertEqual(r.returncode, 3, r.stdout + r.stderr)  # no scanner at the plan's device path
        self.assertNotIn("word order", r.stderr)
        self.assertIn("scanner", (r.stdout + r.stderr).lower())
        w = peer.writes()
        self.assertEqual(len(w), 1, w)
        self.assertEqual(w[0]["register"], "setpoint")
        self.assertAlmostEqual(w[0]["value"], 23.5, places=5)


if __name__ == "__main__":
    unittest.main()
