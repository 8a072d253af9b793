"""The `ats serve` line `ats demo` prints works as printed: `ats demo --run-only` stores one run of
four simulated devices, the test takes the `ats serve --db FILE` line from its "try:" list, runs it
(with `--listen 127.0.0.1:0` added, so no fixed port is taken) and asks the server for its runs:
the demo's run must be there, completed, with its four verdicts; the device page of its first unit
must list that run. SIGTERM then stops `ats serve` with exit code 0 (stopping it never stops a run).
It takes a few seconds (the demo in stepped time)."""
import json
import os
import re
import shutil
import signal
import subprocess
import tempfile
import unittest
import urllib.request

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
ATS = os.path.join(BIN, "ats")
DEMO_DEVICES = 4  # fixtures/plans/demo.toml has four [[devices]]
START_TIMEOUT_S = 30  # ats serve prints its address once the database and the socket are open


class ServeLineOfTheDemoTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ats-serve-demo-")
        cls.db = os.path.join(cls.tmp, "ats.db")
        cls.demo = subprocess.run([ATS, "demo", "--db", cls.db, "--run-only"], capture_output=True, text=True, timeout=300)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def get(self, url):
        with urllib.request.urlopen(url, timeout=10) as r:
            return json.loads(r.read().decode("utf-8"))

    def test_the_printed_serve_line_serves_the_demo_run(self):
        self.assertEqual(self.demo.returncode, 0, self.demo.stderr[-2000:])
        lines = [l.strip() for l in self.demo.stdout.splitlines() if re.match(r"\s+build/bin/ats serve ", l)]
        self.assertEqual(len(lines), 1, self.demo.stdout[-2000:])
        m = re.match(r"build/bin/ats serve --db (\S+)\s", lines[0] + " ")
        self.assertIsNotNone(m, lines[0])
        self.assertEqual(m.group(1), self.db)

        serve = subprocess.Popen([ATS, "serve", "--db", m.group(1), "--listen", "127.0.0.1:0"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            first = serve.stdout.readline()  # "ats serve: http://127.0.0.1:PORT/  (database …)"
            url = re.match(r"ats serve: (http://127\.0\.0\.1:\d+/)", first)
            self.assertIsNotNone(url, first + serve.stderr.read() if serve.poll() is not None else first)
            base = url.group(1)
            runs = self.get(base + "api/runs")["runs"]
            self.assertEqual(len(runs), 1, runs)
            self.assertEqual(runs[0]["status"], "completed")
            self.assertFalse(runs[0]["live"])
            self.assertEqual(sum(runs[0]["verdicts"].values()), DEMO_DEVICES, runs[0])
            serial = runs[0]["serials"].split()[0]
            device = self.get(base + "api/devices/" + serial)
            self.assertEqual([r["run_id"] for r in device["runs"]], [runs[0]["run_id"]])
        finally:
            serve.send_signal(signal.SIGTERM)
            try:
                out, err = serve.communicate(timeout=START_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                serve.kill()
                out, err = serve.communicate()
        self.assertEqual(serve.returncode, 0, err[-2000:])
        self.assertIn("ats serve: stopping", out)


if __name__ == "__main__":
    unittest.main()
