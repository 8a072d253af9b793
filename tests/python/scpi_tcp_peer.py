#!/usr/bin/python3
"""scpi_tcp_peer.py — a SCPI scanner on a raw TCP socket, written apart from ATS.

Serves, with Python's socketserver (one thread per connection), the subset of
a LAN DAQ's command set the station sends (*IDN?, *CLS, CONF:VOLT:DC, CONF:TEMP,
SENS:...:NPLC, ROUT:SCAN, READ?, SYST:ERR?) in its own way, not the rig's:
  - every reply ends "\\r\\n" and leaves in several TCP segments (the first few
    bytes, a pause, the rest), so a reader must put a line back together;
  - READ? answers after --read-delay-ms (an instrument integrating);
  - commands may come several to a segment; an unknown header gets no reply and
    queues -113,"Undefined header", as an instrument does;
  - with --hangup-after-reads N it closes the connection right after the N-th
    READ? of a connection arrives (no reply), as an instrument rebooting would;
    it goes on accepting new connections.
Readings: volts channel c reads c / 1000 V (101 -> 0.101), a temperature
channel 20 + (c mod 100) / 10 degC (103 -> 20.3).

Prints one JSON line {"type":"peer_ready","port":N} once it listens on
127.0.0.1:N (--port 0: a free port), then serves until killed.
"""
import argparse
import json
import re
import socket
import socketserver
import sys
import threading
import time

ARGS = None
IDENTITY = "KEYSIGHT-PEER,DAQ970A,MY00000019,A.03.02-02.40-03.15-00.52-02-01"


def channels(text):
    """'(@101,103:105)' -> [101, 103, 104, 105]"""
    m = re.search(r"\(@([0-9,:]+)\)", text)
    if not m:
        return None
    out = []
    for part in m.group(1).split(","):
        if ":" in part:
            a, b = part.split(":")
            out.extend(range(int(a), int(b) + 1))
        else:
            out.append(int(part))
    return out


class Handler(socketserver.BaseRequestHandler):
    def setup(self):
        self.request.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.temp = set()
        self.scan = []
        self.errors = []
        self.reads = 0

    def reply(self, text):
        data = (text + "\r\n").encode()
        cut = min(3, len(data) - 1)
        self.request.sendall(data[:cut])  # a segment of its own (TCP_NODELAY) ...
        time.sleep(0.02)
        self.request.sendall(data[cut:])  # ... and the rest later

    def handle(self):
        pending = b""
        while True:
            try:
                chunk = self.request.recv(4096)
            except ConnectionError:
                return
            if not chunk:
                return
            pending += chunk
            while b"\n" in pending:
                raw, pending = pending.split(b"\n", 1)
                if not self.command(raw.decode(errors="replace").strip()):
                    self.request.close()
                    return

    def command(self, line):
        """Handle one line; False: hang up now."""
        head = line.split(" ", 1)[0].upper()
        if head == "*IDN?":
            self.reply(IDENTITY)
        elif head == "*CLS":
            self.errors.clear()
        elif head == "SYST:ERR?":
            self.reply(self.errors.pop(0) if self.errors else '+0,"No error"')
        elif head in ("CONF:VOLT:DC", "CONF:TEMP"):
            chs = channels(line) or []
            if head == "CONF:TEMP":
                self.temp.update(chs)
            else:
                self.temp.difference_update(chs)
        elif head in ("SENS:VOLT:DC:NPLC", "SENS:TEMP:NPLC"):
            pass
        elif head == "ROUT:SCAN":
            self.scan = sorted(channels(line) or [])
        elif head == "READ?":
            self.reads += 1
            if ARGS.hangup_after_reads and self.reads >= ARGS.hangup_after_reads:
                return False
            time.sleep(ARGS.read_delay_ms / 1000.0)
            values = [20 + (c % 100) / 10 if c in self.temp else c / 1000 for c in self.scan]
            self.reply(",".join("%+.8E" % v for v in values))
        else:
            self.errors.append('-113,"Undefined header"')
        return True


class Server(socketserver.ThreadingTCPServer):
    allow_reuse_address = True
    daemon_threads = True


def main():
    global ARGS
    p = argparse.ArgumentParser()
    p.add_argument("--port", type=int, default=0)
    p.add_argument("--read-delay-ms", type=int, default=150)
    p.add_argument("--hangup-after-reads", type=int, default=0)
    ARGS = p.parse_args()
    server = Server(("127.0.0.1", ARGS.port), Handler)
    print(json.dumps({"type": "peer_ready", "port": server.server_address[1]}), flush=True)
    server.serve_forever()


if __name__ == "__main__":
    sys.exit(main())
