"""racs.robot against a scripted line server (racsd itself is driven by
tests/host/test_racsd*.py and tests/system/test_simcell_faults.py)."""
import socket
import threading

import pytest

from racs import robot
from racs.robot import Client, LineConnection, ProtocolError, SimArm, fields


class Scripted:
    """A one-connection TCP server: sends `hello`, then answers each line via `replies(line)`."""

    def __init__(self, hello, replies):
        self.srv = socket.socket()
        self.srv.bind(("127.0.0.1", 0))
        self.srv.listen(1)
        self.port = self.srv.getsockname()[1]
        self.got = []
        self.t = threading.Thread(target=self.run, args=(hello, replies), daemon=True)
        self.t.start()

    def run(self, hello, replies):
        c, _ = self.srv.accept()
        if hello is not None:
            c.sendall(hello.encode())
        f = c.makefile("rb")
        for raw in f:
            line = raw.decode().rstrip("\n")
            self.got.append(line)
            out = replies(line)
            if out is None:
                break
            c.sendall(out.encode())
        c.close()
        self.srv.close()


HELLO = "HELLO racsd protocol=1 cycle=1\n"


def test_fields_parses_key_values_only():
    assert fields("PLACEMENT cycle=3 frame=robot x_mm=-1.5") == {"cycle": "3", "frame": "robot", "x_mm": "-1.5"}
    assert fields("ERR ORDER PACK text=\"a=b\"")["text"] == "\"a=b\""
    assert fields("OK") == {}


def test_job_skips_ack_and_keeps_notices():
    s = Scripted(HELLO, lambda l: {"PACK": "ACK PACK cycle=1\nNOTICE BULKFILL cycle=1\nDONE PACK result=reject\n"}
                 .get(l, "ERR UNKNOWN\n"))
    c = Client(s.port)
    assert c.hello.startswith("HELLO racsd")
    assert c.job("PACK") == "DONE PACK result=reject"
    assert c.notices == ["NOTICE BULKFILL cycle=1"]
    assert c.job("FOO") == "ERR UNKNOWN"        # refused at once: returned as it is
    c.close()


def test_place_get_placement_status_and_cycle():
    replies = {
        "NGA speed=30": "ACK NGA\nDONE NGA cycle=1\n",
        "SGA": "ACK SGA\nDONE SGA cycle=1\n",
        "PACK": "ACK PACK\nDONE PACK cycle=1 result=place\n",
        "PLACE": "PLACEMENT cycle=1 frame=robot x_mm=1.000 y_mm=2.000 z_mm=3.000 rz_deg=0.000\n",
        "GET_PLACEMENT cycle=1": "PLACEMENT cycle=1 frame=robot x_mm=1.000 y_mm=2.000 z_mm=3.000 rz_deg=0.000\n",
        "GET_PLACEMENT cycle=9": "ERR ARG GET_PLACEMENT text=\"cycle 9 has no acknowledged placement\"\n",
        "STATUS": "STATUS state=idle cycle=2 placed=1\n",
    }
    s = Scripted(HELLO, lambda l: replies.get(l, "ERR UNKNOWN\n"))
    c = Client(s.port)
    pl = c.cycle(30)
    assert pl["x_mm"] == "1.000" and pl["cycle"] == "1"
    assert c.get_placement(1) == pl
    with pytest.raises(ProtocolError, match="no acknowledged placement"):
        c.get_placement(9)
    assert c.status()["placed"] == "1"
    c.close()
    assert s.got[:4] == ["NGA speed=30", "SGA", "PACK", "PLACE"]


def test_token_and_refusals():
    s = Scripted(HELLO.replace("\n", " auth=token\n"), lambda l: "OK AUTH\n" if l == "AUTH token=t0k" else "ERR AUTH\n")
    c = Client(s.port, token="t0k")
    assert c.cmd("PING") == "ERR AUTH"
    c.close()
    s = Scripted(HELLO, lambda l: "ERR AUTH AUTH text=\"wrong token\"\n")
    with pytest.raises(ProtocolError, match="authentication refused"):
        Client(s.port, token="bad")
    s = Scripted("SSH-2.0-OpenSSH\n", lambda l: None)
    with pytest.raises(ProtocolError, match="not racsd"):
        Client(s.port)


def test_closed_connection_is_an_oserror():
    s = Scripted(HELLO, lambda l: None)          # hangs up at the first request
    c = Client(s.port)
    c.send("PING\n")
    with pytest.raises(ConnectionError):
        c.line()
    raw = LineConnection(Scripted(None, lambda l: None).port)
    raw.send("x\n")
    assert raw.closed(timeout=5)


def test_sim_arm_raises_on_err():
    s = Scripted(None, lambda l: "OK LEVEL ring=1.0\n" if l == "LEVEL" else "ERR text=\"unknown sim command\"\n")
    a = SimArm(s.port)
    assert a.ask("LEVEL") == {"ring": "1.0"}
    with pytest.raises(RuntimeError, match="unknown sim command"):
        a.ask("FLY")
    a.close()
    assert set(robot.__all__) >= {"Client", "SimArm", "fields"}
