"""`ats report` opened in a real browser: `ats demo` writes a run of four simulated devices,
`ats fit` stores their fits, `ats report --run 1` and `--device SN` write the HTML files, and
Debian's headless Chromium loads each one from file:// (no network). The page's own script
records in <div id="ats-status"> how many charts drew (canvas of non-zero size whose plot
area changed when the series were drawn) and every JS error (window.onerror,
unhandledrejection, console.error). The test requires all charts drawn, no error, and no
"Uncaught" in Chromium's console log; it saves a screenshot of the run report in
$ATS_ARTIFACT_DIR (default build/artifacts/) and prints its path. A deliberately broken copy
of the page must be caught by the same check (so the check can fail)."""
import os
import re
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

from chromium_page import VIRTUAL_TIME_BUDGET_MS, artifact_dir, chromium, page_status, problems

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
ATS = os.path.join(BIN, "ats")
DEMO_DEVICES = 4      # fixtures/plans/demo.toml has four [[devices]]
DEMO_ANGLES = 2       # and two positioner angles per device
# profile + one output chart per device and angle + one residual chart per fitted device
RUN_REPORT_CHARTS = 1 + DEMO_DEVICES * DEMO_ANGLES + DEMO_DEVICES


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
        fit = run_ats(["fit", "--run", "1", "--db", cls.db])
        if fit.returncode != 0:
            raise RuntimeError("ats fit failed (%d): %s" % (fit.returncode, fit.stderr[-2000:]))
        cls.run_html = os.path.join(cls.tmp, "run-1.html")
        rep = run_ats(["report", "--run", "1", "--db", cls.db, "-o", cls.run_html])
        if rep.returncode != 0:
            raise RuntimeError("ats report --run failed (%d): %s" % (rep.returncode, rep.stderr))
        with sqlite3.connect(cls.db) as c:
            cls.serial = c.execute("SELECT d.serial FROM devices d JOIN run_devices rd ON rd.device_id = d.id "
                                   "WHERE rd.run_id = 1 ORDER BY d.serial LIMIT 1").fetchone()[0]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_run_report_draws_every_chart_without_errors_and_is_saved_as_a_screenshot(self):
        status, console, _ = page_status(self.run_html, self.tmp)
        self.assertEqual(problems(status, console, RUN_REPORT_CHARTS), [])
        shot = os.path.join(artifact_dir(), "report-run-1.png")
        r = chromium(["--virtual-time-budget=%d" % VIRTUAL_TIME_BUDGET_MS, "--hide-scrollbars",
                      "--window-size=1280,2400", "--screenshot=" + shot,
                      "file://" + os.path.abspath(self.run_html)], self.tmp)
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        self.assertGreater(os.path.getsize(shot), 10000, "screenshot is (nearly) empty")
        print("\nscreenshot: " + shot)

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

    def test_a_broken_page_is_caught_by_the_same_check(self):
        # GIVEN the run report with the chart constructor misspelt (a JS error in every chart)
        with open(self.run_html, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("new uPlot(", text)
        broken = os.path.join(self.tmp, "broken.html")
        with open(broken, "w", encoding="utf-8") as f:
            f.write(text.replace("new uPlot(", "new uPlotMisspelt("))
        # WHEN loaded THEN the check reports unrendered charts and the errors
        status, console, _ = page_status(broken, self.tmp)
        found = problems(status, console, RUN_REPORT_CHARTS)
        self.assertTrue(any("charts rendered" in p for p in found), found)
        self.assertTrue(any("uPlotMisspelt" in p for p in found), found)

    def test_unknown_run_and_device_exit_1_with_one_clear_line(self):
        for args, text in ((["--run", "99"], "run 99 not found"), (["--device", "NO-SUCH"], "device NO-SUCH not found")):
            with self.subTest(args=args):
                r = run_ats(["report"] + args + ["--db", self.db, "-o", os.path.join(self.tmp, "x.html")])
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(text, r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
                self.assertFalse(os.path.exists(os.path.join(self.tmp, "x.html")))


if __name__ == "__main__":
    unittest.main()
