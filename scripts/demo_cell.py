#!/usr/bin/env python3
"""Fallback demo: racsd on its built-in simulated rig, driven over TCP by a
robot client through the §5.1 handshake (NGA, SGA, PACK, PLACE) for a number
of nuggets. Writes summary.json into --out and prints what it did.

    python scripts/demo_cell.py --racsd build/bin/racsd --out demo-out --nuggets 30
"""
import argparse
import json
import re
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path


def fields(line):
    return dict(kv.split("=", 1) for kv in line.split() if "=" in kv)


class Robot:
    """The robot controller's side of docs/robot-protocol.md."""

    def __init__(self, port):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=60)
        self.buf = b""
        hello = self.line()
        if not hello.startswith("HELLO racsd"):
            raise RuntimeError(f"unexpected greeting {hello!r}")

    def line(self):
        while b"\n" not in self.buf:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("racsd closed the connection")
            self.buf += chunk
        text, self.buf = self.buf.split(b"\n", 1)
        return text.decode()

    def cmd(self, text):
        self.sock.sendall((text + "\n").encode())
        reply = self.line()
        while reply.startswith("NOTICE"):
            reply = self.line()
        return reply

    def job(self, text):
        ack = self.cmd(text)
        if not ack.startswith("ACK"):
            raise RuntimeError(f"{text}: {ack}")
        return self.cmd_wait()

    def cmd_wait(self):
        reply = self.line()
        while reply.startswith("NOTICE"):
            reply = self.line()
        return reply


def bar(i, n, width=30):
    k = int(width * i / n)
    return "[" + "#" * k + "." * (width - k) + f"] {i}/{n}"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--racsd", default="build/bin/racsd")
    p.add_argument("--out", default="demo-out")
    p.add_argument("--nuggets", type=int, default=30)
    a = p.parse_args()
    out = Path(a.out)
    run = out / "run"
    out.mkdir(parents=True, exist_ok=True)
    if run.exists():
        subprocess.run(["rm", "-rf", str(run)], check=True)
    d = subprocess.Popen([a.racsd, "-p", "0", "-r", str(run), "-l", "warn"], stdout=subprocess.PIPE, text=True)
    try:
        m = re.search(r"listening on 127\.0\.0\.1:(\d+)", d.stdout.readline())
        if not m:
            raise RuntimeError("racsd did not start")
        robot = Robot(int(m.group(1)))
        placed, rejected, cycle_s = 0, 0, []
        for i in range(a.nuggets):
            t0 = time.perf_counter()
            for req in ("NGA speed=30", "SGA", "PACK"):
                done = robot.job(req)
                if not done.startswith("DONE"):
                    raise RuntimeError(f"{req}: {done}")
            if fields(done).get("result") == "place":
                pl = robot.cmd("PLACE")
                if not pl.startswith("PLACEMENT"):
                    raise RuntimeError(pl)
                placed += 1
            else:
                rejected += 1
                robot.cmd("BULK_DONE")
            cycle_s.append(time.perf_counter() - t0)
            print("\r" + bar(i + 1, a.nuggets) + f"  placed {placed} rejected {rejected}", end="", flush=True)
        print()
        status = fields(robot.cmd("STATUS"))
    finally:
        d.terminate()
        d.wait(10)
    summary = {"nuggets_placed": placed, "nuggets_rejected": rejected, "crucible_in": 18,
               "cycle_s_median": statistics.median(cycle_s), "racsd_status": status, "run_dir": str(run)}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"racsd (simulated rig) charged {placed} nuggets, rejected {rejected}; "
          f"median cycle {summary['cycle_s_median'] * 1e3:.0f} ms (NGA scan, SGA scan, planning, placement)")
    print(f"every scan, plan and placement is in {run}; summary in {out / 'summary.json'}")


if __name__ == "__main__":
    sys.exit(main())
