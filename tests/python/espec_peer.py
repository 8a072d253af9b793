#!/usr/bin/python3
"""espec_peer.py — an ESPEC-P-300-like chamber controller that ATS did not write:
pyserial on one end of a socat pseudo-terminal pair, answering the ESPEC ASCII
command set in its own formatting, for testing ATS's ESPEC driver against a
foreign peer (docs/chamber-protocols.md).

  --dir DIR           socat makes DIR/peer (the peer's end, opened with pyserial)
                      and DIR/chamber (the station's end)
  --setpoint C        setpoint held at start, °C (air starts there too)
  --mode WORD         CONSTANT | STANDBY | OFF at start
  --not-ready-every N answer "NA:DATA NOT READY" to every Nth query (0 = never)
  --fahrenheit        misconfigured: the controller is set to °F (every temperature
                      it reports or takes is in °F)
  --ignore-setpoint   misconfigured: answers "OK: TEMP,S…" but keeps its setpoint
  --time-scale N      the peer's simulated time runs N × wall time (air → SP, tau 60 s)
  --log FILE          every set command received, one JSON line
                      {"t_s", "command", "setpoint_c", "mode"} (what it then holds)

Formatting (not ATS's simulator's): TEMP? "+023.40,+025.00,+180.00,-070.00";
set replies "OK: TEMP,S25.0" / "OK: MODE,CONSTANT" (no space after the comma);
MON? "+023.40,000,CONSTANT,0"; unknown commands "NA:COMMAND ERR"; CR LF.
SIGUSR1: someone at the front panel switches the controller to STANDBY.
On start one JSON line {"type": "peer_ready", "device": DIR/chamber} on stdout.
"""
import argparse
import ctypes
import json
import os
import signal
import subprocess
import sys
import threading
import time

import serial

UPPER_C, LOWER_C = 180.0, -70.0


class Controller:
    def __init__(self, a):
        self.lock = threading.Lock()
        self.a = a
        self.sp_c = a.setpoint
        self.air_c = a.setpoint
        self.mode = a.mode
        self.queries = 0
        self.t0 = time.monotonic()
        self.last = self.t0
        self.log = open(a.log, "a", buffering=1) if a.log else None

    def t_s(self):
        return (time.monotonic() - self.t0) * self.a.time_scale

    def advance(self):
        now = time.monotonic()
        dt = (now - self.last) * self.a.time_scale
        self.last = now
        target = self.sp_c if self.mode == "CONSTANT" else 22.0
        tau = 60.0 if self.mode == "CONSTANT" else 1800.0
        self.air_c += (target - self.air_c) * min(1.0, dt / tau)

    def out(self, c):
        """A temperature as the controller reports it (°F when misconfigured)."""
        return c * 9.0 / 5.0 + 32.0 if self.a.fahrenheit else c

    def into(self, v):
        return (v - 32.0) * 5.0 / 9.0 if self.a.fahrenheit else v

    def record(self, command):
        if self.log:
            self.log.write(json.dumps({"t_s": self.t_s(), "command": command, "setpoint_c": self.sp_c,
                                       "mode": self.mode}) + "\n")

    def answer(self, line):
        with self.lock:
            self.advance()
            cmd = line.strip()
            if cmd.endswith("?"):
                self.queries += 1
                n = self.a.not_ready_every
                if n and self.queries % n == 0:
                    return "NA:DATA NOT READY"
            if cmd == "ROM?":
                return "P-300 Ver 2.10 (foreign peer)"
            if cmd == "TEMP?":
                vals = [self.out(self.air_c), self.out(self.sp_c), self.out(UPPER_C), self.out(LOWER_C)]
                return ",".join("%+07.2f" % v for v in vals)
            if cmd == "MODE?":
                return self.mode
            if cmd == "MON?":
                return "%+07.2f,000,%s,0" % (self.out(self.air_c), self.mode)
            if cmd == "ALARM?":
                return "0"
            head, _, arg = cmd.partition(",")
            head, arg = head.strip(), arg.strip()
            if head == "TEMP" and arg.startswith("S"):
                try:
                    v = self.into(float(arg[1:]))
                except ValueError:
                    return "NA:PARAMETER ERR"
                if not (LOWER_C <= v <= UPPER_C):
                    return "NA:DATA OUT OF RANGE"
                if not self.a.ignore_setpoint:
                    self.sp_c = v
                self.record(cmd)
                return "OK: TEMP,S%.1f" % self.out(v)
            if head == "MODE" and arg in ("CONSTANT", "STANDBY", "OFF"):
                self.mode = arg
                self.record(cmd)
                return "OK: MODE," + arg
            return "NA:COMMAND ERR"

    def panel_standby(self, *_):
        with self.lock:
            self.mode = "STANDBY"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--setpoint", type=float, default=20.0)
    ap.add_argument("--mode", default="STANDBY", choices=["CONSTANT", "STANDBY", "OFF"])
    ap.add_argument("--not-ready-every", type=int, default=0)
    ap.add_argument("--fahrenheit", action="store_true")
    ap.add_argument("--ignore-setpoint", action="store_true")
    ap.add_argument("--time-scale", type=float, default=1.0)
    ap.add_argument("--log", default="")
    a = ap.parse_args()

    peer_end, station_end = os.path.join(a.dir, "peer"), os.path.join(a.dir, "chamber")
    def die_with_parent():  # socat ends with the peer, even when the peer is killed
        ctypes.CDLL("libc.so.6").prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG

    socat = subprocess.Popen(["socat", "pty,raw,echo=0,link=" + peer_end, "pty,raw,echo=0,link=" + station_end],
                             stderr=subprocess.DEVNULL, preexec_fn=die_with_parent)
    for _ in range(500):
        if os.path.exists(peer_end) and os.path.exists(station_end):
            break
        time.sleep(0.01)
    else:
        sys.exit("socat did not make the pty pair")

    ctl = Controller(a)
    signal.signal(signal.SIGUSR1, ctl.panel_standby)

    def stop(*_):
        socat.terminate()
        sys.exit(0)

    signal.signal(signal.SIGTERM, stop)
    port = serial.Serial(peer_end, 9600, timeout=0.2)
    print(json.dumps({"type": "peer_ready", "device": station_end}), flush=True)
    buf = b""
    while True:
        chunk = port.read(1)  # returns at the first byte (or after the 0.2 s timeout)
        if chunk and port.in_waiting:
            chunk += port.read(port.in_waiting)
        if not chunk:
            if socat.poll() is not None:
                sys.exit("socat ended")
            continue
        buf += chunk
        while b"\n" in buf:
            raw, buf = buf.split(b"\n", 1)
            reply = ctl.answer(raw.decode("ascii", "replace").rstrip("\r"))
            port.write(reply.encode("ascii") + b"\r\n")


if __name__ == "__main__":
    main()
