"""`ats fit` end to end: `ats demo` writes one run of four simulated devices on the virtual
rig into a fresh database; `ats fit --run 1 --json` fits and stores every device. The JSON
has the documented structure (docs/fit-json.md), each device is compensated to below the
demo plan's residual limit, and bad requests exit 1 (or 2) with one line naming the problem."""
import json
import os
import sqlite3
import subprocess
import tempfile
import unittest

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
ATS = os.path.join(BIN, "ats")

# fixtures/plans/demo.toml [acceptance] max_residual_ug: the compensation residual a device must meet.
MAX_RESIDUAL_UG = 20.0
DEMO_DEVICES = 4  # fixtures/plans/demo.toml has four [[devices]]


def run(args, timeout=300):
    return subprocess.run([ATS] + args, capture_output=True, text=True, timeout=timeout)


class FitCliTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.db = os.path.join(cls.tmp.name, "ats.db")
        demo = run(["demo", "--db", cls.db])
        if demo.returncode != 0:
            raise RuntimeError("ats demo failed (%d): %s" % (demo.returncode, demo.stderr[-2000:]))
        cls.fit = run(["fit", "--run", "1", "--json", "--db", cls.db])

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_device_of_the_run_gets_a_stored_fit_in_the_documented_structure(self):
        self.assertEqual(self.fit.returncode, 0, self.fit.stderr)
        fits = json.loads(self.fit.stdout)
        self.assertIsInstance(fits, list)
        self.assertEqual(len(fits), DEMO_DEVICES)
        for f in fits:
            for key in ("fit_id", "device_serial", "device_id", "t_ref_c", "bias", "scale_factor", "tau_s",
                        "hysteresis", "order", "residual", "undetermined", "runs", "per_run", "fit_model"):
                self.assertIn(key, f, f.get("device_serial"))
            self.assertTrue(f["scale_factor"]["determined"], f["device_serial"])
            self.assertEqual(f["order"]["method"], "bic")
            self.assertLessEqual(f["order"]["bias_order"], 5)
            self.assertEqual(f["bias"][0]["name"], "b0")
            self.assertIsNotNone(f["bias"][0]["sigma"])
            self.assertEqual([r["run_id"] for r in f["runs"]], [1])
        with sqlite3.connect(self.db) as con:
            for f in fits:  # one fits row per device, linked to the run it came from
                row = con.execute("SELECT device_id, model FROM fits WHERE id = ?", (f["fit_id"],)).fetchone()
                self.assertEqual(row, (f["device_id"], f["fit_model"]))
                runs = con.execute("SELECT run_id FROM fit_runs WHERE fit_id = ?", (f["fit_id"],)).fetchall()
                self.assertEqual(runs, [(1,)])
            names = {r[0] for r in con.execute("SELECT name FROM run_parameters WHERE run_id = 1")}
            for name in ("bias_tref_g", "sf_tref", "residual_rms_ug", "bias_b1_g_per_c", "sf_s1_per_c"):
                self.assertIn(name, names)

    def test_every_device_is_compensated_below_the_plan_residual_limit(self):
        self.assertEqual(self.fit.returncode, 0, self.fit.stderr)
        for f in json.loads(self.fit.stdout):
            self.assertLess(f["residual"]["rms_ug"], MAX_RESIDUAL_UG, f["device_serial"])

    def test_the_table_names_orders_and_residuals(self):
        table = run(["fit", "--run", "1", "--db", self.db])
        self.assertEqual(table.returncode, 0, table.stderr)
        self.assertIn("orders", table.stdout)
        self.assertIn("residual", table.stdout)
        self.assertIn("K1_ref", table.stdout)

    def test_an_unknown_run_is_refused_naming_it(self):
        bad = run(["fit", "--run", "99", "--db", self.db])
        self.assertEqual(bad.returncode, 1)
        self.assertIn("run 99 not found in ", bad.stderr)

    def test_an_unknown_device_is_refused_naming_it(self):
        bad = run(["fit", "--device", "NO-SUCH-SN", "--db", self.db])
        self.assertEqual(bad.returncode, 1)
        self.assertIn("NO-SUCH-SN", bad.stderr)

    def test_cross_validation_of_one_run_is_refused(self):
        bad = run(["fit", "--run", "1", "--order-select", "cv", "--db", self.db])
        self.assertEqual(bad.returncode, 1)
        self.assertIn("at least 3 runs", bad.stderr)

    def test_run_and_device_together_is_a_usage_error(self):
        bad = run(["fit", "--run", "1", "--device", "X", "--db", self.db])
        self.assertEqual(bad.returncode, 2)


if __name__ == "__main__":
    unittest.main()
