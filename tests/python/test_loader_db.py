"""The loader records each load in the ATS store (ats_load.py --db FILE): a row of
firmware_loads — unit serial, the blob's CRC-32, result, who, when — in the table `ats`
created (schema v6, docs/schema.md). A store that cannot take the record stops the
loader before anything is sent."""
import datetime
import os
import pwd
import sqlite3
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.join(os.environ.get("ATS_SOURCE_DIR", os.path.join(
    os.path.dirname(__file__), "..", "..")), "reports", "tests"))
import coeff_fixtures as fx  # noqa: E402

UNIT_SERIAL = fx.BlobCase.SERIAL
ATS = os.path.join(fx.BIN_DIR, "ats")


def login_name():
    try:
        return os.getlogin()
    except OSError:
        return pwd.getpwuid(os.geteuid()).pw_name


class LoaderDbTest(fx.BlobCase):
    WITH_UNIT = True

    def setUp(self):
        super().setUp()
        self.crc = fx.ats_load.parse_blob(self.blob)["crc32"]
        self.db = os.path.join(self.tmp.name, "ats.db")
        r = subprocess.run([ATS, "db", "init", "--db", self.db], capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)

    def load(self, *extra, blob_path=None, serial=UNIT_SERIAL):
        env = dict(os.environ, USER="not-the-login")  # the default is the login name, not $USER
        return fx.run([fx.PYTHON, fx.LOADER, "--port", self.unit.port, "--blob", blob_path or self.blob_path,
                       "--serial", serial, "--timeout-s", "5", *extra], env=env)

    def loads(self):
        with sqlite3.connect(self.db) as con:
            con.row_factory = sqlite3.Row
            return [dict(r) for r in con.execute("SELECT * FROM firmware_loads ORDER BY id")]

    def test_each_load_is_recorded_with_serial_crc_result_who_and_when(self):
        before = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
        r = self.load("--db", self.db, "--by", "erin")
        self.assertEqual(r.returncode, 0, r.stderr)
        r = self.load("--db", self.db)
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = self.loads()
        self.assertEqual(len(rows), 2)
        for row in rows:
            self.assertEqual(row["device_serial"], UNIT_SERIAL)
            self.assertEqual(row["crc32"], self.crc)
            self.assertEqual(row["result"], "loaded")
            self.assertEqual(row["detail"], "")
            self.assertEqual(row["port"], self.unit.port)
            self.assertEqual(row["blob_path"], os.path.abspath(self.blob_path))
            at = datetime.datetime.strptime(row["loaded_at"], "%Y-%m-%dT%H:%M:%S.%fZ").replace(
                tzinfo=datetime.timezone.utc)
            self.assertGreaterEqual(at, before)
        self.assertEqual(rows[0]["loaded_by"], "erin")
        self.assertEqual(rows[1]["loaded_by"], login_name())
        self.assertNotEqual(rows[0]["guid"], rows[1]["guid"])

    def test_a_load_that_fails_is_recorded_with_its_reason(self):
        # The blob and --serial agree, but the unit on the port is another one: nothing written.
        _, other_path = fx.make_blob(self.tmp.name, "QA-2026-00999", name="other")
        r = self.load("--db", self.db, blob_path=other_path, serial="QA-2026-00999")
        self.assertEqual(r.returncode, 1, r.stderr)
        rows = self.loads()
        self.assertEqual(len(rows), 1)
        self.assertEqual(rows[0]["result"], "failed")
        self.assertEqual(rows[0]["device_serial"], "QA-2026-00999")
        self.assertIn("unit reports serial", rows[0]["detail"])

    def test_a_store_that_cannot_take_the_record_stops_the_loader_before_anything_is_sent(self):
        plain = os.path.join(self.tmp.name, "plain.db")
        with sqlite3.connect(plain) as con:
            con.execute("CREATE TABLE other(x)")
        for path, reason in ((os.path.join(self.tmp.name, "missing.db"), "no such database file"),
                             (plain, "no firmware_loads table")):
            with self.subTest(path=path):
                r = self.load("--db", path)
                self.assertEqual(r.returncode, 3, r.stderr)
                self.assertIn(reason, r.stderr)
                self.assertIn("nothing sent", r.stderr)
                self.assertFalse(os.path.exists(os.path.join(self.tmp.name, "missing.db")), "never created")
                with fx.ats_load.Unit(self.unit.port, timeout_s=5.0) as u:
                    with self.assertRaises(fx.ats_load.UnitError) as e:
                        u.command("CRC?")
                    self.assertEqual(e.exception.name, "NO_COEFFS")


if __name__ == "__main__":
    unittest.main()
