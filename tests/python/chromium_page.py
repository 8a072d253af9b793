"""Open an ATS HTML page (report, trend page) in Debian's headless Chromium and read what
the page's own script recorded in <div id="ats-status">: how many charts drew, every JS
error, per chart what it drew (values, axis labels, bands, markers, point labels) and how
far the page is wider than the window; print it to PDF and count the pages. Shared by
test_report_chromium.py and test_trend_page.py."""
import html.parser
import json
import os
import re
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


# The window the pages are read in: the narrowest desktop the brief asks for.
WINDOW = "1280,1600"


def page_status(path, workdir):
    """(status attributes, console log, dumped DOM) of the page at `path` after its scripts ran."""
    r = chromium(["--virtual-time-budget=%d" % VIRTUAL_TIME_BUDGET_MS, "--window-size=" + WINDOW,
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


def chart_info(status):
    """Per chart, what the page's script says it drew: {id: {points, x_label, y_label, bands, markers, labels}}."""
    return {c["id"]: c for c in json.loads(status.get("data-chart-info") or "[]")}


# An axis label names its unit in parentheses: "temperature (°C)", "bias − b0 (µg)".
UNIT_IN_LABEL = re.compile(r"\([^()]*[^\s()][^()]*\)\s*$")


def chart_problems(status):
    """Charts without data or without both axis labels carrying a unit, as readable lines."""
    out = []
    info = chart_info(status)
    if len(info) != int(status.get("data-charts-expected", "0")):
        out.append("chart info for %d of %s charts" % (len(info), status.get("data-charts-expected")))
    for cid, c in info.items():
        if c.get("points", 0) <= 0:
            out.append("%s: no data drawn" % cid)
        for axis in ("x_label", "y_label"):
            if not UNIT_IN_LABEL.search(c.get(axis) or ""):
                out.append("%s: %s %r has no unit in parentheses" % (cid, axis, c.get(axis)))
    if int(status.get("data-overflow-px", "0")) > 0:
        out.append("page is %s px wider than the %s px window" % (status["data-overflow-px"], WINDOW.split(",")[0]))
    return out


def with_misspelt_chart_constructor(path, out):
    """Writes to `out` a copy of the page at `path` whose charts all fail to build (the uPlot
    constructor misspelt: a JS error in every chart), for checking that the checks catch it."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    if "new uPlot(" not in text:
        raise AssertionError("%s has no chart constructor to misspell" % path)
    with open(out, "w", encoding="utf-8") as f:
        f.write(text.replace("new uPlot(", "new uPlotMisspelt("))
    return out


def screenshot(path, png, workdir, height=2400):
    """PNG of the page at the 1280 px window width."""
    r = chromium(["--virtual-time-budget=%d" % VIRTUAL_TIME_BUDGET_MS, "--hide-scrollbars",
                  "--window-size=1280,%d" % height, "--screenshot=" + png, "file://" + os.path.abspath(path)], workdir)
    if r.returncode != 0:
        raise AssertionError("chromium screenshot failed (%d): %s" % (r.returncode, r.stderr[-2000:]))


def pdf_pages(path, workdir):
    """Pages of the page printed by Chromium (A4 from the page's own @page rule)."""
    pdf = os.path.join(workdir, os.path.basename(path) + ".pdf")
    r = chromium(["--virtual-time-budget=%d" % VIRTUAL_TIME_BUDGET_MS, "--no-pdf-header-footer",
                  "--print-to-pdf=" + pdf, "file://" + os.path.abspath(path)], workdir)
    if r.returncode != 0 or not os.path.exists(pdf):
        raise AssertionError("chromium print-to-pdf failed (%d): %s" % (r.returncode, r.stderr[-2000:]))
    with open(pdf, "rb") as f:
        data = f.read()
    # Page objects are "/Type /Page" (the page tree is "/Type /Pages").
    return len(re.findall(rb"/Type\s*/Page(?![s\w])", data))
