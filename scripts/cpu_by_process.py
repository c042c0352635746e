#!/usr/bin/env python3
"""Runs a command and reports the CPU seconds (user + sys) of its process tree
by program name, e.g. how much of `make demo` is fw_pty (simavr) and how much
the demo's own work (racs-simcell with racsd's cell, the robot client):

  scripts/cpu_by_process.py [--json FILE] -- scripts/demo.sh build

The tree is sampled from /proc every --every seconds (a process's last
fraction of a sample is missed); the total is the kernel's own (the reaped
tree's children times), so the unsampled remainder shows as "unaccounted"."""
import argparse
import json
import os
import subprocess
import sys
import time

TICK = os.sysconf("SC_CLK_TCK")


def stat(pid):
    """(ppid, name, cpu s) of a process, or None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            s = f.read()
    except OSError:
        return None
    name = s[s.index("(") + 1:s.rindex(")")]
    rest = s[s.rindex(")") + 2:].split()
    return int(rest[1]), name, (int(rest[11]) + int(rest[12])) / TICK


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--every", type=float, default=0.5, help="sampling period, s")
    ap.add_argument("--json", default="", help="also write the figures to this file")
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.cmd[1:] if a.cmd[:1] == ["--"] else a.cmd
    if not cmd:
        ap.error("no command")
    t0 = time.time()
    p = subprocess.Popen(cmd)
    last = {}                                   # pid -> (name, cpu s) last seen
    tree = {p.pid}
    while p.poll() is None:
        for d in os.listdir("/proc"):
            if d.isdigit():
                st = stat(int(d))
                if st and (int(d) in tree or st[0] in tree):
                    tree.add(int(d))
                    last[int(d)] = (st[1], st[2])
        time.sleep(a.every)
    rc = p.returncode
    by_name = {}
    for name, cpu in last.values():
        by_name[name] = round(by_name.get(name, 0) + cpu, 1)
    r = os.times()                              # the reaped tree's own total
    total = round(r.children_user + r.children_system, 1)
    out = {"cmd": " ".join(cmd), "rc": rc, "wall_s": round(time.time() - t0, 1), "cpu_s": total,
           "cpu_s_by_program": dict(sorted(by_name.items(), key=lambda kv: -kv[1])),
           "unaccounted_s": round(total - sum(by_name.values()), 1), "load": [round(x, 2) for x in os.getloadavg()]}
    print(json.dumps(out), file=sys.stderr)
    if a.json:
        with open(a.json, "a") as f:
            f.write(json.dumps(out) + "\n")
    sys.exit(rc)


main()
