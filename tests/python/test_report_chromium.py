"""`ats report` and the demo's trend page opened in a real browser: `ats demo` writes a run of
four simulated devices and fits them, `ats report --run 1` and `--device SN` write the HTML
files, a second `ats demo` into the same store adds the trend page, and Debian's headless
Chromium loads each one from file:// (no network) in a 1280 px window. The page's own script
records in <div id="ats-status"> how many charts drew (canvas of non-zero size whose plot area
changed when the series were drawn), every JS error (window.onerror, unhandledrejection,
console.error), per chart the values, axis labels, bands, markers and point labels it drew, and
how far the page is wider than the window. The test requires all charts drawn with data and
both axes labelled with a unit, no error, no "Uncaught" in Chromium's console, no horizontal
scrolling, the profile's markers and limit lines, the residuals' acceptance band, and the run
report printed on A4 in a few pages. Screenshots of the run report and the trend page go to
$ATS_ARTIFACT_DIR (default build/artifacts/). A deliberately broken copy of the page must be
caught by the same check (so the check can fail)."""
import os
import re
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

from chromium_page import (artifact_dir, chart_info, chart_problems, page_status, pdf_pages, problems, screenshot,
                           with_misspelt_chart_constructor)

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
ATS = os.path.join(BIN, "ats")
DEMO_DEVICES = 4      # fixtures/plans/demo.toml has four [[devices]]
# profile + per fitted device: bias error, scale-factor error, residuals
RUN_REPORT_CHARTS = 1 + DEMO_DEVICES * 3
# The demo run report on A4: run and verdict tables, the profile, three charts per device (two
# side by side), the fit table and the events — a short document, not a scroll printed out.
MAX_PRINTED_PAGES = 8
# The demo plan has 7 profile segments and 1 cycle: at least that many markers on the profile.
MIN_PROFILE_MARKERS = 8
# [limits] min/max DUT and air temperature: four reference lines.
PROFILE_LIMIT_LINES = 4


def run_ats(args):
    return subprocess.run([ATS] + args, capture_output=True, text=True, timeout=300)


class ReportInChromiumTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ats-report-")
        cls.db = os.path.join(cls.tmp, "ats.db")
        demo = run_ats(["demo", "--db", cls.db])
        if demo.returncode != 0:
            raise RuntimeError("ats demo failed (%d): %s" % (demo.returncode, demo.stderr[-2000:]))
        cls.run_html = os.path.join(cls.tmp, "reports", "run-1.html")
        with sqlite3.connect(cls.db) as c:
            cls.serial = c.execute("SELECT d.serial FROM devices d JOIN run_devices rd ON rd.device_id = d.id "
                                   "WHERE rd.run_id = 1 ORDER BY d.serial LIMIT 1").fetchone()[0]
        # The second demo run: the trend page of the first device appears beside the reports.
        again = run_ats(["demo", "--db", cls.db])
        if again.returncode != 0:
            raise RuntimeError("second ats demo failed (%d): %s" % (again.returncode, again.stderr[-2000:]))
        cls.demo_out = again.stdout
        cls.trend_html = os.path.join(cls.tmp, "reports", "trend-%s-bias_tref_g.html" % cls.serial)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_run_report_draws_every_chart_with_data_and_units_and_is_saved_as_a_screenshot(self):
        status, console, _ = page_status(self.run_html, self.tmp)
        self.assertEqual(problems(status, console, RUN_REPORT_CHARTS), [])
        self.assertEqual(chart_problems(status), [])
        shot = os.path.join(artifact_dir(), "report-run-1.png")
        screenshot(self.run_html, shot, self.tmp)
        self.assertGreater(os.path.getsize(shot), 10000, "screenshot is (nearly) empty")
        print("\nscreenshot: " + shot)

    def test_the_profile_shows_its_markers_and_limits_and_the_residuals_their_acceptance_band(self):
        status, _, _ = page_status(self.run_html, self.tmp)
        info = chart_info(status)
        self.assertGreaterEqual(info["profile"]["markers"], MIN_PROFILE_MARKERS, info["profile"])
        self.assertEqual(info["profile"]["bands"], PROFILE_LIMIT_LINES, info["profile"])
        residuals = [c for cid, c in info.items() if cid.endswith("-res-0")]
        self.assertEqual(len(residuals), DEMO_DEVICES)
        for c in residuals:
            self.assertGreaterEqual(c["bands"], 1, c)  # the acceptance band (and the zero line)
            self.assertEqual(c["y_label"], "residual (µg)")
        # the firmware residual drawn is the one stored with each fit (per temperature bin), the
        # number [acceptance] judged, beside the full model's residual of every reading
        with open(self.run_html, encoding="utf-8") as f:
            text = f.read()
        self.assertEqual(len(re.findall(r'"label":"firmware \(format \d: [^"]*\), rms per bin"', text)), DEMO_DEVICES)
        self.assertEqual(text.count('"label":"full model, heating"'), DEMO_DEVICES)

    def test_the_bias_chart_separates_heating_and_cooling(self):
        with open(self.run_html, encoding="utf-8") as f:
            text = f.read()
        # both branches are present as their own series, in their own colours
        self.assertIn('"label":"heating","unit":"µg"', text)
        self.assertIn('"label":"cooling","unit":"µg"', text)
        self.assertIn('"label":"fit, heating branch"', text)  # the demo plan fits hysteresis

    def test_run_report_prints_on_a4_as_a_short_document(self):
        pages = pdf_pages(self.run_html, self.tmp)
        self.assertGreater(pages, 0)
        self.assertLessEqual(pages, MAX_PRINTED_PAGES)
        print("\nrun report prints on %d A4 pages" % pages)

    def test_run_report_is_one_offline_file(self):
        with open(self.run_html, encoding="utf-8") as f:
            text = f.read()
        self.assertIsNone(re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", text, re.I))
        self.assertNotIn("@import", text)
        self.assertIn("uPlot", text)

    def test_device_report_draws_every_chart_without_errors(self):
        out = os.path.join(self.tmp, "device.html")
        rep = run_ats(["report", "--device", self.serial, "--db", self.db, "-o", out])
        self.assertEqual(rep.returncode, 0, rep.stderr)
        status, console, _ = page_status(out, self.tmp)
        self.assertGreaterEqual(int(status["data-charts-expected"]), 1)
        self.assertEqual(problems(status, console), [])
        self.assertEqual(chart_problems(status), [])

    def test_the_second_demo_run_writes_the_trend_page_and_it_draws(self):
        self.assertIn("trend-%s-bias_tref_g.html" % self.serial, self.demo_out)
        status, console, dom = page_status(self.trend_html, self.tmp)
        self.assertEqual(problems(status, console, 2), [])
        self.assertEqual(chart_problems(status), [])
        i_chart = chart_info(status)["i-chart"]
        self.assertEqual(i_chart["y_label"], "bias at T_ref (µg)")
        self.assertGreaterEqual(i_chart["bands"], 1)  # the baseline window at least
        with open(self.trend_html, encoding="utf-8") as f:
            self.assertIn('"run-2.html"', f.read())  # the hover line links each point to its run report
        shot = os.path.join(artifact_dir(), "trend-demo.png")
        screenshot(self.trend_html, shot, self.tmp, height=1400)
        print("\nscreenshot: " + shot)

    def test_a_broken_page_is_caught_by_the_same_check(self):
        # GIVEN the run report with the chart constructor misspelt (a JS error in every chart)
        broken = with_misspelt_chart_constructor(self.run_html, os.path.join(self.tmp, "broken.html"))
        # WHEN loaded THEN the check reports unrendered charts and the errors
        status, console, _ = page_status(broken, self.tmp)
        found = problems(status, console, RUN_REPORT_CHARTS)
        self.assertTrue(any("charts rendered" in p for p in found), found)
        self.assertTrue(any("uPlotMisspelt" in p for p in found), found)

    def test_a_chart_without_axis_units_is_caught_by_the_chart_check(self):
        # GIVEN the run report with the profile's y label stripped of its unit
        with open(self.run_html, encoding="utf-8") as f:
            text = f.read()
        broken = os.path.join(self.tmp, "no-unit.html")
        with open(broken, "w", encoding="utf-8") as f:
            f.write(text.replace('"y_label":"temperature (°C)"', '"y_label":"temperature"', 1))
        status, _, _ = page_status(broken, self.tmp)
        self.assertTrue(any("profile: y_label" in p for p in chart_problems(status)), chart_problems(status))

    def test_unknown_run_and_device_exit_1_with_one_clear_line(self):
        for args, text in ((["--run", "99"], "run 99 not found in"),
                           (["--device", "NO-SUCH"], "device 'NO-SUCH' not found in")):
            with self.subTest(args=args):
                r = run_ats(["report"] + args + ["--db", self.db, "-o", os.path.join(self.tmp, "x.html")])
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(text, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertFalse(os.path.exists(os.path.join(self.tmp, "x.html")))


if __name__ == "__main__":
    unittest.main()
