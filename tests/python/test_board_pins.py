"""The controller schematic (hw/schematics/*.kicad_sch, KiCad 6) agrees with
firmware/src/board.h: every board.h signal is on the MCU pin the schematic
connects it to, and the signals reach the parts they drive.

The schematic's S-expressions are parsed here (no KiCad install): pins come
from the file's own lib_symbols, placed by each symbol instance, and a net
label joins a pin when it sits on the pin's connection point."""
import re
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCH = ROOT / "hw/schematics/racs-controller.kicad_sch"
BOARD_H = ROOT / "firmware/src/board.h"


def parse_sexpr(text):
    tokens = re.findall(r'\(|\)|"(?:[^"\\]|\\.)*"|[^\s()"]+', text)
    stack, cur = [], []
    for t in tokens:
        if t == "(":
            stack.append(cur)
            cur = []
        elif t == ")":
            done, cur = cur, stack.pop()
            cur.append(done)
        else:
            cur.append(t[1:-1] if t.startswith('"') else t)
    assert not stack, "unbalanced parentheses"
    return cur[0]


def children(node, head):
    return [c for c in node if isinstance(c, list) and c and c[0] == head]


def child(node, head):
    found = children(node, head)
    return found[0] if found else None


def key(x, y):
    return (round(float(x), 2), round(float(y), 2))


@pytest.fixture(scope="module")
def sheet():
    root = parse_sexpr(SCH.read_text())
    assert root[0] == "kicad_sch"
    assert child(root, "version")[1] == "20211123"          # KiCad 6 format
    libs = {}
    for sym in children(child(root, "lib_symbols"), "symbol"):
        pins = {}
        for unit in children(sym, "symbol"):
            for pin in children(unit, "pin"):
                at = child(pin, "at")
                pins[child(pin, "number")[1]] = (child(pin, "name")[1], float(at[1]), float(at[2]))
        libs[sym[1]] = pins
    labels = defaultdict(set)
    for lab in children(root, "label"):
        at = child(lab, "at")
        labels[key(at[1], at[2])].add(lab[1])
    parts, points = {}, defaultdict(list)
    for inst in children(root, "symbol"):
        ref = next(p[2] for p in children(inst, "property") if p[1] == "Reference")
        at = child(inst, "at")
        assert float(at[3]) == 0 and child(inst, "mirror") is None, f"{ref}: rotation/mirror not handled"
        x, y = float(at[1]), float(at[2])
        pins = {}
        for num, (name, px, py) in libs[child(inst, "lib_id")[1]].items():
            pt = key(x + px, y - py)                       # library y is up, sheet y is down
            pins[num] = (name, pt)
            points[pt].append((ref, num))
        parts[ref] = pins
    return parts, labels, points


def net_of(sheet, ref, pin_name=None, number=None):
    parts, labels, _ = sheet
    for num, (name, pt) in parts[ref].items():
        if (number is not None and num == number) or (pin_name is not None and name == pin_name):
            nets = labels.get(pt, set())
            assert len(nets) <= 1, f"{ref} pin {name}: two labels {nets}"
            return next(iter(nets), None)
    raise AssertionError(f"{ref} has no pin {pin_name or number}")


def board_signals():
    sig = {}
    for m in re.finditer(r"#define BOARD_(\w+)_PIN\s+([A-D]),\s*(\d)", BOARD_H.read_text()):
        sig[m.group(1)] = f"P{m.group(2)}{m.group(3)}"
    return sig


def test_board_h_has_the_signals():
    sig = board_signals()
    assert len(sig) >= 15
    assert len(set(sig.values())) == len(sig), "two signals on one pin in board.h"


def test_every_board_signal_on_its_mcu_pin(sheet):
    parts, _, _ = sheet
    mcu = parts["U1"]
    for signal, port_pin in board_signals().items():
        names = [n for n, _ in mcu.values() if n.split("/")[0] == port_pin]
        assert names, f"U1 has no pin {port_pin}"
        assert net_of(sheet, "U1", pin_name=names[0]) == signal, \
            f"board.h puts {signal} on {port_pin}, the schematic has {net_of(sheet, 'U1', pin_name=names[0])}"


def test_no_stale_mcu_signal(sheet):
    """A port pin labelled with a board.h-style name that board.h does not know is a mismatch too."""
    sig = board_signals()
    parts, _, _ = sheet
    for num, (name, _) in parts["U1"].items():
        net = net_of(sheet, "U1", number=num)
        if net and name.startswith("P") and net not in ("RESET", "XTAL1", "XTAL2"):
            assert net in sig and sig[net] == name.split("/")[0], f"U1 {name} carries {net}"


def test_signals_reach_their_parts(sheet):
    want = {
        ("U3", "RCLK"): "GALVO_LATCH", ("U4", "RCLK"): "GALVO_LATCH",
        ("U3", "SER"): "SPI_MOSI", ("U4", "SER"): "SR_CASCADE", ("U3", "QH'"): "SR_CASCADE",
        ("U3", "SRCLK"): "SPI_SCK", ("U4", "SRCLK"): "SPI_SCK",
        ("U3", "~{OE}"): "GALVO_OE_N", ("U4", "~{OE}"): "GALVO_OE_N",
        ("U5", "1A"): "SPI_SCK", ("U5", "2A"): "XY2_SYNC", ("U5", "3A"): "SPI_MOSI", ("U5", "G"): "XY2_EN",
        ("U2", "TXD"): "UART_RXD", ("U2", "RXD"): "UART_TXD",
        ("JP1", "COM"): "VSYNC", ("U6", "VSYNC"): "VSYNC_LM1881",
        ("SW1", "A"): "LASER_EN", ("J7", "Pin_1"): "INTERLOCK", ("R3", None): None,
        ("J8", "Pin_3"): "LINE_SI", ("J8", "Pin_4"): "LINE_CLK", ("J8", "Pin_5"): "LINE_AO",
        ("J9", "Pin_1"): "XY2_SYNC", ("J9", "Pin_3"): "SPI_SCK", ("J9", "Pin_4"): "SPI_MOSI",
        ("J9", "Pin_5"): "RESET", ("Y1", "1"): "XTAL1", ("Y1", "2"): "XTAL2",
    }
    for (ref, pin), net in want.items():
        if pin is None:
            continue
        assert net_of(sheet, ref, pin_name=pin) == net, f"{ref}.{pin} should be on {net}"
    # the 16-bit word: U3 QA..QH = D0..D7, U4 = D8..D15, J2 pins 1..16 = D0..D15
    for i, q in enumerate("ABCDEFGH"):
        assert net_of(sheet, "U3", pin_name=f"Q{q}") == f"D{i}"
        assert net_of(sheet, "U4", pin_name=f"Q{q}") == f"D{i + 8}"
    for i in range(16):
        assert net_of(sheet, "J2", number=str(i + 1)) == f"D{i}"
    # galvo channel B: U9, U10 after U4 in the same chain, behind the same strobe, on J13
    assert net_of(sheet, "U4", pin_name="QH'") == "SR_CASCADE2" == net_of(sheet, "U9", pin_name="SER")
    assert net_of(sheet, "U9", pin_name="QH'") == "SR_CASCADE3" == net_of(sheet, "U10", pin_name="SER")
    for u in ("U9", "U10"):
        assert net_of(sheet, u, pin_name="RCLK") == "GALVO_LATCH" and net_of(sheet, u, pin_name="SRCLK") == "SPI_SCK"
    for i, q in enumerate("ABCDEFGH"):
        assert net_of(sheet, "U9", pin_name=f"Q{q}") == f"E{i}"
        assert net_of(sheet, "U10", pin_name=f"Q{q}") == f"E{i + 8}"
    for i in range(16):
        assert net_of(sheet, "J13", number=str(i + 1)) == f"E{i}"
    assert net_of(sheet, "J12", number="1") == "CAMERA_GATE"
    # interlock pull-up and laser pull-down exist (the firmware relies on both)
    assert {net_of(sheet, "R3", number="1"), net_of(sheet, "R3", number="2")} == {"+5V", "INTERLOCK"}
    assert {net_of(sheet, "R4", number="1"), net_of(sheet, "R4", number="2")} == {"LASER_EN", "GND"}


def test_no_accidental_joins_and_no_floating_labels(sheet):
    _, labels, points = sheet
    for pt, pins in points.items():
        assert len(pins) == 1, f"pins {pins} share the point {pt}: an unintended connection"
    for pt, nets in labels.items():
        assert pt in points, f"label {nets} at {pt} touches no pin"


def test_every_net_has_two_ends(sheet):
    _, labels, _ = sheet
    count = defaultdict(int)
    for nets in labels.values():
        for n in nets:
            count[n] += 1
    lonely = sorted(n for n, c in count.items() if c < 2)
    assert not lonely, f"nets with a single pin: {lonely}"


# The ATmega328P's port pins as the Arduino Uno and Nano label them (the
# Arduino core's pins_arduino.h for the "standard" variant).
ARDUINO_PIN = {**{f"PD{i}": f"D{i}" for i in range(8)},
               **{f"PB{i}": f"D{i + 8}" for i in range(6)},
               **{f"PC{i}": f"A{i}" for i in range(6)}}
FIRMWARE_MD = ROOT / "docs/firmware.md"


def arduino_table():
    """Rows of docs/firmware.md's Uno/Nano table: signal -> (port pin, Arduino pin)."""
    text = FIRMWARE_MD.read_text()
    section = text.split("## Arduino Uno / Nano", 1)
    assert len(section) == 2, "docs/firmware.md has no '## Arduino Uno / Nano' section"
    rows = {}
    for line in section[1].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and re.fullmatch(r"P[B-D]\d", cells[1]):
            assert cells[0] not in rows, f"{cells[0]} twice in the Arduino table"
            rows[cells[0]] = (cells[1], cells[2].split()[0])
    return rows


def test_arduino_table_matches_board_h():
    rows = arduino_table()
    sig = board_signals()
    assert set(rows) == set(sig), \
        f"Arduino table and board.h differ: missing {sorted(set(sig) - set(rows))}, stale {sorted(set(rows) - set(sig))}"
    for signal, (port_pin, arduino) in rows.items():
        assert port_pin == sig[signal], f"{signal}: the table says {port_pin}, board.h {sig[signal]}"
        assert arduino == ARDUINO_PIN[port_pin], \
            f"{signal}: {port_pin} is Arduino {ARDUINO_PIN[port_pin]}, the table says {arduino}"
