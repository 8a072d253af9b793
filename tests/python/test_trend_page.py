"""`ats trend` end to end on a store made by `ats trend-gen` (known model, injected bias steps):
the trend page (`--html`) opened in Debian's headless Chromium from file:// must draw its I and
MR charts with no JS error (the page's own #ats-status element, as in test_report_chromium.py),
and a deliberately broken copy must fail the same check; the numbers `ats trend --json` prints
must equal the plain-SQL views of schema v3 (sqlite3 module, no ATS code); every injected step
is flagged at its run; unknown names and bad spec files exit 1 with one clear line."""
import csv
import io
import json
import os
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

from chromium_page import page_status, problems

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
ATS = os.path.join(BIN, "ats")
# The store: small enough to generate in well under a second, 4 units with a step.
DEVICES, RUNS, LOTS, STATIONS = 40, 40, 4, 3
# JSON carries doubles with 17 significant digits; SQLite's avg/sum differ from
# the C++ loops by summation order only: relative 1e-11 is ample.
REL_TOL = 1e-11
# Rule 2 (nine in a row) completes at most 8 runs after a step (docs/spc.md).
MAX_DELAY_RUNS = 8


def run_ats(args):
    return subprocess.run([ATS] + args, capture_output=True, text=True, timeout=300)


def close(a, b):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= REL_TOL * max(abs(a), abs(b), 1e-300)


class TrendStore(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ats-trend-")
        cls.db = os.path.join(cls.tmp, "trend.db")
        gen = run_ats(["trend-gen", "--db", cls.db, "--devices", str(DEVICES), "--runs", str(RUNS),
                       "--lots", str(LOTS), "--stations", str(STATIONS), "--step-run-min", "22",
                       "--step-run-max", "30", "--json"])
        if gen.returncode != 0:
            raise RuntimeError("ats trend-gen failed (%d): %s" % (gen.returncode, gen.stderr))
        cls.gen = json.loads(gen.stdout)
        cls.sql = sqlite3.connect(cls.db)

    @classmethod
    def tearDownClass(cls):
        cls.sql.close()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def trend_json(self, args):
        r = run_ats(["trend", "--db", self.db, "--json"] + args)
        self.assertEqual(r.returncode, 0, r.stderr)
        return json.loads(r.stdout)


class TrendPageInChromiumTest(TrendStore):
    def test_the_trend_page_draws_the_i_and_mr_charts_without_errors(self):
        out = os.path.join(self.tmp, "trend.html")
        serial = self.gen["steps"][0]["serial"]
        r = run_ats(["trend", "--db", self.db, "--device", serial, "--param", "bias_tref_g", "--html", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        status, console, dom = page_status(out, self.tmp)
        self.assertEqual(problems(status, console, 2), [])
        self.assertIn("Runs flagged by Nelson rules", dom)

    def test_the_comparison_page_shows_the_groups_and_the_verdict(self):
        out = os.path.join(self.tmp, "compare.html")
        r = run_ats(["trend", "--db", self.db, "--param", "residual_rms_ug", "--compare", "station", "--html", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        status, console, dom = page_status(out, self.tmp)
        self.assertEqual(problems(status, console, 0), [])
        self.assertIn("Comparison by station", dom)
        self.assertIn("TST-3", dom)

    def test_a_broken_trend_page_is_caught_by_the_same_check(self):
        out = os.path.join(self.tmp, "trend-ok.html")
        r = run_ats(["trend", "--db", self.db, "--device", "TG-0001", "--param", "tau_s", "--html", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("new uPlot(", text)
        broken = os.path.join(self.tmp, "trend-broken.html")
        with open(broken, "w", encoding="utf-8") as f:
            f.write(text.replace("new uPlot(", "new uPlotMisspelt("))
        status, console, _ = page_status(broken, self.tmp)
        found = problems(status, console, 2)
        self.assertTrue(any("charts rendered" in p for p in found), found)


class TrendNumbersEqualPlainSqlTest(TrendStore):
    def test_device_chart_with_all_runs_as_baseline_equals_the_imr_view(self):
        d = self.trend_json(["--device", "TG-0007", "--param", "bias_tref_g", "--baseline", str(RUNS)])
        row = self.sql.execute("SELECT run_count, centre, stddev, mr_bar, ucl, lcl, mr_ucl, sigma_within "
                               "FROM v_device_parameter_imr WHERE serial = 'TG-0007' AND "
                               "parameter = 'bias_tref_g'").fetchone()
        l, s = d["limits"], d["summary"]
        self.assertEqual(d["runs"], row[0])
        for ats_value, sql_value, name in ((l["centre"], row[1], "centre"), (s["stddev"], row[2], "stddev"),
                                           (l["mr_bar"], row[3], "mr_bar"), (l["ucl"], row[4], "ucl"),
                                           (l["lcl"], row[5], "lcl"), (l["mr_ucl"], row[6], "mr_ucl"),
                                           (l["sigma_within"], row[7], "sigma_within")):
            self.assertTrue(close(ats_value, sql_value), "%s: ats %r sql %r" % (name, ats_value, sql_value))

    def test_moving_ranges_equal_the_moving_range_view(self):
        d = self.trend_json(["--device", "TG-0012", "--param", "sf_tref"])
        sql = dict(self.sql.execute("SELECT run_index, moving_range FROM v_parameter_moving_range "
                                    "WHERE serial = 'TG-0012' AND parameter = 'sf_tref'").fetchall())
        self.assertEqual(len(sql), len(d["points"]))
        for p in d["points"]:
            self.assertTrue(close(p["moving_range"], sql[p["device_run_index"]]), p)

    def test_lot_comparison_groups_equal_the_lot_summary_view(self):
        d = self.trend_json(["--param", "hysteresis_g", "--compare", "lot"])
        sql = {r[0]: r[1:] for r in self.sql.execute(
            "SELECT lot, device_count, value_count, device_mean, device_mean_stddev, repeatability_pooled "
            "FROM v_lot_parameter_summary WHERE parameter = 'hysteresis_g'")}
        self.assertEqual(len(d["groups"]), LOTS)
        for g in d["groups"]:
            n_dev, n_val, mean, sd, pooled = sql[g["group"]]
            self.assertEqual((g["devices"], g["values"]), (n_dev, n_val))
            for a, b in ((g["device_mean"], mean), (g["device_mean_stddev"], sd),
                         (g["repeatability_pooled"], pooled)):
                self.assertTrue(close(a, b), "%s: %r vs %r" % (g["group"], a, b))
        self.assertIn(d["test"]["method"], ("welch_anova",))
        self.assertTrue(0.0 <= d["test"]["p_value"] <= 1.0)

    def test_stations_with_different_residual_rms_are_found_to_differ(self):
        # trend-gen: residual RMS = 5 + 0.5·station µg, so stations truly differ
        r = run_ats(["trend", "--db", self.db, "--param", "residual_rms_ug", "--compare", "station"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("stations differ: p = ", r.stdout)

    def test_csv_has_one_row_per_run(self):
        r = run_ats(["trend", "--db", self.db, "--lot", "TLOT-02", "--param", "tau_s", "--csv"])
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = list(csv.DictReader(io.StringIO(r.stdout)))
        n = self.sql.execute("SELECT count(*) FROM v_parameter_series WHERE lot = 'TLOT-02' "
                             "AND parameter = 'tau_s'").fetchone()[0]
        self.assertEqual(len(rows), n)
        self.assertEqual(rows[0]["unit"], "s")


class TrendDetectionAndErrorsTest(TrendStore):
    def test_every_injected_step_is_flagged_at_its_run_or_within_the_documented_delay(self):
        self.assertEqual(len(self.gen["steps"]), DEVICES // 10)
        for step in self.gen["steps"]:
            with self.subTest(serial=step["serial"]):
                d = self.trend_json(["--device", step["serial"], "--param", "bias_tref_g"])
                k = step["run_index"]
                hits = [f for f in d["flags"] if f["rule"] in (1, 2) and k <= f["index"] <= k + MAX_DELAY_RUNS]
                self.assertTrue(hits, "no rule 1/2 flag in runs %d..%d: %r" % (k, k + MAX_DELAY_RUNS, d["flags"]))
                self.assertEqual(min(f["index"] for f in hits), k, "6 sigma step flagged late")

    def test_capability_uses_the_model_spec_file(self):
        d = self.trend_json(["--device", "TG-0001", "--param", "bias_tref_g"])
        self.assertTrue(d["spec"]["file"].endswith("QA-3000.toml"))
        self.assertGreater(d["capability"]["cpk"], 0.0)

    def test_an_unknown_parameter_exits_1_and_lists_the_available_ones(self):
        r = run_ats(["trend", "--db", self.db, "--device", "TG-0001", "--param", "bias_g"])
        self.assertEqual(r.returncode, 1)
        self.assertIn("no parameter 'bias_g'", r.stderr)
        self.assertIn("available: bias_b1_g_per_c, bias_instability_ug, bias_tref_g", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)

    def test_an_unknown_device_or_lot_exits_1(self):
        for args, text in ((["--device", "NOPE"], "no device 'NOPE'"), (["--lot", "NOLOT"], "no lot 'NOLOT'")):
            with self.subTest(args=args):
                r = run_ats(["trend", "--db", self.db, "--param", "bias_tref_g"] + args)
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(text, r.stderr)

    def test_a_bad_spec_file_names_file_line_and_key(self):
        spec = os.path.join(self.tmp, "bad.toml")
        with open(spec, "w") as f:
            f.write('format = "ats-spec-limits/1"\nmodel = "QA-3000"\n\n[limits.bias_tref_g]\n'
                    'lower = "low"\nupper = 1e-3\nunit = "g"\n')
        r = run_ats(["trend", "--db", self.db, "--device", "TG-0001", "--param", "bias_tref_g", "--spec", spec])
        self.assertEqual(r.returncode, 1)
        self.assertIn(spec + ":5: key 'limits.bias_tref_g.lower': expected a number", r.stderr)

    def test_a_baseline_outside_the_series_exits_1(self):
        r = run_ats(["trend", "--db", self.db, "--device", "TG-0001", "--param", "bias_tref_g",
                     "--baseline-runs", "30:99"])
        self.assertEqual(r.returncode, 1)
        self.assertIn("baseline runs 30:99", r.stderr)


if __name__ == "__main__":
    unittest.main()
