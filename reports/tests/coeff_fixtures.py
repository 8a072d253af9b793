"""Shared helpers for the coefficient tests: paths, a coefficient set, blob damage, the emulated unit.

Lives in reports/tests/ (owned with the code it tests); tests/python/test_loader.py and
test_coeff_*.py put this folder on sys.path. Not a test module itself."""
import json
import os
import select
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

BIN_DIR = os.environ.get("ATS_BIN_DIR", "")
SOURCE_DIR = os.environ.get("ATS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(SOURCE_DIR, "reports", "loader"))
import ats_load  # noqa: E402  (path set just above)

BLOB_TOOL = os.path.join(BIN_DIR, "ats_blob_tool")
EMULATED_UNIT = os.path.join(BIN_DIR, "ats_emulated_unit")
LOADER = os.path.join(SOURCE_DIR, "reports", "loader", "ats_load.py")
PYTHON = "/usr/bin/python3"
UNIT_START_TIMEOUT_S = 5.0  # openpty + one printf; generous for a loaded 2-core machine
# Requirement: firmware compensation equals the station's C++ model within 1 µg.
AGREEMENT_G = 1e-6


def coefficient_set(serial):
    """An illustrative set (DOMAIN.md magnitudes) of orders 4/3, calibrated −40..+70 °C."""
    return {
        "format": "ats.coefficients", "format_version": 1,
        "device_serial": serial, "model": "QPA-14", "output_unit": "mA",
        "t_ref_c": 20.0, "cal_min_c": -40.0, "cal_max_c": 70.0,
        "bias_g": [1.2e-3, 18e-6, -4.0e-8, 2.0e-10],
        "k1_ref": 1.3125, "scale": [150e-6, -3.0e-7, 1.5e-9],
        "fit_id": 4242, "fit_guid": "5f0c9a7e-3b1d-4c2a-9e8f-1a2b3c4d5e6f",
        "created_utc": "2026-12-13T16:00:00Z",
    }


def coefficient_set_v2(serial):
    """coefficient_set(serial) as blob format 2: the element lags the case by 600 s, h = 12 µg on
    the heating / cooling branch, a rate term of 0.5 µg/(°C/min), the unit's rate estimate over
    120 s with a 0.05 °C/min deadband (DOMAIN.md magnitudes)."""
    s = coefficient_set(serial)
    s.update(format_version=2, tau_s=600.0, hysteresis_g=12e-6, rate_coeff_g_per_c_per_min=0.5e-6,
             rate_window_s=120.0, rate_deadband_c_per_min=0.05)
    return s


def run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, timeout=60, **kw)


def make_blob(tmpdir, serial, name="unit", v2=False):
    """Writes <name>.json (format 1, or 2 with `v2`) and, with ats_blob_tool, <name>.bin;
    returns (json_path, blob_path)."""
    json_path = os.path.join(tmpdir, name + ".json")
    blob_path = os.path.join(tmpdir, name + ".bin")
    with open(json_path, "w") as f:
        json.dump(coefficient_set_v2(serial) if v2 else coefficient_set(serial), f)
    r = run([BLOB_TOOL, "blob", "--json", json_path, "--out", blob_path])
    if r.returncode != 0:
        raise RuntimeError(f"ats_blob_tool blob failed: {r.stderr}")
    return json_path, blob_path


def fix_crc(blob):
    """Rewrites the trailing CRC-32 so damage placed before it reaches the later checks."""
    body = bytes(blob[:-4])
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def damaged(blob, kind):
    """A damaged copy of a valid blob, and the status name the C reference must give it."""
    b = bytearray(blob)
    if kind == "corrupted":
        b[190] ^= 0x10  # one bit of b_0
        return bytes(b), "CRC_MISMATCH"
    if kind == "truncated":
        return bytes(b[:-9]), "TRUNCATED"
    if kind == "wrong_version":
        b[4] = 3
        return fix_crc(b), "UNSUPPORTED_VERSION"
    if kind == "bad_magic":
        b[0:4] = b"ATSX"
        return bytes(b), "BAD_MAGIC"
    if kind == "created_year_23736":  # issue #14: a date no YYYY-MM-DD can print
        b[144:152] = (686_900_000_000).to_bytes(8, "little", signed=True)
        return fix_crc(b), "BAD_VALUE"
    raise ValueError(kind)


class EmulatedUnit:
    """ats_emulated_unit --serial SN as a context manager; .port is its pty path."""

    def __init__(self, serial):
        self.serial = serial
        self.proc = None
        self.port = None

    def __enter__(self):
        self.proc = subprocess.Popen([EMULATED_UNIT, "--serial", self.serial],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        ready, _, _ = select.select([self.proc.stdout], [], [], UNIT_START_TIMEOUT_S)
        if not ready:
            self.__exit__()
            raise RuntimeError("ats_emulated_unit printed no pty path")
        self.port = self.proc.stdout.readline().strip()
        if not self.port.startswith("/dev/"):
            self.__exit__()
            raise RuntimeError(f"ats_emulated_unit: unexpected first line {self.port!r}")
        return self

    def __exit__(self, *exc):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(timeout=5)
        if self.proc:
            self.proc.stdout.close()
            self.proc.stderr.close()


class BlobCase(unittest.TestCase):
    """Each test gets a temporary folder (self.tmp) holding a coefficient set for SERIAL
    (self.json_path) and its blob (self.blob_path, its bytes in self.blob); with WITH_UNIT, an
    emulated unit of that serial on a pty too (self.unit), stopped after the test."""
    SERIAL = "QA-2026-00417"
    WITH_UNIT = False

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        if self.WITH_UNIT:
            self.unit = EmulatedUnit(self.SERIAL).__enter__()
            self.addCleanup(self.unit.__exit__)
        self.json_path, self.blob_path = make_blob(self.tmp.name, self.SERIAL)
        with open(self.blob_path, "rb") as f:
            self.blob = f.read()
