"""A station to drive in a browser: the virtual rig (`ats rig`, scaled time) serving a plan,
a plans folder with that plan pointing at the rig, and `ats serve` on a free loopback port.
Used by test_serve_browser.py and by scripts/station-ui-screenshots (the pictures of
docs/station-ui.md)."""
import json
import os
import re
import signal
import subprocess
import tempfile
import time
import urllib.error
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.environ.get("ATS_SOURCE_DIR", os.path.join(HERE, "..", ".."))
BIN = os.environ.get("ATS_BIN_DIR", os.path.join(SOURCE, "build", "bin"))
ATS = os.path.join(BIN, "ats")
DRIVER = os.path.join(SOURCE, "tests", "browser", "serve_ui.mjs")
# The fixture's device folder and port, replaced by private ones.
FIXTURE_LINK_DIR = "/tmp/ats-rig-e2e"
FIXTURE_PORT_LINE = "port = 15021"
START_TIMEOUT_S = 60


def _read_until(proc, path, pattern, what):
    """Wait until the file `path` (a child's stdout) matches `pattern`; the match."""
    end = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < end:
        text = ""
        if os.path.exists(path):
            with open(path, encoding="utf-8", errors="replace") as f:
                text = f.read()
        m = re.search(pattern, text)
        if m:
            return m
        if proc.poll() is not None:
            raise RuntimeError("%s ended (%d): %s" % (what, proc.returncode, text[-2000:]))
        time.sleep(0.1)
    raise RuntimeError("%s printed nothing usable within %d s" % (what, START_TIMEOUT_S))


class Station:
    def __init__(self, plan_fixture="fixtures/plans/ui-short.toml", link_dir=FIXTURE_LINK_DIR,
                 port_line=FIXTURE_PORT_LINE, time_scale=5.0, plan_name="ui.toml"):
        self.tmp = tempfile.mkdtemp(prefix="ats-serve-ui-")
        self.db = os.path.join(self.tmp, "ats.db")
        self.plans = os.path.join(self.tmp, "plans")
        self.plan_name = plan_name
        os.makedirs(self.plans)
        with open(os.path.join(SOURCE, plan_fixture), encoding="utf-8") as f:
            text = f.read().replace(link_dir, self.tmp)
        rig_plan = os.path.join(self.tmp, "rig-plan.toml")
        with open(rig_plan, "w", encoding="utf-8") as f:
            f.write(text)
        self.rig_out = os.path.join(self.tmp, "rig.out")
        self._logs = [open(self.rig_out, "w"), open(os.path.join(self.tmp, "serve.out"), "w")]
        self.rig = subprocess.Popen([ATS, "rig", "--plan", rig_plan, "--port", "0", "--time-scale", str(time_scale)],
                                    stdout=self._logs[0], stderr=subprocess.STDOUT)
        ready = json.loads(_read_until(self.rig, self.rig_out, r"\{.*\"rig_ready\".*\}", "ats rig").group(0))
        self.chamber_port = ready["chamber_port"]
        if port_line not in text:
            raise RuntimeError("%s has no line %r to point at the rig" % (plan_fixture, port_line))
        with open(os.path.join(self.plans, plan_name), "w", encoding="utf-8") as f:
            f.write(text.replace(port_line, "port = %d" % self.chamber_port))
        self.serve_out = os.path.join(self.tmp, "serve.out")
        self.start_serve()

    def start_serve(self):
        """Start `ats serve` on the station's database (again, after kill_serve); its
        address and token once printed. Its output goes to self.serve_out (started
        afresh each time)."""
        self._logs[1].close()
        self._logs[1] = open(self.serve_out, "w")
        self.serve = subprocess.Popen([ATS, "serve", "--db", self.db, "--listen", "127.0.0.1:0", "--plans", self.plans],
                                      stdout=self._logs[1], stderr=subprocess.STDOUT)
        m = _read_until(self.serve, self.serve_out, r"ats serve: (http://127\.0\.0\.1:\d+/)[\s\S]*token: ([0-9a-f]{32})",
                        "ats serve")
        self.url, self.token = m.group(1), m.group(2)

    def kill_serve(self):
        """SIGKILL `ats serve`: no chance to clean up, as in a crash."""
        self.serve.kill()
        self.serve.wait(timeout=20)

    def serve_output(self):
        with open(self.serve_out, encoding="utf-8", errors="replace") as f:
            return f.read()

    def api(self, method, path, body=None):
        """(HTTP status, JSON reply) of a request to `ats serve`, with the token."""
        req = urllib.request.Request(self.url.rstrip("/") + path, method=method,
                                     data=None if body is None else json.dumps(body).encode("utf-8"),
                                     headers={"X-ATS-Token": self.token, "Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=60) as r:
                return r.status, json.loads(r.read().decode("utf-8"))
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read().decode("utf-8") or "{}")

    def ats(self, args):
        return subprocess.run([ATS] + args, capture_output=True, text=True, timeout=300)

    def add_earlier_run(self, serial):
        """An earlier run of `serial` (fixtures/csv/good_two_orientation.csv imported with its
        first unit renamed) and its fit, so the device page has a fit and a trend and the
        compare view two runs."""
        with open(os.path.join(SOURCE, "fixtures", "csv", "good_two_orientation.csv"), encoding="utf-8") as f:
            csv = f.read().replace("SN-IMP-001", serial).replace("SN-IMP-002", serial + "-OTHER")
        path = os.path.join(self.tmp, "earlier.csv")
        with open(path, "w", encoding="utf-8") as f:
            f.write(csv)
        for args in (["import", path, "--db", self.db], ["fit", "--run", "1", "--db", self.db]):
            r = self.ats(args)
            if r.returncode != 0:
                raise RuntimeError("ats %s failed (%d): %s" % (args[0], r.returncode, r.stderr[-2000:]))

    def drive(self, serials, operator, lot, shots, docs=None, timeout_s=400, end_s=180):
        """Run the browser driver; (exit code, what it saw, its stderr). The run may take
        end_s from resume to its end, the driver timeout_s in all."""
        cmd = ["node", DRIVER, "--url", self.url, "--token", self.token, "--plan", self.plan_name,
               "--serials", ",".join(serials), "--operator", operator, "--lot", lot, "--shots", shots,
               "--end-s", str(end_s)]
        if docs:
            cmd += ["--docs", docs]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
        lines = [l for l in r.stdout.splitlines() if l.startswith("{")]
        return r.returncode, (json.loads(lines[-1]) if lines else {}), r.stderr

    def launched_pids(self):
        """Pids of the station processes `ats serve` started (its launch records)."""
        folder = os.path.join(self.tmp, "ats-serve", "launches")
        pids = []
        for name in sorted(os.listdir(folder)) if os.path.isdir(folder) else []:
            if name.endswith(".json"):
                with open(os.path.join(folder, name), encoding="utf-8") as f:
                    pids.append(json.load(f)["pid"])
        return pids

    def close(self):
        # A run that is still going (a failed test) is aborted, then killed: it would
        # otherwise outlive the test (a run outlives its UI on purpose).
        for pid in self.launched_pids():
            for sig, wait_s in ((signal.SIGINT, 10), (signal.SIGKILL, 0)):
                try:
                    os.kill(pid, sig)
                except ProcessLookupError:
                    break
                end = time.monotonic() + wait_s
                while time.monotonic() < end and os.path.exists("/proc/%d" % pid):
                    time.sleep(0.1)
        for p in (self.serve, self.rig):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        for f in self._logs:
            f.close()


def main():
    """scripts/station-ui-screenshots: the demo plan (4 units) run through the page on the
    virtual rig, the pictures of docs/station-ui.md written to --docs."""
    import argparse
    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("--docs", required=True, help="folder for station-ui-*.png")
    # ×30: the demo's 5 h 40 min in about 12 min. The demo plan needs 8 of every 10 s for
    # positioner and scans; at ×60 and ×120 a machine shared by several builds missed
    # enough sampling deadlines (76 of 4358 at ×60) to fail every unit's completeness.
    ap.add_argument("--time-scale", type=float, default=30.0)
    a = ap.parse_args()
    os.makedirs(a.docs, exist_ok=True)
    st = Station(plan_fixture="fixtures/plans/demo.toml", link_dir="/tmp/ats-rig", port_line="port = 15020",
                 time_scale=a.time_scale, plan_name="demo.toml")
    try:
        serials = ["QA-1201", "QA-1202", "QA-1203", "QA-1204"]
        st.add_earlier_run(serials[0])
        shots = tempfile.mkdtemp(prefix="ats-serve-shots-")
        code, seen, err = st.drive(serials, "A. Operator", "L2026-12", shots, docs=a.docs, timeout_s=1200, end_s=900)
        if code != 0:
            raise SystemExit("the page did not go through the run: %s\n%s" % (seen.get("error"), err[-2000:]))
        for name in sorted(os.listdir(a.docs)):
            if name.startswith("station-ui-"):
                print("%s  %d bytes" % (os.path.join(a.docs, name), os.path.getsize(os.path.join(a.docs, name))))
    finally:
        st.close()


if __name__ == "__main__":
    main()
