"""The three blob readers agree: the loader's Python parser and the C++ decoder (ats_blob_tool json)
accept a good blob with the same fields and reject each damaged one with the same reason; the C
header export compiles as strict C99 and, through the C reference, compensates like the C++ model."""
import json
import os
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.join(os.environ.get("ATS_SOURCE_DIR", os.path.join(
    os.path.dirname(__file__), "..", "..")), "reports", "tests"))
import coeff_fixtures as fx  # noqa: E402

AGREEMENT_G = fx.AGREEMENT_G
SERIAL = fx.BlobCase.SERIAL


class CoeffBlobReadersTest(fx.BlobCase):
    def test_python_parser_reads_the_fields_the_cpp_encoder_wrote(self):
        fields = fx.ats_load.parse_blob(self.blob)
        expected = fx.coefficient_set(SERIAL)
        for key in ("device_serial", "model", "output_unit", "t_ref_c", "cal_min_c", "cal_max_c",
                    "bias_g", "k1_ref", "scale", "fit_id", "fit_guid"):
            self.assertEqual(fields[key], expected[key], key)
        self.assertEqual(fields["created_unix_s"], 1797177600)
        self.assertEqual(fields["size_bytes"], fx.ats_load.blob_size(4, 3))

    def test_python_parser_reads_a_format2_blob_as_the_cpp_encoder_wrote_it(self):
        _, blob_path = fx.make_blob(self.tmp.name, SERIAL, name="v2", v2=True)
        with open(blob_path, "rb") as f:
            blob = f.read()
        fields = fx.ats_load.parse_blob(blob)
        expected = fx.coefficient_set_v2(SERIAL)
        for key in ("tau_s", "hysteresis_g", "rate_coeff_g_per_c_per_min", "rate_window_s",
                    "rate_deadband_c_per_min", "bias_g", "scale", "k1_ref"):
            self.assertEqual(fields[key], expected[key], key)
        self.assertEqual(fields["format_version"], 2)
        self.assertEqual(fields["size_bytes"], fx.ats_load.blob_size(4, 3, 2))
        r = fx.run([fx.BLOB_TOOL, "json", "--blob", blob_path])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout), expected)

    def test_cpp_decoder_turns_the_blob_back_into_the_same_json(self):
        r = fx.run([fx.BLOB_TOOL, "json", "--blob", self.blob_path])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout), fx.coefficient_set(SERIAL))

    def test_damaged_blobs_are_rejected_with_the_same_reason_by_python_and_cpp(self):
        for kind in ("corrupted", "truncated", "wrong_version", "bad_magic", "created_year_23736"):
            with self.subTest(kind=kind):
                data, reason = fx.damaged(self.blob, kind)
                with self.assertRaises(fx.ats_load.BlobError) as e:
                    fx.ats_load.parse_blob(data)
                self.assertEqual(e.exception.code, reason)
                path = os.path.join(self.tmp.name, kind + ".bin")
                with open(path, "wb") as f:
                    f.write(data)
                r = fx.run([fx.BLOB_TOOL, "json", "--blob", path])
                self.assertEqual(r.returncode, 1)
                self.assertIn(f"[{reason}]", r.stderr)
                self.assertIn(path, r.stderr)

    def test_bad_json_set_is_refused_with_the_file_and_key_named(self):
        doc = fx.coefficient_set(SERIAL)
        doc["k1_ref"] = "1.3"
        path = os.path.join(self.tmp.name, "bad.json")
        with open(path, "w") as f:
            json.dump(doc, f)
        r = fx.run([fx.BLOB_TOOL, "blob", "--json", path, "--out", path + ".bin"])
        self.assertEqual(r.returncode, 1)
        self.assertIn(f'{path}: "k1_ref": expected a number', r.stderr)
        self.assertFalse(os.path.exists(path + ".bin"))

    def test_c_header_compiles_as_strict_c99_and_compensates_like_the_cpp_model(self):
        # GIVEN the header export and the C++ model's expected compensation of a grid
        header = os.path.join(self.tmp.name, "unit_coeffs.h")
        grid = os.path.join(self.tmp.name, "grid.csv")
        r = fx.run([fx.BLOB_TOOL, "header", "--json", self.json_path, "--out", header])
        self.assertEqual(r.returncode, 0, r.stderr)
        r = fx.run([fx.BLOB_TOOL, "grid", "--json", self.json_path, "--out", grid,
                    "--step-c", "10"])
        self.assertEqual(r.returncode, 0, r.stderr)
        # WHEN a firmware-like C99 program includes it and compensates through the C reference
        main_c = os.path.join(self.tmp.name, "main.c")
        with open(main_c, "w") as f:
            f.write(FIRMWARE_MAIN)
        exe = os.path.join(self.tmp.name, "fw")
        fw_dir = os.path.join(fx.SOURCE_DIR, "reports", "firmware")
        r = fx.run(["cc", "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror",
                    "-I", fw_dir, "-I", self.tmp.name, main_c,
                    os.path.join(fw_dir, "ats_coeff.c"), "-o", exe])
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(grid) as f:
            next(f)
            rows = [line.strip().split(",") for line in f if line.strip()]
        stdin = "".join(f"{row[2]} {row[0]}\n" for row in rows)
        r = subprocess.run([exe], input=stdin, capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 0, r.stderr)
        # THEN every compensated reading matches the C++ model, flags included
        out = r.stdout.splitlines()
        self.assertEqual(len(out), len(rows))
        for row, line in zip(rows, out):
            accel_g, flags = line.split()
            self.assertLessEqual(abs(float(accel_g) - float(row[3])), AGREEMENT_G, row)
            self.assertEqual(int(flags), int(row[4]), row)


# Parses the header's blob with the header's own serial, checks the macros agree with it, then
# compensates "<output> <temp_c>" lines from stdin.
FIRMWARE_MAIN = r"""
#include <stdio.h>
#include "ats_coeff.h"
#include "unit_coeffs.h"

int main(void) {
  ats_coeff_set set;
  ats_comp_result r;
  double output, temp_c;
  ats_coeff_status st = ats_coeff_parse(ats_coeff_blob, ATS_COEFF_BLOB_LEN,
                                        ATS_COEFF_DEVICE_SERIAL, &set);
  if (st != ATS_COEFF_OK) { fprintf(stderr, "%s\n", ats_coeff_strerror(st)); return 1; }
  if (set.k1_ref != ATS_COEFF_K1_REF || set.bias_g[1] != ats_coeff_bias_g[1] ||
      set.scale[0] != ats_coeff_scale[0] || set.cal_min_c != ATS_COEFF_CAL_MIN_C ||
      set.n_bias != ATS_COEFF_N_BIAS || set.fit_id != ATS_COEFF_FIT_ID) {
    fprintf(stderr, "macros disagree with the blob\n");
    return 1;
  }
  while (scanf("%lf %lf", &output, &temp_c) == 2) {
    st = ats_coeff_compensate(&set, output, temp_c, &r);
    if (st != ATS_COEFF_OK) { fprintf(stderr, "%s\n", ats_coeff_strerror(st)); return 1; }
    printf("%.17g %u\n", r.accel_g, r.flags);
  }
  return 0;
}
"""

if __name__ == "__main__":
    unittest.main()
