#!/usr/bin/python3
"""f4t_peer.py — a Watlow-F4T-like chamber controller on pymodbus: a Modbus TCP
stack, word order and mode register set that ATS did not write, for testing
ATS's chamber driver against a foreign peer (docs/thermal-control.md).

Registers (0-based holding addresses, as in thermal/register-maps/watlow-f4t.toml):
  2820-2821  air temperature PV, IEEE float, in the peer's word order
  2782-2783  closed-loop setpoint, IEEE float, in the peer's word order; the
             peer clamps what it decodes to its SP limits -100..+200 °C, as
             the F4T does
  2730       control mode: 10 = Auto (loop running), 62 = Off
The peer's word order is `--word-order low-high` (the F4T default, ATS map
word_order = "little") or `high-low` ("big").

A private block for the test harness (not ATS's simulator control block):
  6000-6001  W: advance the peer's simulated time by N ms (uint32, high word first)
  6002-6003  R: simulated time, ms
  6004-6005  R: fixture temperature, float, high word first (the rig's fixture
             probe: an instrument, not a controller register)
  6006       R/W: front panel: 0 normal, 1 loop switched Off now (a remote mode
             write restores it), 2 Off and remote mode writes ignored (panel lock)
  6007       R: number of setpoint writes received

Physics (simulated time): air → setpoint with tau 60 s while in Auto, → ambient
+22 °C with tau 1800 s while Off; fixture → air with tau 600 s. With
--time-scale N the peer's time also runs at N × wall time.

Every write to the setpoint or mode register is appended to --log as one JSON
line {"t_s", "register", "words", "value"} (value = what the peer decoded and
holds). On start one JSON line {"type": "peer_ready", "port": P} goes to stdout.
"""
import argparse
import asyncio
import json
import logging
import math
import struct
import sys
import threading
import time

from pymodbus.datastore import ModbusServerContext, ModbusSlaveContext, ModbusSparseDataBlock
from pymodbus.server.async_io import ModbusTcpServer

PV, SP, MODE = 2820, 2782, 2730
AUTO, OFF = 10, 62
ADV, SIMT, FIX, PANEL, NWRITES = 6000, 6002, 6004, 6006, 6007
SP_MIN, SP_MAX = -100.0, 200.0
AMBIENT_C = 22.0


def float_words(value, high_low):
    hi, lo = struct.unpack(">HH", struct.pack(">f", value))
    return [hi, lo] if high_low else [lo, hi]


def words_float(words, high_low):
    hi, lo = (words[0], words[1]) if high_low else (words[1], words[0])
    return struct.unpack(">f", struct.pack(">HH", hi, lo))[0]


class Controller:
    """State and physics, guarded by one lock (pymodbus' loop and the ticker thread)."""

    def __init__(self, high_low, air_c, sp_c, mode, log_path):
        self.lock = threading.Lock()
        self.high_low = high_low
        self.t_s = 0.0
        self.air_c = air_c
        self.fixture_c = air_c
        self.sp_c = sp_c
        self.mode = mode
        self.panel = 0
        self.writes = 0
        self.log = open(log_path, "a", buffering=1) if log_path else None

    def advance(self, dt_s):
        step = 0.5
        while dt_s > 1e-9:
            h = min(step, dt_s)
            target, tau = (self.sp_c, 60.0) if self.mode == AUTO else (AMBIENT_C, 1800.0)
            self.air_c += (target - self.air_c) * h / tau
            self.fixture_c += (self.air_c - self.fixture_c) * h / 600.0
            self.t_s += h
            dt_s -= h

    def record(self, register, words, value):
        if self.log:
            self.log.write(json.dumps({"t_s": self.t_s, "register": register, "words": words, "value": value}) + "\n")


class Registers(ModbusSparseDataBlock):
    def __init__(self, ctl):
        self.ctl = ctl
        addresses = [PV, PV + 1, SP, SP + 1, MODE] + list(range(ADV, NWRITES + 1))
        super().__init__({a: 0 for a in addresses})

    def getValues(self, address, count=1):  # noqa: N802 (pymodbus API)
        c = self.ctl
        with c.lock:
            regs = dict(self.values)
            regs[PV], regs[PV + 1] = float_words(c.air_c, c.high_low)
            regs[SP], regs[SP + 1] = float_words(c.sp_c, c.high_low)
            regs[MODE] = c.mode
            ms = int(round(c.t_s * 1000)) & 0xFFFFFFFF
            regs[SIMT], regs[SIMT + 1] = ms >> 16, ms & 0xFFFF
            regs[FIX], regs[FIX + 1] = float_words(c.fixture_c, True)
            regs[PANEL] = c.panel
            regs[NWRITES] = c.writes & 0xFFFF
            return [regs[a] for a in range(address, address + count)]

    def setValues(self, address, values, use_as_default=False):  # noqa: N802 (pymodbus API)
        c = self.ctl
        with c.lock:
            for i, v in enumerate(values):
                self.values[address + i] = v
            touched = set(range(address, address + len(values)))
            if touched & {SP, SP + 1}:
                words = [self.values[SP], self.values[SP + 1]]
                decoded = words_float(words, c.high_low)
                held = decoded if math.isfinite(decoded) else c.sp_c
                c.sp_c = min(max(held, SP_MIN), SP_MAX)
                c.writes += 1
                c.record("setpoint", words, c.sp_c)
            if MODE in touched:
                requested = self.values[MODE]
                if c.panel != 2 and requested in (AUTO, OFF):
                    c.mode = requested
                c.record("mode", [requested], c.mode)
            if touched & {ADV, ADV + 1} and address == ADV and len(values) >= 2:
                c.advance(((values[0] << 16) | values[1]) / 1000.0)
            if PANEL in touched:
                c.panel = self.values[PANEL]
                if c.panel in (1, 2):
                    c.mode = OFF


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--word-order", choices=["low-high", "high-low"], default="low-high")
    ap.add_argument("--port", type=int, default=0)
    ap.add_argument("--air", type=float, default=20.0, help="initial air and fixture temperature, °C")
    ap.add_argument("--setpoint", type=float, default=20.0, help="setpoint held at start, °C")
    ap.add_argument("--mode", type=int, default=AUTO, help="mode at start (10 Auto, 62 Off)")
    ap.add_argument("--time-scale", type=float, default=0.0, help="also advance N simulated s per wall s")
    ap.add_argument("--log", default="", help="JSON lines of every setpoint / mode write")
    a = ap.parse_args()
    logging.basicConfig(level=logging.CRITICAL)
    logging.getLogger("pymodbus").setLevel(logging.CRITICAL)
    ctl = Controller(a.word_order == "high-low", a.air, a.setpoint, a.mode, a.log)
    context = ModbusServerContext(slaves=ModbusSlaveContext(hr=Registers(ctl), zero_mode=True), single=True)

    async def run():
        server = ModbusTcpServer(context, address=("127.0.0.1", a.port), allow_reuse_address=True)
        task = asyncio.create_task(server.serve_forever())
        await server.serving
        port = server.server.sockets[0].getsockname()[1]
        print(json.dumps({"type": "peer_ready", "port": port}), flush=True)
        if a.time_scale > 0:
            last = time.monotonic()
            while True:
                await asyncio.sleep(0.02)
                now = time.monotonic()
                with ctl.lock:
                    ctl.advance((now - last) * a.time_scale)
                last = now
        await task

    try:
        asyncio.run(run())
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
