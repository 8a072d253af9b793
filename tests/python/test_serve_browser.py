"""`ats serve` in a real browser: Debian's headless Chromium (driven by playwright-core,
tests/browser/serve_ui.mjs) runs a whole time-scaled run on the virtual rig through the
page — serials typed (Enter between slots, as a barcode scanner sends them), plan checked,
started, the live chart growing, paused and resumed with confirmation, completed, the
verdicts on screen — then the run report served by the same process, the history and the
device page with its compare view. No console error, no failed request, no request to
another origin. Screenshots land in $ATS_ARTIFACT_DIR (default build/artifacts/); with
ATS_DOCS_SCREENSHOTS=DIR the smaller pictures for docs/station-ui.md are written there too.

It takes about half a minute (a run of fixtures/plans/ui-short.toml, ≈ 100 s simulated at
×5, plus Chromium's start) because a whole run through the page is what it checks."""
import os
import shutil
import sqlite3
import unittest

from chromium_page import artifact_dir
from serve_station import SOURCE, Station

SERIALS = ["SN-UI-001", "SN-UI-002"]
OPERATOR = "Browser Test"
LOT = "LOT-UI-7"
TIME_SCALE = 5.0
MIN_SCREENSHOT_BYTES = 10000  # a blank page compresses to a few hundred bytes


class ServeInChromiumTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not os.path.exists(os.path.join(SOURCE, "tests", "browser", "node_modules", "playwright-core")):
            raise RuntimeError("playwright-core is missing: run scripts/setup (npm ci in tests/browser)")
        cls.st = Station(time_scale=TIME_SCALE)
        # An earlier run of the first unit with a fit: the device page has a fit and a
        # trend, the compare view two runs.
        cls.st.add_earlier_run(SERIALS[0])
        docs = os.environ.get("ATS_DOCS_SCREENSHOTS")
        cls.code, cls.seen, cls.err = cls.st.drive(SERIALS, OPERATOR, LOT, artifact_dir(), docs)

    @classmethod
    def tearDownClass(cls):
        cls.st.close()
        shutil.rmtree(cls.st.tmp, ignore_errors=True)

    def test_a_whole_run_through_the_page(self):
        s = self.seen
        self.assertEqual(self.code, 0, "driver: %s\n%s" % (s.get("error"), self.err[-3000:]))
        # read-only until the token came with the address, which then left the address bar
        self.assertEqual(s["access"], "actions enabled")
        self.assertNotIn("token", s["urlAfterToken"])
        # nothing starts until it validates; Enter after each serial moves to the next field
        self.assertTrue(s["startDisabledEmpty"])
        self.assertEqual(s["focusAfterScans"], "operator")
        self.assertIn("plan check", s["planCheck"])
        # live: the chart grew, also while paused (sampling goes on); then resume and the end
        rows = s["chartRows"]
        self.assertGreater(rows[1], rows[0])
        self.assertGreater(rows[2], rows[1])
        self.assertEqual(s["pausedButtons"], {"pause": True, "resume": False})
        self.assertEqual(s["states"], ["paused", "running", "completed"])
        # the verdicts stay on screen, one per unit typed; actions are off once it ended
        self.assertEqual(sorted(v["serial"] for v in s["verdicts"]), SERIALS)
        for v in s["verdicts"]:
            self.assertEqual(v["verdict"], "PASS", v)
        self.assertEqual(s["actionsDisabled"], {"pause": True, "abort": True})
        self.assertIn("pause request by " + OPERATOR, s["eventsText"])
        # the report is served by the same process and draws every chart
        self.assertEqual(s["report"]["rendered"], s["report"]["expected"], s["report"])
        self.assertEqual(s["report"]["errors"], "")
        self.assertGreaterEqual(s["historyRuns"], 2)
        self.assertEqual(s.get("compareCharts"), 2)
        # nothing went wrong in the page and nothing left the station's own origin
        for key in ("consoleErrors", "pageErrors", "failedRequests", "foreignRequests"):
            self.assertEqual(s[key], [], key)
        self.assertEqual(s["appErrors"], "")
        for shot in s["screenshots"]:
            self.assertGreater(os.path.getsize(shot), MIN_SCREENSHOT_BYTES, shot)
        print("\nscreenshots: " + ", ".join(s["screenshots"]))

    def test_the_run_was_stored_with_what_the_operator_typed(self):
        with sqlite3.connect(self.st.db) as c:
            run = c.execute("SELECT id, operator, status FROM runs ORDER BY id DESC LIMIT 1").fetchone()
            lots = {r[0] for r in c.execute("SELECT l.name FROM run_devices rd JOIN devices d ON d.id = rd.device_id "
                                            "JOIN lots l ON l.id = d.lot_id WHERE rd.run_id = ?", (run[0],))}
            serials = [r[0] for r in c.execute("SELECT d.serial FROM run_devices rd JOIN devices d ON d.id = rd.device_id "
                                               "WHERE rd.run_id = ? ORDER BY rd.slot", (run[0],))]
            operator_events = [r[0] for r in c.execute("SELECT message FROM events WHERE run_id = ? AND kind = 'operator' "
                                                       "ORDER BY id", (run[0],))]
        self.assertEqual(run[1:], (OPERATOR, "completed"))
        self.assertEqual(lots, {LOT})
        self.assertEqual(serials, SERIALS)
        who = [e for e in operator_events if "(ats serve," in e]
        self.assertEqual([e.split(" by ")[0] for e in who], ["start of plan ui.toml", "pause request", "resume request"])
        self.assertTrue(all(" by %s (ats serve, 127.0.0.1:" % OPERATOR in e for e in who), who)


if __name__ == "__main__":
    unittest.main()
