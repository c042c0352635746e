"""docs/robot-protocol.md and racsd agree: every example exchange in the
document is replayed against a real racsd and every reply must match the
document byte for byte.

An example is a fenced block of type `exchange`, preceded by an HTML comment
`<!-- replay {...} -->` with its setup as JSON:
  config   YAML lines added to the racsd config of this example
  setup    requests sent before the block (each read up to its DONE/FAIL/OK)
In the block `> LINE` is sent (`\\t` and `\\r` stand for TAB and CR), `< LINE`
is the next line racsd must send; `... drop ...` closes the connection without
reading, `... reconnect ...` opens a new one (its HELLO is read, not shown).

Timing: only the `ERR BUSY` example depends on it. racsd answers a request
at once, while the example's NGA scan runs for 120 frames of the simulated rig's frame_ms=10
ms (>= 1.2 s), and the ERR BUSY and OK ABORT come within milliseconds of the
ACK: 20 of 20 runs passed beside two busy loops at load 12-16 on 2 cores
(docs/reliability.md).

Run as a program with --update to rewrite the `<` lines of the document from
racsd's replies (then read the diff: the test is what keeps them agreeing)."""
import json
import os
import re
import sys
from pathlib import Path

import pytest

SRC = Path(os.environ.get("RACS_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SRC / "bindings" / "python"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from racs.robot import LineConnection  # noqa: E402
from test_racsd import Racsd  # noqa: E402

DOC = SRC / "docs" / "robot-protocol.md"
BLOCK = re.compile(r"<!-- replay (\{.*?\}) -->\n```exchange\n(.*?)```", re.S)


def examples(text):
    """(setup dict, [lines], start offset of the lines) for each example block."""
    return [(json.loads(m.group(1)), m.group(2).splitlines(), m.start(2)) for m in BLOCK.finditer(text)]


def unescape(s):
    return s.replace("\\t", "\t").replace("\\r", "\r")


def replay(tmp_path, setup, lines, name):
    """The block with racsd's actual replies in place of the documented ones."""
    cfg = tmp_path / (name + ".yml")
    cfg.write_text("%YAML:1.0\n---\n" + setup.get("config", ""))
    d = Racsd(tmp_path / name, cfg)
    out = []
    try:
        c = LineConnection(d.port, timeout=30)
        for req in setup.get("setup", []):
            c.send(req + "\n")
            while c.line().split(" ", 1)[0] in ("ACK", "NOTICE", "HELLO"):
                pass
        for ln in lines:
            if ln.startswith("< "):
                got = c.try_line() if c else None
                out.append("< " + (got if got is not None else "(connection closed)"))
            elif ln.startswith("> "):
                out.append(ln)
                c.send(unescape(ln[2:]) + "\n")
            elif "drop" in ln:
                out.append(ln)
                c.close()
                c = None
            elif "reconnect" in ln:
                out.append(ln)
                c = LineConnection(d.port, timeout=30)
                c.line()   # HELLO
            else:
                out.append(ln)
        if c:
            c.close()
    finally:
        d.close()
    return out


@pytest.mark.parametrize("index", range(len(examples(DOC.read_text()))))
def test_example_exchange_matches_racsd(tmp_path, index):
    setup, lines, _ = examples(DOC.read_text())[index]
    got = replay(tmp_path, setup, lines, "ex%d" % index)
    diff = [f"doc: {a!r}\nracsd: {b!r}" for a, b in zip(lines, got) if a != b]
    assert not diff, "docs/robot-protocol.md example %d differs from racsd:\n%s" % (index + 1, "\n".join(diff))


def test_the_document_has_the_examples():
    # the examples cover every verb and every error code the document names
    text = DOC.read_text()
    sent = " ".join(ln for _, lines, _ in examples(text) for ln in lines if ln.startswith("> "))
    got = " ".join(ln for _, lines, _ in examples(text) for ln in lines if ln.startswith("< "))
    for verb in ("NGA", "SGA", "PACK", "PLACE", "GET_PLACEMENT", "STATUS", "ABORT", "BULK_DONE", "PING", "QUIT"):
        assert "> " + verb in sent or verb in sent, verb
    for code in ("SYNTAX", "UNKNOWN", "ARG", "ORDER", "BUSY", "TOOLONG"):
        assert "ERR " + code in got, code


if __name__ == "__main__" and "--update" in sys.argv:
    import tempfile
    text = DOC.read_text()
    new = text
    for i, (setup, lines, start) in reversed(list(enumerate(examples(text)))):
        with tempfile.TemporaryDirectory() as t:
            got = replay(Path(t), setup, lines, "ex%d" % i)
        block = "\n".join(lines) + "\n"
        new = new[:start] + "\n".join(got) + "\n" + new[start + len(block):]
    DOC.write_text(new)
