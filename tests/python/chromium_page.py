"""Open an ATS HTML page (report, trend page) in Debian's headless Chromium and read what
the page's own script recorded in <div id="ats-status">: how many charts drew and every
JS error. Shared by test_report_chromium.py and test_trend_page.py."""
import html.parser
import os
import shutil
import subprocess
import tempfile

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
# Generous: Chromium start-up on a loaded 2-core machine takes a few seconds.
BROWSER_TIMEOUT_S = 120
# Virtual time Chromium lets the page run before dumping the DOM (scripts are synchronous;
# the budget only has to cover uPlot's first draw).
VIRTUAL_TIME_BUDGET_MS = 10000


class _StatusParser(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.status = None

    def handle_starttag(self, tag, attrs):
        if tag == "div" and dict(attrs).get("id") == "ats-status":
            self.status = dict(attrs)


def artifact_dir():
    """Where screenshots go: $ATS_ARTIFACT_DIR, default build/artifacts/ (created)."""
    bin_dir = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
    d = os.environ.get("ATS_ARTIFACT_DIR") or os.path.join(bin_dir, "..", "artifacts")
    os.makedirs(d, exist_ok=True)
    return os.path.abspath(d)


def chromium(args, workdir):
    """Run headless Chromium (as root: --no-sandbox; a fresh profile under workdir)."""
    profile = tempfile.mkdtemp(prefix="chromium-profile-", dir=workdir)
    cmd = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
           "--disable-extensions", "--user-data-dir=" + profile, "--enable-logging=stderr", "--v=0",
           ] + args
    return subprocess.run(cmd, capture_output=True, text=True, timeout=BROWSER_TIMEOUT_S)


def page_status(path, workdir):
    """(status attributes, console log, dumped DOM) of the page at `path` after its scripts ran."""
    r = chromium(["--virtual-time-budget=%d" % VIRTUAL_TIME_BUDGET_MS, "--window-size=1280,1600",
                  "--dump-dom", "file://" + os.path.abspath(path)], workdir)
    if r.returncode != 0:
        raise AssertionError("chromium failed (%d): %s" % (r.returncode, r.stderr[-2000:]))
    p = _StatusParser()
    p.feed(r.stdout)
    if p.status is None:
        raise AssertionError("no #ats-status element in the DOM Chromium dumped")
    return p.status, r.stderr, r.stdout


def problems(status, console, expected_charts=None):
    """Everything wrong with a loaded page, as readable lines (empty when all is well)."""
    out = []
    expected = int(status.get("data-charts-expected", "-1"))
    rendered = int(status.get("data-charts-rendered", "-1"))
    if expected_charts is not None and expected != expected_charts:
        out.append("page declares %d charts, expected %d" % (expected, expected_charts))
    if rendered != expected:
        out.append("%d of %d charts rendered (failed: %r)" % (rendered, expected, status.get("data-charts-failed")))
    if status.get("data-errors"):
        out.append("JS errors: " + status["data-errors"])
    uncaught = [l for l in console.splitlines() if "Uncaught" in l]
    if uncaught:
        out.append("console: " + " | ".join(uncaught[:5]))
    return out
