#!/usr/bin/python3
"""ats_load — write an ATS coefficient blob to a unit over its serial service port and verify it.

Usage:
    /usr/bin/python3 reports/loader/ats_load.py --port /dev/ttyUSB0 --blob UNIT.bin --serial SN

Steps (docs/coefficients.md, "Loading a unit"):
  1. read and validate the blob (magic, version, size, CRC-32, fields) — nothing is sent if bad;
  2. refuse a blob whose device serial is not --serial — nothing is sent;
  3. open the port, ask the unit `ID?`, refuse if it is not --serial — nothing is written;
  4. `LOAD <len>`, then the blob as one line of hex;
  5. verify: `CRC?` equals the blob's CRC, `READ` returns the same bytes, which parse, and
     carry the expected serial. Only then report success.

With --db FILE (an ATS store, schema 6 or later: `ats db init --db FILE`), every attempt that
reached the unit is recorded in its firmware_loads table (docs/schema.md): unit serial, the
blob's CRC-32, the result (loaded / refused / failed) and its message, port, blob path, who
(--by, default the login name) and when (UTC). The store is checked before anything is sent.

Exit codes: 0 loaded and verified; 1 bad blob, wrong serial or verification failed;
2 usage; 3 port or protocol failure (cannot open, timeout, garbled reply), or the store
given with --db cannot be opened or written.
Only the standard library and pyserial (Debian python3-serial) are used.
"""
import argparse
import datetime
import json
import math
import os
import pwd
import sqlite3
import struct
import sys
import urllib.parse
import uuid
import zlib

FORMAT_VERSIONS = (1, 2)  # 1: K0, K1; 2: + lag, hysteresis, rate term, rate estimate
HEADER_BYTES = 184
V2_BLOCK_BYTES = 40  # format 2: tau_s, hysteresis_g, rate_coeff, rate_window_s, rate_deadband
CRC_BYTES = 4
MAX_BIAS = 8
MAX_SCALE = 8
MAX_CREATED_UNIX_S = 253402300799  # 9999-12-31T23:59:59Z (ats_coeff.h ATS_COEFF_MAX_CREATED_UNIX_S)
EXIT_OK, EXIT_BAD_INPUT, EXIT_USAGE, EXIT_RUNTIME = 0, 1, 2, 3


def blob_size(n_bias, n_scale, version=1):
    """Size in bytes of a blob of `version` with n_bias b_k and n_scale s_k."""
    return HEADER_BYTES + (V2_BLOCK_BYTES if version == 2 else 0) + 8 * (n_bias + n_scale) + CRC_BYTES


MIN_BLOB_BYTES = blob_size(1, 0)

# (name, offset, size) of the text fields, all NUL-terminated printable ASCII, zero-padded.
TEXT_FIELDS = (("device_serial", 16, 32), ("model", 48, 32), ("output_unit", 80, 8),
               ("fit_guid", 88, 48))


class BlobError(Exception):
    """A blob that must not be loaded. code: the C reference's status name (e.g. CRC_MISMATCH)."""

    def __init__(self, code, message):
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message


class UnitError(Exception):
    """The unit answered ERR <name> <text>."""

    def __init__(self, name, text):
        super().__init__(f"unit replied ERR {name} {text}")
        self.name = name
        self.text = text


class LinkError(Exception):
    """Port could not be used: open failure, timeout or a reply outside the protocol."""


def _text(blob, name, off, size, required):
    field = blob[off:off + size]
    end = field.find(b"\0")
    if end < 0 or any(field[end:]) or any(c < 0x20 or c > 0x7E for c in field[:end]) or \
            (required and end == 0):
        raise BlobError("BAD_STRING", f"{name} at offset {off}: expected printable ASCII, "
                        f"NUL-terminated within {size} bytes, zero-padded")
    return field[:end].decode("ascii")


def parse_blob(blob):
    """Validates a blob (format 1 or 2) in the order the C reference does; returns its fields.

    Raises BlobError(code, message) at the first failed check."""
    n = len(blob)
    if n < MIN_BLOB_BYTES:
        raise BlobError("TOO_SHORT", f"{n} bytes, at least {MIN_BLOB_BYTES} expected")
    if blob[0:4] != b"ATSC":
        raise BlobError("BAD_MAGIC", 'bytes 0..3 are not "ATSC" (not a coefficient blob)')
    version, n_bias, n_scale, total_len, reserved = struct.unpack_from("<HBBII", blob, 4)
    if version not in FORMAT_VERSIONS:
        raise BlobError("UNSUPPORTED_VERSION",
                        f"format version {version} at offset 4, expected 1 or 2")
    if not (1 <= n_bias <= MAX_BIAS) or n_scale > MAX_SCALE:
        raise BlobError("BAD_ORDER", f"n_bias {n_bias} (offset 6), n_scale {n_scale} (offset 7); "
                        "expected 1..8 and 0..8")
    if n < total_len:
        raise BlobError("TRUNCATED", f"{n} bytes, header declares {total_len}")
    if n > total_len:
        raise BlobError("TRAILING_BYTES", f"{n} bytes, header declares {total_len}")
    if total_len != blob_size(n_bias, n_scale, version):
        raise BlobError("SIZE_FIELD", f"total_len {total_len} (offset 8), expected "
                        f"{blob_size(n_bias, n_scale, version)} for format {version}, "
                        f"n_bias {n_bias}, n_scale {n_scale}")
    stored_crc, = struct.unpack_from("<I", blob, n - CRC_BYTES)
    computed_crc = zlib.crc32(blob[:n - CRC_BYTES]) & 0xFFFFFFFF
    if stored_crc != computed_crc:
        raise BlobError("CRC_MISMATCH", f"CRC-32 at offset {n - CRC_BYTES} is 0x{stored_crc:08X}, "
                        f"computed 0x{computed_crc:08X} (blob corrupted)")
    if reserved != 0:
        raise BlobError("RESERVED_NONZERO", "reserved field at offset 12 is not zero")
    out = {"format_version": version, "crc32": stored_crc, "size_bytes": n}
    for name, off, size in TEXT_FIELDS:
        out[name] = _text(blob, name, off, size, required=(name == "device_serial"))
    out["fit_id"], out["created_unix_s"] = struct.unpack_from("<Qq", blob, 136)
    t_ref, cal_min, cal_max, k1_ref = struct.unpack_from("<4d", blob, 152)
    v2_names = ("tau_s", "hysteresis_g", "rate_coeff_g_per_c_per_min", "rate_window_s",
                "rate_deadband_c_per_min")
    v2 = list(struct.unpack_from("<5d", blob, HEADER_BYTES)) if version == 2 else []
    coeffs = HEADER_BYTES + (V2_BLOCK_BYTES if version == 2 else 0)
    bias = list(struct.unpack_from(f"<{n_bias}d", blob, coeffs))
    scale = list(struct.unpack_from(f"<{n_scale}d", blob, coeffs + 8 * n_bias))
    names = ["t_ref_c", "cal_min_c", "cal_max_c", "k1_ref"] + list(v2_names[:len(v2)]) + \
        [f"bias_g[{k}]" for k in range(n_bias)] + [f"scale[{k}]" for k in range(n_scale)]
    for name, value in zip(names, [t_ref, cal_min, cal_max, k1_ref] + v2 + bias + scale):
        if not math.isfinite(value):
            raise BlobError("BAD_VALUE", f"{name}: must be a finite number")
    if not k1_ref > 0:
        raise BlobError("BAD_VALUE", "k1_ref: must be > 0 (output unit per g)")
    if not cal_min < cal_max:
        raise BlobError("BAD_VALUE", "cal_min_c/cal_max_c: expected cal_min_c < cal_max_c")
    if not 0 <= out["created_unix_s"] <= MAX_CREATED_UNIX_S:
        raise BlobError("BAD_VALUE", f"created_unix_s: {out['created_unix_s']} s is not a date in "
                        f"1970-01-01..9999-12-31 (expected 0..{MAX_CREATED_UNIX_S} s since 1970-01-01T00:00:00Z)")
    if v2 and not (v2[0] >= 0 and v2[3] > 0 and v2[4] >= 0):
        raise BlobError("BAD_VALUE", "tau_s must be >= 0, rate_window_s > 0 and "
                        "rate_deadband_c_per_min >= 0")
    out.update(t_ref_c=t_ref, cal_min_c=cal_min, cal_max_c=cal_max, k1_ref=k1_ref,
               bias_g=bias, scale=scale)
    out.update(zip(v2_names, v2))
    return out


class Unit:
    """A unit's coefficient service on a serial port (line-based ASCII, docs/coefficients.md).

    Owns the port, so it is not copyable (two owners would interleave commands on one line);
    use it as a context manager."""

    def __init__(self, port, baud=115200, timeout_s=3.0):
        import serial  # pyserial; imported here so parse_blob() works without it
        try:
            self._port = serial.Serial(port, baudrate=baud, timeout=timeout_s,
                                       write_timeout=timeout_s)
        except (serial.SerialException, OSError) as e:
            raise LinkError(f"{port}: cannot open: {e}") from e
        self._name = port
        self._port.reset_input_buffer()

    def __copy__(self):
        raise TypeError("Unit owns a serial port and cannot be copied")

    def __deepcopy__(self, memo):
        raise TypeError("Unit owns a serial port and cannot be copied")

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._port.close()

    def command(self, line):
        """Sends one command line; returns the text after "OK " (or "" for a bare OK).

        Raises UnitError on an ERR reply, LinkError on timeout or a reply outside the protocol."""
        self._port.write(line.encode("ascii") + b"\n")
        self._port.flush()
        raw = self._port.readline()
        if not raw.endswith(b"\n"):
            raise LinkError(f"{self._name}: no reply to {line.split(' ')[0]!r} within "
                            f"{self._port.timeout} s")
        reply = raw.decode("ascii", errors="replace").rstrip("\r\n")
        if reply == "OK" or reply.startswith("OK "):
            return reply[3:]
        if reply.startswith("ERR "):
            parts = reply[4:].split(" ", 1)
            raise UnitError(parts[0], parts[1] if len(parts) > 1 else "")
        raise LinkError(f"{self._name}: reply {reply[:60]!r} to {line.split(' ')[0]!r} "
                        "is neither OK nor ERR")


class VerifyError(Exception):
    """The unit took the blob but what it reports back is not what was sent."""


def load(unit, blob, serial):
    """Writes a validated blob to `unit` and verifies it; returns a report dict.

    Precondition: parse_blob(blob)["device_serial"] == serial (checked by main()).
    Raises UnitError (unit refused), VerifyError, LinkError."""
    unit_serial = unit.command("ID?")
    if unit_serial != serial:
        raise VerifyError(f"unit reports serial {unit_serial!r}, expected {serial!r}; "
                          "nothing written")
    expected_crc = parse_blob(blob)["crc32"]
    ready = unit.command(f"LOAD {len(blob)}")
    if ready != f"READY {len(blob)}":
        raise LinkError(f"LOAD: expected 'READY {len(blob)}', got {ready!r}")
    loaded = unit.command(blob.hex().upper())
    if loaded != f"LOADED {len(blob)} {expected_crc:08X}":
        raise VerifyError(f"LOAD: unit answered {loaded!r}, expected "
                          f"'LOADED {len(blob)} {expected_crc:08X}'")
    crc_text = unit.command("CRC?")
    if crc_text != f"{expected_crc:08X}":
        raise VerifyError(f"CRC?: unit reports {crc_text!r}, expected {expected_crc:08X}")
    read_text = unit.command("READ")
    length_text, _, hex_text = read_text.partition(" ")
    try:
        read_back = bytes.fromhex(hex_text)
    except ValueError as e:
        raise LinkError(f"READ: payload is not hex: {e}") from e
    if length_text != str(len(read_back)) or read_back != blob:
        raise VerifyError("READ: bytes read back differ from the blob sent")
    fields = parse_blob(read_back)
    if fields["device_serial"] != serial or fields["crc32"] != expected_crc:
        raise VerifyError("READ: blob read back has another serial or CRC")
    return {"status": "loaded", "serial": serial, "size_bytes": len(blob),
            "crc32": f"{expected_crc:08X}", "fit_id": fields["fit_id"],
            "fit_guid": fields["fit_guid"]}


class StoreError(Exception):
    """The store given with --db cannot be used."""


def login_name():
    """Who runs the loader: the session's login name, else the process's account (not $USER)."""
    try:
        return os.getlogin()
    except OSError:
        try:
            return pwd.getpwuid(os.geteuid()).pw_name
        except KeyError:
            return "unknown"


def open_store(path):
    """An existing ATS store holding firmware_loads (created by `ats`, never here)."""
    if not os.path.isfile(path):
        raise StoreError(f"{path}: no such database file (create it with `ats db init --db {path}`)")
    try:
        con = sqlite3.connect(f"file:{urllib.parse.quote(os.path.abspath(path))}?mode=rw", uri=True,
                              timeout=5.0)
        found = con.execute("SELECT count(*) FROM sqlite_master WHERE type = 'table' "
                            "AND name = 'firmware_loads'").fetchone()[0]
    except sqlite3.Error as e:
        raise StoreError(f"{path}: not an ATS store: {e}") from e
    if found != 1:
        con.close()
        raise StoreError(f"{path}: the store has no firmware_loads table (an older schema): "
                         f"`ats db init --db {path}` migrates it")
    return con


def record_load(con, serial, crc32, result, detail, port, blob_path, by):
    """One firmware_loads row (schema v6, docs/schema.md); returns its guid."""
    guid = str(uuid.uuid4())
    now = datetime.datetime.now(datetime.timezone.utc)
    loaded_at = now.strftime("%Y-%m-%dT%H:%M:%S.") + f"{now.microsecond // 1000:03d}Z"
    try:
        with con:
            con.execute("INSERT INTO firmware_loads(guid, device_serial, crc32, result, detail, port, "
                        "blob_path, loaded_by, loaded_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                        (guid, serial, crc32, result, detail, port, os.path.abspath(blob_path), by,
                         loaded_at))
    except sqlite3.Error as e:
        raise StoreError(f"cannot record the load: {e}") from e
    return guid


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="ats_load", description="Write an ATS coefficient blob to a unit and verify it "
        "(docs/coefficients.md).")
    ap.add_argument("--port", required=True, help="serial device of the unit, e.g. /dev/ttyUSB0")
    ap.add_argument("--blob", required=True, help="coefficient blob (.bin), format 1 or 2")
    ap.add_argument("--serial", required=True, help="serial number the unit must have")
    ap.add_argument("--baud", type=int, default=115200, help="baud rate (default 115200)")
    ap.add_argument("--timeout-s", type=float, default=3.0, help="per-reply timeout, s")
    ap.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
    ap.add_argument("--db", help="ATS store (SQLite) in which every load is recorded (firmware_loads)")
    ap.add_argument("--by", help="who loads (default: the login name)")
    args = ap.parse_args(argv)
    by = args.by if args.by else login_name()

    def fail(code, message):
        print(f"ats_load: {message}", file=sys.stderr)
        return code

    try:
        with open(args.blob, "rb") as f:
            blob = f.read()
    except OSError as e:
        return fail(EXIT_BAD_INPUT, f"{args.blob}: cannot read: {e.strerror}")
    try:
        fields = parse_blob(blob)
    except BlobError as e:
        return fail(EXIT_BAD_INPUT, f"{args.blob}: blob rejected, nothing sent: {e}")
    if fields["device_serial"] != args.serial:
        return fail(EXIT_BAD_INPUT, f"{args.blob}: blob is for serial "
                    f"{fields['device_serial']!r}, not {args.serial!r}; refusing to write")
    store = None
    if args.db:
        try:
            store = open_store(args.db)
        except StoreError as e:
            return fail(EXIT_RUNTIME, f"--db {e}; nothing sent")

    def outcome(code, result, message):
        """Record the attempt (with --db), then print `message` when it failed."""
        if store is not None:
            try:
                record_load(store, args.serial, fields["crc32"], result,
                            "" if result == "loaded" else message, args.port, args.blob, by)
            except StoreError as e:
                return fail(EXIT_RUNTIME, f"--db {args.db}: {e}" +
                            ("; the unit IS loaded and verified" if result == "loaded" else ""))
        return code if result == "loaded" else fail(code, message)

    try:
        with Unit(args.port, args.baud, args.timeout_s) as unit:
            report = load(unit, blob, args.serial)
    except UnitError as e:
        return outcome(EXIT_BAD_INPUT, "refused", f"{args.port}: unit refused the blob: {e.name}: {e.text}")
    except VerifyError as e:
        return outcome(EXIT_BAD_INPUT, "failed", f"{args.port}: verification failed: {e}")
    except LinkError as e:
        return outcome(EXIT_RUNTIME, "failed", str(e))
    report["by"] = by
    if outcome(EXIT_OK, "loaded", "") != EXIT_OK:
        return EXIT_RUNTIME
    if args.json:
        print(json.dumps(report))
    else:
        print(f"ats_load: loaded {report['size_bytes']} bytes to {args.serial} on {args.port}, "
              f"CRC-32 0x{report['crc32']} verified (read back identical)")
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
