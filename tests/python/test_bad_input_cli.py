"""Bad input at the command line (issue #14, "Bad input still escapes"): the real `ats` on
files that are not text, not regular files, or names that are not one line of text. Each
case was measured broken before; each must now exit with one clear line and write nothing."""
import json
import os
import shutil
import sqlite3
import subprocess
import tempfile
import time
import unittest

SOURCE_DIR = os.environ.get("ATS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
ATS = os.path.join(os.environ.get("ATS_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin")), "ats")
GOOD = os.path.join(SOURCE_DIR, "fixtures", "csv", "good_two_orientation.csv")
HEADER = b"device,time_s,temp_c,input_g,output[mA]\n"
# Refusing /dev/zero is an open and an fstat; reading it (the old behaviour) ran until killed.
# Generous for a loaded machine and a sanitizer build, far below "forever".
REFUSAL_LIMIT_S = 20


def ats(*args, cwd=None):
    return subprocess.run([ATS, *args], cwd=cwd or SOURCE_DIR, capture_output=True, timeout=120)


class BadInputCliTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ats-bad-input-")
        self.addCleanup(shutil.rmtree, self.tmp)
        self.db = os.path.join(self.tmp, "ats.db")

    def write(self, name, data):
        path = os.path.join(self.tmp, name)
        with open(path, "wb") as f:
            f.write(data)
        return path

    def runs(self):
        if not os.path.exists(self.db):
            return 0
        with sqlite3.connect(self.db) as con:
            return con.execute("SELECT count(*) FROM runs").fetchone()[0]

    def test_import_json_of_an_invalid_utf8_serial_is_bad_input_with_its_line_and_stores_nothing(self):
        # Before: exit 3 with nlohmann's "invalid UTF-8 byte" error, and the run was committed.
        csv = self.write("bad.csv", HEADER + b"SN1,0,20,1,1.3\nSN\xff2,0,20,1,1.3\n")
        p = ats("import", csv, "--db", self.db, "--json")
        self.assertEqual(p.returncode, 1, p.stderr)
        doc = json.loads(p.stdout)
        self.assertEqual(doc["failure"], "bad_input")
        self.assertEqual(doc["errors"][0]["line"], 3)
        self.assertIn("character 3: invalid UTF-8 (byte 0xFF)", doc["errors"][0]["message"])
        self.assertEqual(self.runs(), 0)

    def test_serials_differing_after_a_nul_are_refused(self):
        csv = self.write("nul.csv", HEADER + b"A\x00B,0,20,1,1.3\nA\x00C,0,20,1,1.3\n")
        p = ats("import", csv, "--db", self.db)
        self.assertEqual(p.returncode, 1)
        self.assertIn(b"nul.csv:2: character 2: control character U+0000 (NUL)", p.stderr)
        self.assertEqual(self.runs(), 0)

    def test_json_output_of_a_store_holding_an_invalid_serial_does_not_crash(self):
        # A store written before the checks (or by hand) may hold such a serial: --json readers
        # get U+FFFD for the bad byte instead of exit 3 after the work was done.
        p = ats("import", GOOD, "--db", self.db)
        self.assertEqual(p.returncode, 0, p.stderr)
        with sqlite3.connect(self.db) as con:
            con.execute("UPDATE devices SET serial = CAST(X'534EFF31' AS TEXT) WHERE serial = 'SN-IMP-001'")
        p = ats("fit", "--run", "1", "--db", self.db, "--json")
        self.assertNotIn(b"internal error", p.stderr)
        self.assertNotIn(p.returncode, (3,), p.stderr)
        doc = json.loads(p.stdout)
        self.assertIn("SN\ufffd1", json.dumps(doc, ensure_ascii=False))

    def test_plan_validate_export_check_and_the_station_config_refuse_dev_zero_at_once(self):
        for args in (["plan", "validate", "/dev/zero"], ["export", "--check", "/dev/zero", "--db", self.db],
                     ["sync", "--station-config", "/dev/zero", "--db", self.db]):
            start = time.monotonic()
            p = ats(*args)
            self.assertLess(time.monotonic() - start, REFUSAL_LIMIT_S, args)
            self.assertEqual(p.returncode, 1, args)
            self.assertIn(b"/dev/zero", p.stderr)
            self.assertIn(b"is a character device, not a regular file", p.stderr)

    def test_export_check_of_a_directory_names_it_instead_of_a_library_error(self):
        # Before: "basic_filebuf::underflow error reading the file: Is a directory".
        p = ats("export", "--check", self.tmp, "--db", self.db)
        self.assertEqual(p.returncode, 1)
        self.assertEqual(p.stderr.decode(), f"ats export: {self.tmp}: cannot read the blob: is a directory, "
                                             "not a regular file\n")
        p = ats("export", "--check", self.tmp, "--db", self.db, "--json")
        self.assertEqual(json.loads(p.stdout)["reason"], "UNREADABLE")

    def test_names_given_as_arguments_must_be_one_line_of_text(self):
        for args in (["fit", "--device", "SN\t1"], ["export", "--list", "--device", b"SN\xff1"],
                     ["report", "--device", "SN\x1b[2J"], ["trend", "--device", "SN\n1", "--param", "bias_tref_g"],
                     ["import", GOOD, "--lot", "L\x7f1"]):
            p = ats(*args, "--db", self.db)
            self.assertEqual(p.returncode, 2, (args, p.stderr))
            self.assertIn(b"expected one line of UTF-8 text without control characters", p.stderr, args)
        self.assertFalse(os.path.exists(self.db), "nothing was opened or created")


if __name__ == "__main__":
    unittest.main()
