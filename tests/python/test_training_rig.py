"""Thermal training on the virtual rig, end to end: `ats demo --plan training-short.toml
--run-only` runs up to 10 short thermal cycles of four simulated units through Modbus and
SCPI. The rig's units settle with the cycles their own case temperature went through
(station/include/ats/station/sim/sim_thermal_cycles.hpp), so the station's training rule sees
the per-cycle bias scatter shrink and stops the run early, every unit ready, with the
decisions and their numbers stored as 'training' events.

The rig draws each run's scatter from the run's GUID unless told a seed; `--rig-seed 0` gives the
devices' own seeds alone, the draws training-short.toml's limits were chosen for (its header), so
the cycle the rule stops at is the same on every run of this test."""
import json
import os
import sqlite3
import statistics
import subprocess
import tempfile
import unittest

from chromium_page import chart_info, chart_problems, page_status, problems

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
SRC = os.environ.get("ATS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
ATS = os.path.join(BIN, "ats")
PLAN = os.path.join(SRC, "fixtures", "plans", "training-short.toml")
MAX_CYCLES = 10  # training-short.toml [training] max_cycles and profile repeat_count
LAST_N = 3       # training-short.toml [training] last_n


class TrainingOnTheRig(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.db = os.path.join(cls.tmp.name, "ats.db")
        cls.demo = subprocess.run([ATS, "demo", "--plan", PLAN, "--run-only", "--rig-seed", "0", "--db", cls.db],
                                  capture_output=True, text=True, timeout=400)
        con = sqlite3.connect(cls.db)
        cls.events = [json.loads(d) for (d,) in con.execute(
            "SELECT detail_json FROM events WHERE kind = 'training' AND detail_json IS NOT NULL ORDER BY id")]
        con.close()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def per_device(self):
        by_serial = {}
        for e in self.events:
            if "serial" in e and e.get("estimate_ok"):
                by_serial.setdefault(e["serial"], []).append(e)
        return by_serial

    def test_the_run_completes_and_every_unit_is_ready(self):
        self.assertEqual(self.demo.returncode, 0, self.demo.stdout[-3000:] + self.demo.stderr[-2000:])
        self.assertIn("every unit settled", self.demo.stdout)
        self.assertEqual(self.demo.stdout.count("training pass (ready"), 4, self.demo.stdout[-3000:])

    def test_training_stops_before_the_maximum_number_of_cycles(self):
        cycles = max(e["cycle"] for e in self.events if "cycle" in e)
        self.assertGreaterEqual(cycles, LAST_N)
        self.assertLess(cycles, MAX_CYCLES, "the units settled, so the run must stop early")

    def test_the_units_bias_scatter_shrinks_with_the_cycles(self):
        # Training scatter shrinks with cycles (fixtures/rig/devices.toml run_to_run): the
        # spread of the first LAST_N cycles' bias is larger than that of the last LAST_N
        # cycles, summed over the units (a single unit may be lucky).
        first, last = 0.0, 0.0
        devices = self.per_device()
        self.assertEqual(len(devices), 4)
        for serial, events in devices.items():
            bias_ug = [e["bias_tref_ug"] for e in sorted(events, key=lambda e: e["cycle"])]
            self.assertGreaterEqual(len(bias_ug), 2 * LAST_N - 1, serial)
            first += statistics.stdev(bias_ug[:LAST_N])
            last += statistics.stdev(bias_ug[-LAST_N:])
        self.assertGreater(first, last)

    def test_each_decision_is_stored_with_its_numbers_and_limits(self):
        evaluated = [e for e in self.events if e.get("evaluated")]
        self.assertTrue(evaluated)
        for e in evaluated:
            for key in ("bias_spread_ug", "sf_spread_ppm", "bias_limit_ug", "sf_limit_ppm", "settled", "cycle"):
                self.assertIn(key, e)
            if e["settled"] and e.get("settled_at_cycle") == e["cycle"]:
                self.assertLessEqual(e["bias_spread_ug"], e["bias_limit_ug"])
                self.assertLessEqual(e["sf_spread_ppm"], e["sf_limit_ppm"])

    def test_the_run_report_draws_the_training_charts_with_the_settling_band(self):
        # The run report of the training run: bias and scale factor at T_ref per cycle with the
        # settling band, checked in headless Chromium by the page's own status (test_report_chromium.py).
        out = os.path.join(self.tmp.name, "training.html")
        r = subprocess.run([ATS, "report", "--run", "1", "--db", self.db, "-o", out], capture_output=True, text=True,
                           timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        status, console, _ = page_status(out, self.tmp.name)
        self.assertEqual(problems(status, console), [])
        self.assertEqual(chart_problems(status), [])
        info = chart_info(status)
        for cid in ("training-bias", "training-sf"):
            self.assertIn(cid, info)
            self.assertGreaterEqual(info[cid]["points"], 4 * LAST_N, info[cid])  # four units, ≥ last_n cycles each
            self.assertEqual(info[cid]["bands"], 1, info[cid])  # the settling band
        self.assertEqual(info["training-bias"]["markers"], 4)  # every unit's "ready" cycle


if __name__ == "__main__":
    unittest.main()
