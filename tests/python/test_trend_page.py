"""`ats trend` end to end on a store made by `ats trend-gen` (known model, injected bias steps):
the trend page (`--html`) opened in Debian's headless Chromium from file:// must draw its I and
MR charts with data and axes labelled with units, the baseline window and the 1σ/2σ/3σ zones,
the flagged runs labelled with their rule and the moving ranges above their UCL (the page's own
#ats-status element, as in test_report_chromium.py), and a deliberately broken copy must fail
the same check; the numbers `ats trend --json` prints must equal the plain-SQL views of schema
v3 (sqlite3 module, no ATS code); every injected step is flagged at its run; a station offset
that the device spread hides is found by the blocked comparison, whose F, p and detectable
offset equal numpy/scipy's; unknown names (with "did you mean"), bad dates, bad spec files and
--html into a missing folder exit 1 with one clear line."""
import csv
import io
import json
import os
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

import numpy as np
import scipy.stats

from chromium_page import chart_info, chart_problems, page_status, problems, screenshot, with_misspelt_chart_constructor

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
ATS = os.path.join(BIN, "ats")
# The store: small enough to generate in well under a second, 4 units with a step.
DEVICES, RUNS, LOTS, STATIONS = 40, 40, 4, 3
# JSON carries doubles with 17 significant digits; SQLite's avg/sum differ from
# the C++ loops by summation order only: relative 1e-11 is ample.
REL_TOL = 1e-11
# Rule 2 (nine in a row) completes at most 8 runs after a step (docs/spc.md).
MAX_DELAY_RUNS = 8
# The I chart's bands: the baseline window and five zones (±1σ, ±(1–2)σ, ±(2–3)σ).
I_CHART_BANDS = 6


def artifact_dir():
    d = os.environ.get("ATS_ARTIFACT_DIR") or os.path.join(BIN, "..", "artifacts")
    os.makedirs(d, exist_ok=True)
    return os.path.abspath(d)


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

    def trend_html(self, name, args):
        """Path of the page `ats trend --html` wrote for args (as `name` in the store's folder)."""
        out = os.path.join(self.tmp, name)
        r = run_ats(["trend", "--db", self.db] + args + ["--html", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        return out


class TrendPageInChromiumTest(TrendStore):
    def device_with_rule_and_mr_flags(self):
        """The first unit (by serial) whose chart has Nelson flags and a moving range above its UCL."""
        for k in range(1, DEVICES + 1):
            serial = "TG-%04d" % k
            d = self.trend_json(["--device", serial, "--param", "bias_tref_g"])
            if d["flags"] and d["mr_flags"]:
                return serial, d
        self.fail("no unit of the generated store has both kinds of flag")

    def test_the_trend_page_draws_zones_baseline_and_labelled_flags(self):
        serial, d = self.device_with_rule_and_mr_flags()
        out = self.trend_html("trend.html", ["--device", serial, "--param", "bias_tref_g"])
        status, console, dom = page_status(out, self.tmp)
        self.assertEqual(problems(status, console, 2), [])
        self.assertEqual(chart_problems(status), [])
        info = chart_info(status)
        self.assertEqual(info["i-chart"]["bands"], I_CHART_BANDS, info["i-chart"])
        # every flagged run and every moving range above its UCL is drawn with its label
        self.assertEqual(info["i-chart"]["labels"], d["flagged_runs"], info["i-chart"])
        self.assertEqual(info["mr-chart"]["labels"], len(d["mr_flags"]), info["mr-chart"])
        self.assertEqual(info["i-chart"]["y_label"], "bias at T_ref (µg)")
        self.assertIn("Runs flagged by Nelson rules", dom)
        shot = os.path.join(artifact_dir(), "trend-device.png")
        screenshot(out, shot, self.tmp, height=1500)
        print("\nscreenshot: " + shot)

    def test_a_lot_page_charts_values_about_each_devices_mean_and_the_device_means(self):
        out = self.trend_html("lot.html", ["--lot", "TLOT-01", "--param", "bias_tref_g"])
        status, console, _ = page_status(out, self.tmp)
        self.assertEqual(problems(status, console, 3), [])
        self.assertEqual(chart_problems(status), [])
        info = chart_info(status)
        self.assertEqual(info["i-chart"]["y_label"], "bias at T_ref − device mean (µg)")
        self.assertEqual(info["device-means"]["points"], DEVICES // LOTS)
        self.assertEqual(info["device-means"]["bands"], 2)  # the spec's lower and upper limit

    def test_the_comparison_page_shows_the_groups_and_the_verdict(self):
        out = self.trend_html("compare.html", ["--param", "residual_rms_ug", "--compare", "station"])
        status, console, dom = page_status(out, self.tmp)
        self.assertEqual(problems(status, console, 0), [])
        self.assertIn("Comparison by station", dom)
        self.assertIn("TST-3", dom)

    def test_a_broken_trend_page_is_caught_by_the_same_check(self):
        out = self.trend_html("trend-ok.html", ["--device", "TG-0001", "--param", "tau_s"])
        broken = with_misspelt_chart_constructor(out, os.path.join(self.tmp, "trend-broken.html"))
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

    def test_one_unit_gets_its_margin_to_the_spec_and_a_lot_the_capability_of_its_device_means(self):
        d = self.trend_json(["--device", "TG-0001", "--param", "bias_tref_g"])
        self.assertTrue(d["spec"]["file"].endswith("QA-3000.toml"))
        self.assertIsNone(d["capability"])  # the spec applies to units, not to one unit's runs
        m = d["spec_margin"]
        self.assertAlmostEqual(m["to_lower"] + m["to_upper"], d["spec"]["upper"] - d["spec"]["lower"], places=12)
        self.assertIn("not to its run-to-run scatter", d["capability_note"])
        lot = self.trend_json(["--lot", "TLOT-01", "--param", "bias_tref_g"])
        self.assertTrue(lot["centred"])
        self.assertEqual(lot["capability"]["applies_to"], "device_means")
        self.assertEqual(lot["capability"]["n"], DEVICES // LOTS)
        self.assertIsNone(lot["capability"]["cpk"])
        self.assertGreater(lot["capability"]["ppk"], 0.0)

    def test_a_lot_chart_is_of_values_about_each_devices_own_mean(self):
        lot = self.trend_json(["--lot", "TLOT-02", "--param", "bias_tref_g"])
        means = {m["serial"]: m["mean"] for m in lot["device_means"]}
        for p in lot["points"]:
            self.assertTrue(close(p["charted_value"], p["value"] - means[p["serial"]]) or
                            abs(p["charted_value"] - (p["value"] - means[p["serial"]])) < 1e-15, p)
        # the device spread (σ 2 mg) is gone: the limits are those of the run-to-run scatter (σ 15 µg)
        self.assertLess(lot["limits"]["sigma_within"], 50e-6)

    def test_a_mistyped_serial_gets_a_did_you_mean(self):
        r = run_ats(["trend", "--db", self.db, "--device", "TG-001", "--param", "bias_tref_g"])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("device 'TG-001' not found in", r.stderr)
        self.assertIn("did you mean 'TG-0001'", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)

    def test_dates_are_validated(self):
        for since, text in (("yesterday", "expected a UTC date YYYY-MM-DD"), ("2026-02-30", "day 30 does not exist"),
                            ("2026-13-01", "month 13 does not exist"), ("2026-01-05T25:00", "expected a UTC date")):
            with self.subTest(since=since):
                r = run_ats(["trend", "--db", self.db, "--device", "TG-0001", "--param", "bias_tref_g",
                             "--since", since])
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(text, r.stderr)
        ok = run_ats(["trend", "--db", self.db, "--device", "TG-0001", "--param", "bias_tref_g",
                      "--since", "2026-01-05T08:30Z", "--json"])
        self.assertEqual(ok.returncode, 0, ok.stderr)

    def test_html_into_a_missing_folder_is_refused_and_nothing_is_written(self):
        out = os.path.join(self.tmp, "no-such-folder", "t.html")
        r = run_ats(["trend", "--db", self.db, "--device", "TG-0001", "--param", "bias_tref_g", "--html", out])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("no such folder", r.stderr)
        self.assertFalse(os.path.exists(os.path.dirname(out)))

    def test_the_text_names_runs_by_id_in_microg(self):
        r = run_ats(["trend", "--db", self.db, "--device", self.gen["steps"][0]["serial"], "--param", "bias_tref_g"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("in µg", r.stdout.splitlines()[0])
        flagged = [l for l in r.stdout.splitlines() if l.startswith("flagged runs:")][0]
        self.assertRegex(flagged, r"run \d+ \(#\d+, rule ")
        sf = run_ats(["trend", "--db", self.db, "--device", "TG-0001", "--param", "sf_tref"])
        self.assertIn("ppm of ", sf.stdout.splitlines()[0])  # a scale factor reads in ppm of the centre line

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


class StationComparisonIsPairedByDeviceTest(unittest.TestCase):
    """20 devices with a 2 mg bias spread, each measured twice on each of 3 stations; station k
    reads k·12 µg higher (run-to-run σ 15 µg). As independent groups the device spread hides the
    offset; with the devices as blocks it is found — and the numbers equal numpy/scipy's."""
    DEVICES, RUNS, STATIONS, STEP_UG = 20, 6, 3, 12.0

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ats-blocks-")
        cls.db = os.path.join(cls.tmp, "blocks.db")
        gen = run_ats(["trend-gen", "--db", cls.db, "--devices", str(cls.DEVICES), "--runs", str(cls.RUNS),
                       "--lots", "2", "--stations", str(cls.STATIONS), "--step-fraction", "0",
                       "--station-bias-step-ug", str(cls.STEP_UG)])
        if gen.returncode != 0:
            raise RuntimeError("ats trend-gen failed (%d): %s" % (gen.returncode, gen.stderr))
        r = run_ats(["trend", "--db", cls.db, "--param", "bias_tref_g", "--compare", "station", "--json"])
        if r.returncode != 0:
            raise RuntimeError("ats trend --compare failed: " + r.stderr)
        cls.doc = json.loads(r.stdout)
        with sqlite3.connect(cls.db) as c:
            rows = c.execute("SELECT serial, station, value FROM v_parameter_series WHERE parameter = 'bias_tref_g'")
            cells = {}
            for serial, station, value in rows:
                cells.setdefault(serial, {}).setdefault(station, []).append(value)
        stations = sorted({s for v in cells.values() for s in v})
        cls.table = np.array([[np.mean(cells[d][s]) for s in stations] for d in sorted(cells)])

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_the_pairing_finds_the_offset_that_the_device_spread_hides(self):
        self.assertEqual(self.doc["design"], "blocked")
        self.assertEqual(self.doc["blocks"]["devices"], self.DEVICES)
        self.assertLess(self.doc["test"]["p_value"], 0.05)
        self.assertGreater(self.doc["unblocked"]["p_value"], 0.5)
        self.assertTrue(self.doc["differ"])

    def test_f_p_and_the_detectable_offset_equal_numpy_and_scipy(self):
        y = self.table
        b, t = y.shape
        grand = y.mean()
        ss_t = b * ((y.mean(axis=0) - grand) ** 2).sum()
        e = y - y.mean(axis=1, keepdims=True) - y.mean(axis=0, keepdims=True) + grand
        df1, df2 = t - 1, (b - 1) * (t - 1)
        mse = (e ** 2).sum() / df2
        f = (ss_t / df1) / mse
        test = self.doc["test"]
        self.assertEqual((test["df1"], test["df2"]), (df1, df2))
        self.assertTrue(close(test["statistic"], f), (test["statistic"], f))
        # p from scipy's F distribution: the incomplete beta agrees to ~1e-13 relative
        self.assertAlmostEqual(test["p_value"], scipy.stats.f.sf(f, df1, df2), delta=1e-9 + 1e-9 * test["p_value"])
        # δ = (t_{1−α/2,ν} + t_{0.8,ν})·√(2·MSE/b); the quantile bisection stops at |Δp| ≤ 1e-12
        delta = (scipy.stats.t.ppf(0.975, df2) + scipy.stats.t.ppf(0.8, df2)) * np.sqrt(2 * mse / b)
        self.assertAlmostEqual(self.doc["detectable_offset"], delta, delta=1e-9 * delta)
        self.assertIn("smallest station offset", self.doc["verdict"])

    def test_two_stations_are_the_paired_t_test(self):
        # GIVEN 12 devices measured on 2 stations
        db = os.path.join(self.tmp, "two.db")
        gen = run_ats(["trend-gen", "--db", db, "--devices", "12", "--runs", "4", "--lots", "1", "--stations", "2",
                       "--step-fraction", "0", "--station-bias-step-ug", str(self.STEP_UG)])
        self.assertEqual(gen.returncode, 0, gen.stderr)
        r = run_ats(["trend", "--db", db, "--param", "bias_tref_g", "--compare", "station", "--json"])
        self.assertEqual(r.returncode, 0, r.stderr)
        doc = json.loads(r.stdout)
        with sqlite3.connect(db) as c:
            cells = {}
            for serial, station, value in c.execute(
                    "SELECT serial, station, value FROM v_parameter_series WHERE parameter = 'bias_tref_g'"):
                cells.setdefault(serial, {}).setdefault(station, []).append(value)
        a = [np.mean(cells[d]["TST-1"]) for d in sorted(cells)]
        b = [np.mean(cells[d]["TST-2"]) for d in sorted(cells)]
        # THEN the blocked test is scipy's paired t-test: F = t², the same p
        t, p = scipy.stats.ttest_rel(a, b)
        self.assertEqual(doc["design"], "blocked")
        self.assertTrue(close(doc["test"]["statistic"], t * t), (doc["test"]["statistic"], t * t))
        self.assertAlmostEqual(doc["test"]["p_value"], p, delta=1e-9 + 1e-9 * p)


if __name__ == "__main__":
    unittest.main()
