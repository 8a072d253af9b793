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
        self.serve = subprocess.Popen([ATS, "serve", "--db", self.db, "--listen", "127.0.0.1:0", "--plans", self.plans],
                                      stdout=self._logs[1], stderr=subprocess.STDOUT)
        m = _read_until(self.serve, self.serve_out, r"ats serve: (http://127\.0\.0\.1:\d+/)[\s\S]*token: ([0-9a-f]{32})",
                        "ats serve")
        self.url, self.token = m.group(1), m.group(2)

    def ats(self, args):
        return subprocess.run([ATS] + args, capture_output=True, text=True, timeout=300)

    def drive(self, serials, operator, lot, shots, docs=None, timeout_s=400):
        """Run the browser driver; (exit code, what it saw, its stderr)."""
        cmd = ["node", DRIVER, "--url", self.url, "--token", self.token, "--plan", self.plan_name,
               "--serials", ",".join(serials), "--operator", operator, "--lot", lot, "--shots", shots]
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
