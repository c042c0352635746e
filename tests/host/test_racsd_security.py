"""The robot port's guard (issue 10, docs/security.md), over TCP on 127.0.0.1
only: the default bind is loopback; a non-loopback bind without a token is
refused at start; with auth_token set, an unauthenticated client can only
PING and QUIT -- it cannot scan, plan or move the robot -- three wrong
tokens or no AUTH in time close it; lines and clients are bounded; the
secret is never printed."""
import socket
import subprocess
import time

import pytest

from test_racsd import RACSD, SIM_RIG, Client, LineConnection, Racsd, cycle, fields

TOKEN = "s3cret-Token-0123456789"


def listening_addresses(port):
    """Local addresses of LISTEN sockets on `port` from /proc/net/tcp (hex, little-endian IPv4)."""
    out = []
    with open("/proc/net/tcp") as f:
        next(f)
        for line in f:
            parts = line.split()
            addr, st = parts[1], parts[3]
            ip_hex, port_hex = addr.split(":")
            if st == "0A" and int(port_hex, 16) == port:
                b = bytes.fromhex(ip_hex)[::-1]
                out.append(".".join(str(x) for x in b))
    return out


class RawClient(LineConnection):
    """A client that does not insist on a clean HELLO and can see the close
    (`line` is None once racsd has closed the connection)."""

    def __init__(self, port, host="127.0.0.1"):
        super().__init__(port, host, timeout=10)

    line = LineConnection.try_line


@pytest.fixture
def run_dir(tmp_path):
    return tmp_path / "run"


def token_config(tmp_path, extra=""):
    cfg = tmp_path / "auth.yml"
    cfg.write_text(f'%YAML:1.0\nauth_token: "{TOKEN}"\n{extra}')
    cfg.chmod(0o600)
    return cfg


def test_default_bind_is_loopback_only(run_dir):
    d = Racsd(run_dir)
    try:
        assert listening_addresses(d.port) == ["127.0.0.1"]
        c = Client(d.port)
        assert c.cmd("PING") == "OK PING"   # no token configured on loopback: open as before
        c.close()
    finally:
        d.close()


def test_non_loopback_bind_without_token_is_refused(run_dir, tmp_path):
    # validation happens before any socket exists: nothing is ever bound here
    r = subprocess.run([RACSD, "--bind", "0.0.0.0", "-p", "0", "-r", str(run_dir)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "auth_token" in r.stderr and "loopback" in r.stderr, r.stderr
    short = tmp_path / "short.yml"
    short.write_text('%YAML:1.0\nauth_token: "abc"\n')
    r = subprocess.run([RACSD, *SIM_RIG, "-c", str(short), "-p", "0", "-r", str(run_dir)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "at least 16" in r.stderr, r.stderr


def test_unauthenticated_client_cannot_move_the_robot(run_dir, tmp_path):
    d = Racsd(run_dir, token_config(tmp_path))
    try:
        c = RawClient(d.port)
        hello = c.line()
        assert hello.startswith("HELLO racsd protocol=2") and "auth=token" in hello, hello
        for req in ("NGA speed=30 id=a", "SGA", "PACK", "PLACE", "BULK_DONE", "ABORT", "STATUS"):
            r = c.cmd(req)
            assert r.startswith("ERR AUTH"), (req, r)
        assert c.cmd("PING") == "OK PING"
        assert c.cmd("garbage here").startswith("ERR AUTH")
        # nothing was started or written: no cycle directory, no scan
        assert not (run_dir / "cycles").exists() or not any((run_dir / "cycles").rglob("*.npy"))
        assert c.cmd("AUTH token=wrong-token-000000").startswith("ERR AUTH AUTH")
        assert c.cmd(f"AUTH token={TOKEN}") == "OK AUTH"
        st = fields(c.cmd("STATUS"))
        assert st["nga"] == "0" and st["sga"] == "0" and st["placed"] == "0"
        c.sock.close()
        # an authenticated robot runs a whole cycle
        c = RawClient(d.port)
        c.line()
        assert c.cmd(f"AUTH token={TOKEN} id=r1") == "OK AUTH id=r1"
        c.sock.close()
        cl = Client(d.port, token=TOKEN)
        pl = cycle(cl)
        assert pl is None or "x_mm" in pl
        cl.close()
    finally:
        d.close()


def test_wrong_tokens_and_silence_close_the_connection(run_dir, tmp_path):
    d = Racsd(run_dir, token_config(tmp_path, "auth_timeout_ms: 300\n"))
    try:
        c = RawClient(d.port)
        c.line()
        for _ in range(3):
            assert c.cmd("AUTH token=wrong-token-000000").startswith("ERR AUTH")
        assert c.closed(), "three wrong tokens did not close the connection"
        c = RawClient(d.port)
        c.line()
        t0 = time.monotonic()
        assert c.closed(timeout=5), "an unauthenticated client was not closed"
        assert time.monotonic() - t0 < 4
        # the slots are free again: a good client still gets in
        c = RawClient(d.port)
        c.line()
        assert c.cmd(f"AUTH token={TOKEN}") == "OK AUTH"
    finally:
        d.close()


def test_line_length_and_client_limits(run_dir, tmp_path):
    d = Racsd(run_dir, token_config(tmp_path, "max_clients: 2\nmax_line: 64\n"))
    try:
        a, b = RawClient(d.port), RawClient(d.port)
        a.line(), b.line()
        extra = RawClient(d.port)
        assert extra.line().startswith("ERR BUSY")
        assert extra.closed()
        a.sock.sendall(b"X" * 100000 + b"\n")   # before authenticating, too
        assert a.line().startswith("ERR TOOLONG")
        assert a.cmd(f"AUTH token={TOKEN}") == "OK AUTH"
        assert a.cmd("PING") == "OK PING"
    finally:
        d.close()


def test_token_is_never_printed(tmp_path):
    cfg = token_config(tmp_path)
    r = subprocess.run([RACSD, "-c", str(cfg), "--print-config"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and TOKEN not in r.stdout and 'auth_token: ""' in r.stdout


def replies_until_closed(c):
    out = []
    while True:
        ln = c.line()
        if ln is None:
            return out
        out.append(ln)


def test_auth_attempts_are_counted_per_line(run_dir, tmp_path):
    d = Racsd(run_dir, token_config(tmp_path))
    try:
        # three wrong tokens and then the right one, in one write: the connection
        # closes after the third, the fourth line is never read
        c = RawClient(d.port)
        c.line()
        c.send("".join(f"AUTH token=wrong-token-00000{i}\n" for i in range(3)) + f"AUTH token={TOKEN}\nSTATUS\n")
        got = replies_until_closed(c)
        assert got == ['ERR AUTH AUTH text="wrong token"'] * 3, got
        # 5000 wrong tokens in one write: three are checked, then the connection closes
        c = RawClient(d.port)
        c.line()
        c.send("AUTH token=wrong-token-000000\n" * 5000)
        got = replies_until_closed(c)
        assert got == ['ERR AUTH AUTH text="wrong token"'] * 3, (len(got), got[:5])
        # two wrong then the right one in one write: accepted (the limit is three)
        c = RawClient(d.port)
        c.line()
        c.send("AUTH token=wrong-token-000000\n" * 2 + f"AUTH token={TOKEN} id=ok\nSTATUS id=s\n")
        assert [c.line() for _ in range(3)] == ['ERR AUTH AUTH text="wrong token"'] * 2 + ["OK AUTH id=ok"]
        assert c.line().startswith("STATUS id=s state=idle")
        c.sock.close()
    finally:
        d.close()


def test_idle_connections_cannot_lock_the_robot_out(run_dir, tmp_path):
    # No token (the lock-out case): four silent local connections take every slot.
    # A connection silent for auth_timeout_ms that is not the robot gives its slot
    # to a new one (docs/security.md). The evictions are deterministic: racsd
    # measures the silence from its own accept, which precedes the HELLO we wait
    # for, and we wait 0.3 s past the 1.5 s. The refusal of the fifth needs the
    # five connects within 1.5 s: they take 2-40 ms here (2-core host beside two
    # busy loops and other builds, docs/reliability.md).
    cfg = tmp_path / "idle.yml"
    cfg.write_text("%YAML:1.0\n---\nmax_clients: 4\nauth_timeout_ms: 1500\n")
    d = Racsd(run_dir, cfg)
    try:
        idle = [RawClient(d.port) for _ in range(4)]
        for c in idle:
            assert c.line().startswith("HELLO")
        fifth = RawClient(d.port)       # the slots are taken by connections silent < 1.5 s: refused
        assert fifth.line() == 'ERR BUSY text="too many connections"' and fifth.line() is None
        time.sleep(1.8)
        robot = Client(d.port)          # evicts the longest-silent watcher
        evicted = idle[0].line()
        assert evicted.startswith('ERR BUSY text="evicted: silent for ') and idle[0].line() is None, evicted
        assert robot.job("NGA speed=30").startswith("DONE NGA")   # the robot is now the controller
        # the robot goes silent; new connections evict the idle watchers, never the robot
        time.sleep(1.8)
        newcomers = [RawClient(d.port) for _ in range(3)]
        for c in newcomers:
            assert c.line().startswith("HELLO")
        assert all(c.line().startswith("ERR BUSY text=\"evicted") for c in idle[1:])
        assert robot.cmd("STATUS").startswith("STATUS state=idle")   # still connected
        assert robot.job("SGA").startswith("DONE SGA")
        for c in [robot, *newcomers]:
            c.close()
    finally:
        d.close()
