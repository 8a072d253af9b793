"""Two demos scatter: the virtual rig draws a new run-to-run state for every station run,
seeded from the run's GUID (docs/instruments.md), so two `ats demo --run-only` into one
database give each device two different stored bias values and `ats trend` shows a spread.
Before, both runs were bit-identical (same seeds) and the trend was flat with sigma = 0."""
import json
import os
import subprocess
import tempfile
import unittest

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
ATS = os.path.join(BIN, "ats")
DEMO_DEVICES = ("QA-0001", "QA-0002", "QA-0003", "QA-0004")  # fixtures/plans/demo.toml [[devices]]


def run(args, timeout=300):
    return subprocess.run([ATS] + args, capture_output=True, text=True, timeout=timeout)


class DemoTrendTest(unittest.TestCase):
    def test_two_demos_give_every_device_two_different_runs_and_the_trend_a_spread(self):
        with tempfile.TemporaryDirectory() as tmp:
            db = os.path.join(tmp, "ats.db")
            # GIVEN two demo runs (the demo plan has [acceptance]: each run fits its devices)
            for _ in range(2):
                demo = run(["demo", "--run-only", "--db", db])
                self.assertEqual(demo.returncode, 0, demo.stdout[-2000:] + demo.stderr[-2000:])
            spread_beyond_fit_sigma = 0
            for serial in DEMO_DEVICES:
                # WHEN the trend of the device's bias at T_ref is asked for
                r = run(["trend", "--device", serial, "--param", "bias_tref_g", "--json", "--db", db])
                self.assertEqual(r.returncode, 0, r.stderr)
                d = json.loads(r.stdout)
                # THEN it has both runs, with different values and a non-zero standard deviation
                points = d["points"]
                self.assertEqual(len(points), 2, serial)
                v1, v2 = points[0]["value"], points[1]["value"]
                self.assertNotEqual(v1, v2, serial + ": the two runs are identical")
                self.assertGreater(d["summary"]["stddev"], 0.0, serial)
                fit_sigma = (points[0]["sigma"] ** 2 + points[1]["sigma"] ** 2) ** 0.5
                if abs(v1 - v2) > fit_sigma:
                    spread_beyond_fit_sigma += 1
            # and the runs differ by more than the fits' own uncertainty: it is the device's
            # run-to-run scatter, not only new reading noise. The demo devices' run-to-run sigma
            # is well above the fit's sigma of the bias, so a difference within one combined
            # fit sigma has a small chance per device; all four at once essentially none.
            self.assertGreaterEqual(spread_beyond_fit_sigma, 1)


if __name__ == "__main__":
    unittest.main()
