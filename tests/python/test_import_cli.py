"""`ats import CSV` end to end: the real executable on the fixtures in fixtures/csv/, exit codes,
messages with file:line:column, and what lands in the database (read back with sqlite3)."""
import glob
import json
import os
import re
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

SOURCE_DIR = os.environ.get("ATS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
ATS = os.path.join(os.environ.get("ATS_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin")), "ats")
GOOD = "fixtures/csv/good_two_orientation.csv"
VOLTS = "fixtures/csv/good_volts.csv"
BROKEN_DIR = "fixtures/csv/broken"
# Tables an import writes; equal counts before and after = nothing was written.
TABLES = ("stations", "lots", "devices", "runs", "run_devices", "samples", "events")
# Values are printed with 3-9 decimals in the fixture and read back as REAL: exact to this.
VALUE_TOLERANCE = 1e-12


def data_lines(path):
    """The data rows of a CSV fixture: non-blank lines after the header, not starting with '#'."""
    with open(os.path.join(SOURCE_DIR, path)) as f:
        lines = [l.rstrip("\n") for l in f if l.strip() and not l.startswith("#")]
    return lines[1:]


class ImportCliTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.db = os.path.join(self.tmp.name, "ats.db")

    def ats_import(self, *args):
        return subprocess.run([ATS, "import", *args, "--db", self.db], cwd=SOURCE_DIR, capture_output=True,
                              text=True, timeout=60)

    def query(self, sql, *params):
        with sqlite3.connect(self.db) as con:
            return con.execute(sql, params).fetchall()

    def counts(self):
        if not os.path.exists(self.db):
            return {t: 0 for t in TABLES}
        return {t: self.query(f"SELECT count(*) FROM {t}")[0][0] for t in TABLES}

    def test_good_file_imports_every_row_into_one_completed_import_run(self):
        p = self.ats_import(GOOD)
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = data_lines(GOOD)
        m = re.fullmatch(r"imported (\S+): run (\d+) \(guid ([0-9a-f-]{36})\), 2 devices, (\d+) readings, "
                         r"output in mA\n", p.stdout)
        self.assertIsNotNone(m, p.stdout)
        self.assertEqual(m.group(1), GOOD)
        self.assertEqual(int(m.group(4)), len(rows))
        run = self.query("SELECT r.id, r.guid, r.source, r.source_file, r.status, st.name, r.started_at "
                         "FROM runs r LEFT JOIN stations st ON st.id = r.station_id")
        self.assertEqual(run, [(int(m.group(2)), m.group(3), "import", GOOD, "completed", "ST-EXT-02",
                                "2026-11-30T08:00:00.000Z")])
        self.assertEqual(self.query("SELECT count(*) FROM samples")[0][0], len(rows))
        # First data row: device,time_s,temp_c,case_temp_c,input_g,pendulous_g,position,output[mA]
        serial, time_s, temp_c, case_c, a_i, a_p, pos, out = rows[0].split(",")
        got = self.query("SELECT d.serial, s.time_s, s.dut_temp_c, s.fixture_temp_c, s.input_g, s.pendulous_g, "
                         "s.output_axis_g, s.position_deg, s.raw_value, s.raw_unit FROM samples s "
                         "JOIN devices d ON d.id = s.device_id WHERE s.seq = 0")[0]
        self.assertEqual(got[0], serial)
        for value, text in zip(got[1:9], (time_s, temp_c, case_c, a_i, a_p, "0", pos, out)):
            self.assertAlmostEqual(value, float(text), delta=VALUE_TOLERANCE)
        self.assertEqual(got[9], "mA")

    def test_json_output_and_volts_keep_the_reading_and_the_load(self):
        p = self.ats_import(VOLTS, "--json")
        self.assertEqual(p.returncode, 0, p.stderr)
        out = json.loads(p.stdout)
        self.assertTrue(out["ok"])
        self.assertEqual(out["output_unit"], "V")
        self.assertEqual(out["devices"][0]["load_ohm"], 250.0)
        self.assertEqual(out["samples"], len(data_lines(VOLTS)))
        self.assertEqual(self.query("SELECT load_ohm FROM run_devices WHERE run_id = ?", out["run_id"]), [(250.0,)])
        self.assertEqual(self.query("SELECT DISTINCT raw_unit FROM samples"), [("V",)])

    def test_every_broken_fixture_exits_1_naming_file_and_line_and_writes_nothing(self):
        files = sorted(glob.glob(os.path.join(SOURCE_DIR, BROKEN_DIR, "*.csv")))
        self.assertGreaterEqual(len(files), 15)
        for path in files:
            rel = os.path.relpath(path, SOURCE_DIR)
            with self.subTest(fixture=rel):
                p = self.ats_import(rel)
                self.assertEqual(p.returncode, 1, p.stdout + p.stderr)
                self.assertTrue(p.stderr.startswith(rel + ":"), p.stderr)
                self.assertIn("nothing was imported", p.stderr)
                self.assertEqual(self.counts()["runs"], 0)

    def test_messages_carry_the_line_and_column(self):
        p = self.ats_import(f"{BROKEN_DIR}/non_numeric.csv")
        self.assertEqual(p.stderr.splitlines()[0], f"{BROKEN_DIR}/non_numeric.csv:5: column 'temp_c': expected a "
                                                   "finite number, a temperature in degC, got \"warm\"")
        p = self.ats_import(f"{BROKEN_DIR}/many_errors.csv")
        lines = p.stderr.splitlines()
        self.assertEqual(len(lines), 22, p.stderr)  # 20 issues, "… and 10 more", the total
        self.assertEqual(lines[20], "… and 10 more")
        self.assertEqual(lines[21], "30 errors; nothing was imported")

    def test_json_errors_are_listed_on_stdout(self):
        p = self.ats_import(f"{BROKEN_DIR}/unknown_column.csv", "--json")
        self.assertEqual(p.returncode, 1)
        out = json.loads(p.stdout)
        self.assertFalse(out["ok"])
        self.assertEqual(out["failure"], "bad_input")
        self.assertEqual((out["errors"][0]["line"], out["errors"][0]["column"]), (2, "tmp_c"))

    def test_one_bad_row_at_the_end_imports_nothing_and_keeps_what_was_stored(self):
        self.assertEqual(self.ats_import(VOLTS).returncode, 0)
        before = self.counts()
        bad = os.path.join(self.tmp.name, "late_error.csv")
        shutil.copy(os.path.join(SOURCE_DIR, GOOD), bad)
        with open(os.path.join(SOURCE_DIR, GOOD)) as f:
            n_lines = sum(1 for _ in f)
        with open(bad, "a") as f:
            f.write("SN-IMP-001,999999.0,20.0,20.0,1,0,0,not-a-number\n")
        p = self.ats_import(bad)
        self.assertEqual(p.returncode, 1)
        self.assertIn(f"{bad}:{n_lines + 1}: column 'output[mA]'", p.stderr)
        self.assertEqual(self.counts(), before)

    def test_the_same_file_is_not_imported_twice(self):
        first = self.ats_import(GOOD, "--json")
        self.assertEqual(first.returncode, 0, first.stderr)
        run_id = json.loads(first.stdout)["run_id"]
        before = self.counts()
        again = self.ats_import(GOOD)
        self.assertEqual(again.returncode, 1)
        self.assertIn(f"already imported as run {run_id}", again.stderr)
        self.assertEqual(self.counts(), before)

    def test_options_override_the_metadata(self):
        p = self.ats_import(GOOD, "--station", "ST-OVERRIDE", "--lot", "L-CLI", "--operator", "petrov")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(self.query("SELECT st.name, r.operator FROM runs r JOIN stations st ON st.id = r.station_id"),
                         [("ST-OVERRIDE", "petrov")])
        self.assertEqual(self.query("SELECT DISTINCT l.name FROM devices d JOIN lots l ON l.id = d.lot_id"),
                         [("L-CLI",)])

    def test_load_option_makes_a_volts_file_importable(self):
        p = self.ats_import(f"{BROKEN_DIR}/volts_without_load.csv", "--load-ohm", "249.9")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(self.query("SELECT load_ohm FROM run_devices"), [(249.9,)])

    def test_a_missing_file_is_bad_input(self):
        p = self.ats_import("fixtures/csv/no_such.csv")
        self.assertEqual(p.returncode, 1)
        self.assertEqual(p.stderr, "fixtures/csv/no_such.csv: no such file\n")


if __name__ == "__main__":
    unittest.main()
