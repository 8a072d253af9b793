"""A run outlives a crash of the UI and the next `ats serve` takes it up from the database.

`ats serve` starts a run of fixtures/plans/ui-short.toml on the virtual rig (`ats rig`, ×20
time: the run is about 5 s); once it is going, `ats serve` is SIGKILLed (no chance to clean
up) and started again on the same database. The new one must list the run as running (found
by the run's lease in the database), its progress must move on, and when the run ends its
completion and both devices' verdicts must show. About 10 s."""
import os
import time
import unittest

from serve_station import Station

TIME_SCALE = 20.0        # ui-short's ≈ 100 s of simulated time in ≈ 5 s; a restart of serve takes < 1 s
WAIT_S = 60              # the longest any step may take on a loaded 2-core machine
DEVICES = 2              # ui-short has two fixture slots


def wait_for(what, timeout_s=WAIT_S, step_s=0.1):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        got = what()
        if got:
            return got
        time.sleep(step_s)
    return what()


class ServeReattachTest(unittest.TestCase):
    def setUp(self):
        self.st = Station(time_scale=TIME_SCALE)
        self.addCleanup(self.st.close)

    def live_card(self, run_id):
        status, live = self.st.api("GET", "/api/live")
        self.assertEqual(status, 200, live)
        return next((r for r in live["runs"] if r["run_id"] == run_id), None)

    def test_a_run_goes_on_when_the_ui_is_killed_and_the_next_ui_follows_it_to_its_verdicts(self):
        st = self.st
        status, started = st.api("POST", "/api/runs", {"plan": st.plan_name, "serials": ["SN-R001", "SN-R002"],
                                                       "operator": "Test Operator", "lot": "LOT-R"})
        self.assertEqual(status, 201, started)
        run_id, guid, pid = started["run_id"], started["guid"], started["pid"]
        going = wait_for(lambda: (self.live_card(run_id) or {}).get("time_s"))
        self.assertTrue(going, "the run never reported progress")

        st.kill_serve()
        self.assertTrue(os.path.exists("/proc/%d" % pid), "the run died with the UI")

        st.start_serve()
        self.assertIn("re-attached to run %s (pid %d" % (guid, pid), st.serve_output())
        first = self.live_card(run_id)
        self.assertIsNotNone(first, "the new ats serve does not list the run")
        self.assertEqual(first["status"], "running")
        # Progress moves under the new UI: the run clock it reports goes on.
        t0 = first.get("time_s") or 0.0
        moved = wait_for(lambda: ((self.live_card(run_id) or {}).get("time_s") or 0.0) > t0)
        self.assertTrue(moved, "no progress after the restart")
        self.assertTrue(wait_for(lambda: self.live_card(run_id) is None), "the run never ended")

        status, model = st.api("GET", "/api/runs/%d" % run_id)
        self.assertEqual(status, 200, model)
        self.assertEqual(model["run"]["status"], "completed", model.get("ended_why"))
        self.assertEqual(len(model["verdicts"]), DEVICES, model["verdicts"])
        self.assertEqual({v["serial"] for v in model["verdicts"]}, {"SN-R001", "SN-R002"})


if __name__ == "__main__":
    unittest.main()
