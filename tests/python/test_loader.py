"""Loader round trip: ats_load.py writes a blob to ats_emulated_unit (the C reference behind the
serial service protocol on a pty); the unit's compensation then matches the C++ model to 1 µg.
Bad input (corrupted, truncated, wrong version, other serial) is refused with its reason."""
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.environ.get("ATS_SOURCE_DIR", os.path.join(
    os.path.dirname(__file__), "..", "..")), "reports", "tests"))
import coeff_fixtures as fx  # noqa: E402

AGREEMENT_G = fx.AGREEMENT_G
UNIT_SERIAL = fx.BlobCase.SERIAL


class LoaderTest(fx.BlobCase):
    WITH_UNIT = True

    def load(self, blob_path, serial=UNIT_SERIAL):
        return fx.run([fx.PYTHON, fx.LOADER, "--port", self.unit.port, "--blob", blob_path,
                       "--serial", serial, "--timeout-s", "5"])

    def write(self, name, data):
        path = os.path.join(self.tmp.name, name)
        with open(path, "wb") as f:
            f.write(data)
        return path

    def unit_session(self):
        return fx.ats_load.Unit(self.unit.port, timeout_s=5.0)

    def assert_unit_holds_nothing(self):
        with self.unit_session() as u:
            with self.assertRaises(fx.ats_load.UnitError) as e:
                u.command("CRC?")
            self.assertEqual(e.exception.name, "NO_COEFFS")

    def test_loaded_unit_compensates_a_simulated_dataset_within_1ug_of_the_cpp_model(self):
        # GIVEN a blob and the C++ model's expected compensation of a simulated dataset that
        # runs 15 °C beyond both ends of the calibrated range
        grid_path = os.path.join(self.tmp.name, "grid.csv")
        r = fx.run([fx.BLOB_TOOL, "grid", "--json", self.json_path, "--out", grid_path,
                    "--step-c", "2.5", "--margin-c", "15"])
        self.assertEqual(r.returncode, 0, r.stderr)
        # WHEN the loader writes it to the unit
        r = self.load(self.blob_path)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("verified", r.stdout)
        # THEN every reading compensated by the unit matches, flags included
        with open(grid_path) as f:
            header = f.readline().strip().split(",")
            rows = [dict(zip(header, line.strip().split(","))) for line in f if line.strip()]
        self.assertGreater(len(rows), 100)
        flagged = 0
        with self.unit_session() as u:
            for row in rows:
                reply = u.command(f"COMP {row['output']} {row['temp_c']}").split()
                accel_g, flags, temp_used_c = float(reply[0]), int(reply[1]), float(reply[2])
                expected = float(row["expected_accel_g"])
                self.assertLessEqual(abs(accel_g - expected), AGREEMENT_G, row)
                self.assertEqual(flags, int(row["expected_flags"]), row)
                self.assertEqual(temp_used_c, float(row["expected_temp_used_c"]), row)
                flagged += flags != 0
                if flags == 0:  # inside the range compensation recovers the true input
                    self.assertLessEqual(abs(accel_g - float(row["accel_true_g"])), AGREEMENT_G)
        self.assertGreater(flagged, 0, "the dataset must leave the calibrated range")
        self.assertLess(flagged, len(rows))

    def test_a_format2_unit_compensates_a_thermal_cycle_step_by_step_like_the_cpp_model(self):
        # GIVEN a format-2 blob (lag, hysteresis, rate term) and the C++ FirmwareCompensator's
        # expected time-series compensation of a simulated cycle read every 10 s
        json_path, blob_path = fx.make_blob(self.tmp.name, UNIT_SERIAL, name="v2", v2=True)
        series_path = os.path.join(self.tmp.name, "series.csv")
        r = fx.run([fx.BLOB_TOOL, "series", "--json", json_path, "--out", series_path])
        self.assertEqual(r.returncode, 0, r.stderr)
        # WHEN the loader writes it and the unit is given every reading with its time
        r = self.load(blob_path)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(series_path) as f:
            header = f.readline().strip().split(",")
            rows = [dict(zip(header, line.strip().split(","))) for line in f if line.strip()]
        self.assertGreater(len(rows), 1000)
        branches = set()
        with self.unit_session() as u:
            self.assertEqual(u.command("RESET"), "RESET")
            for row in rows:
                reply = u.command(f"STEP {row['time_s']} {row['output']} {row['case_temp_c']}").split()
                accel_g, flags, branch = float(reply[0]), int(reply[1]), int(reply[4])
                # THEN the unit (the C reference) agrees with the C++ model, branch and flags too
                self.assertLessEqual(abs(accel_g - float(row["expected_accel_g"])), AGREEMENT_G, row)
                self.assertEqual(flags, int(row["expected_flags"]), row)
                self.assertEqual(branch, int(row["expected_branch"]), row)
                branches.add(branch)
        self.assertEqual(branches, {-1, 0, 1}, "the cycle heats, soaks and cools")
        # the stateless COMP on this set says it ignores the format-2 terms (flag 4)
        with self.unit_session() as u:
            reply = u.command(f"COMP {rows[0]['output']} {rows[0]['case_temp_c']}").split()
            self.assertEqual(int(reply[1]) & 4, 4)

    def test_loader_reports_success_only_after_reading_the_blob_back(self):
        r = fx.run([fx.PYTHON, fx.LOADER, "--port", self.unit.port, "--blob", self.blob_path,
                    "--serial", UNIT_SERIAL, "--json"])
        self.assertEqual(r.returncode, 0, r.stderr)
        report = __import__("json").loads(r.stdout)
        crc = fx.ats_load.parse_blob(self.blob)["crc32"]
        self.assertEqual(report["crc32"], f"{crc:08X}")
        with self.unit_session() as u:
            self.assertEqual(u.command("READ"), f"{len(self.blob)} {self.blob.hex().upper()}")

    def test_damaged_blobs_are_refused_by_the_loader_before_anything_is_sent(self):
        for kind in ("corrupted", "truncated", "wrong_version", "bad_magic"):
            with self.subTest(kind=kind):
                data, reason = fx.damaged(self.blob, kind)
                r = self.load(self.write(kind + ".bin", data))
                self.assertEqual(r.returncode, 1, r.stderr)
                self.assertIn(reason, r.stderr)
                self.assertIn("nothing sent", r.stderr)
                self.assertEqual(len(r.stderr.strip().splitlines()), 1, "one clear line")
                self.assert_unit_holds_nothing()

    def test_blob_for_another_serial_is_refused_before_writing(self):
        _, other_path = fx.make_blob(self.tmp.name, "QA-2026-00999", name="other")
        r = self.load(other_path)
        self.assertEqual(r.returncode, 1)
        self.assertIn("'QA-2026-00999'", r.stderr)
        self.assertIn("refusing to write", r.stderr)
        self.assert_unit_holds_nothing()

    def test_unit_with_another_serial_than_requested_is_not_written(self):
        # The blob and --serial agree, but the unit on the port is a different one.
        _, other_path = fx.make_blob(self.tmp.name, "QA-2026-00999", name="other")
        r = self.load(other_path, serial="QA-2026-00999")
        self.assertEqual(r.returncode, 1)
        self.assertIn(f"unit reports serial '{UNIT_SERIAL}'", r.stderr)
        self.assertIn("nothing written", r.stderr)
        self.assert_unit_holds_nothing()

    def test_unit_rejects_damaged_blobs_with_the_c_reference_reason_and_keeps_the_old_set(self):
        r = self.load(self.blob_path)
        self.assertEqual(r.returncode, 0, r.stderr)
        good_crc = f"{fx.ats_load.parse_blob(self.blob)['crc32']:08X}"
        _, other_path = fx.make_blob(self.tmp.name, "QA-2026-00999", name="other")
        with open(other_path, "rb") as f:
            other = f.read()
        cases = [fx.damaged(self.blob, k) for k in
                 ("corrupted", "truncated", "wrong_version", "bad_magic")]
        cases.append((other, "SERIAL_MISMATCH"))
        with self.unit_session() as u:
            for data, reason in cases:
                with self.subTest(reason=reason):
                    self.assertEqual(u.command(f"LOAD {len(data)}"), f"READY {len(data)}")
                    with self.assertRaises(fx.ats_load.UnitError) as e:
                        u.command(data.hex())
                    self.assertEqual(e.exception.name, reason)
                    self.assertEqual(u.command("CRC?"), good_crc)

    def test_unknown_port_is_a_runtime_failure_with_the_port_named(self):
        r = fx.run([fx.PYTHON, fx.LOADER, "--port", "/dev/pts/nonexistent", "--blob",
                    self.blob_path, "--serial", UNIT_SERIAL])
        self.assertEqual(r.returncode, 3)
        self.assertIn("/dev/pts/nonexistent: cannot open", r.stderr)


if __name__ == "__main__":
    unittest.main()
