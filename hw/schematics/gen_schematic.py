#!/usr/bin/env python3
"""Generate racs-controller.kicad_sch (KiCad 6 format, version 20211123).

The schematic is generated so that its netlist is reviewable as data: every
connection is a net label placed on a pin's connection point (KiCad joins a
label and a pin that share a point). Each symbol is defined in lib_symbols of
the file itself, so the schematic opens without any library installed.

    python3 hw/schematics/gen_schematic.py   # rewrites racs-controller.kicad_sch

tests/python/test_board_pins.py parses the result and checks it against
firmware/src/board.h; docs/controller-board.md has the BOM and pinout.
"""
from __future__ import annotations

import uuid
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "racs-controller.kicad_sch"
NS = uuid.UUID("7a1c0e52-6d0b-4c1e-9b43-2a3f5e0d9c11")  # stable uuids: diffs stay small
G = 2.54


def uid(*parts) -> str:
    return str(uuid.uuid5(NS, "/".join(map(str, parts))))


# ---- symbols: name -> (value, footprint, [(number, name, side, etype)]) ----
def dip(names, left_count=None):
    n = len(names)
    half = left_count or n // 2
    return [(str(i + 1), nm, "L" if i < half else "R", "bidirectional") for i, nm in enumerate(names)]


SYMBOLS = {
    "ATmega328P-P": ("ATmega328P-P", "Package_DIP:DIP-28_W7.62mm", dip([
        "PC6/~{RESET}", "PD0/RXD", "PD1/TXD", "PD2/INT0", "PD3", "PD4", "VCC", "GND",
        "PB6/XTAL1", "PB7/XTAL2", "PD5", "PD6", "PD7", "PB0/ICP1",
        "PB1", "PB2/~{SS}", "PB3/MOSI", "PB4/MISO", "PB5/SCK", "AVCC", "AREF", "GND",
        "PC0/ADC0", "PC1", "PC2", "PC3", "PC4", "PC5"])),
    "74HC595": ("74HC595", "Package_DIP:DIP-16_W7.62mm", dip([
        "QB", "QC", "QD", "QE", "QF", "QG", "QH", "GND",
        "QH'", "~{SRCLR}", "SRCLK", "RCLK", "~{OE}", "SER", "QA", "VCC"])),
    "AM26LS31": ("AM26LS31", "Package_DIP:DIP-16_W7.62mm", dip([
        "1A", "1Y", "1Z", "G", "2Z", "2Y", "2A", "GND",
        "3A", "3Y", "3Z", "~{G}", "4Z", "4Y", "4A", "VCC"])),
    "LM1881": ("LM1881", "Package_DIP:DIP-8_W7.62mm", dip([
        "CSYNC", "VIDEO", "VSYNC", "GND", "BURST", "RSET", "ODD/EVEN", "VCC"])),
    "FT232RL": ("FT232RL", "Package_SO:SSOP-28_5.3x10.2mm_P0.65mm", [
        ("1", "TXD", "R", "output"), ("5", "RXD", "R", "input"), ("2", "~{DTR}", "R", "output"),
        ("4", "VCCIO", "L", "power_in"), ("20", "VCC", "L", "power_in"), ("15", "USBDP", "L", "bidirectional"),
        ("16", "USBDM", "L", "bidirectional"), ("17", "3V3OUT", "L", "power_out"), ("7", "GND", "L", "power_in"),
        ("18", "GND", "L", "power_in"), ("21", "GND", "L", "power_in"), ("25", "AGND", "L", "power_in"),
        ("26", "TEST", "L", "input"), ("19", "~{RESET}", "R", "input")]),
    "LM7805": ("L7805", "Package_TO_SOT_THT:TO-220-3_Vertical", [
        ("1", "VI", "L", "power_in"), ("2", "GND", "L", "power_in"), ("3", "VO", "R", "power_out")]),
    "Crystal": ("16MHz", "Crystal:Crystal_HC49-U_Vertical", [("1", "1", "L", "passive"), ("2", "2", "R", "passive")]),
    "R": ("R", "Resistor_THT:R_Axial_DIN0207_L6.3mm_D2.5mm_P7.62mm_Horizontal",
          [("1", "~", "L", "passive"), ("2", "~", "R", "passive")]),
    "C": ("C", "Capacitor_THT:C_Disc_D5.0mm_W2.5mm_P5.00mm", [("1", "~", "L", "passive"), ("2", "~", "R", "passive")]),
    "D_Schottky": ("1N5819", "Diode_THT:D_DO-41_SOD81_P10.16mm_Horizontal",
                   [("1", "K", "R", "passive"), ("2", "A", "L", "passive")]),
    "Q_NMOS": ("2N7000", "Package_TO_SOT_THT:TO-92_Inline", [
        ("1", "S", "L", "passive"), ("2", "G", "L", "input"), ("3", "D", "R", "passive")]),
    "SW_Key": ("Key switch", "Connector_PinHeader_2.54mm:PinHeader_1x02_P2.54mm_Vertical",
               [("1", "A", "L", "passive"), ("2", "B", "R", "passive")]),
    "Jumper3": ("VSYNC source", "Connector_PinHeader_2.54mm:PinHeader_1x03_P2.54mm_Vertical",
                [("1", "LM1881", "L", "passive"), ("2", "COM", "R", "passive"), ("3", "TTL", "L", "passive")]),
}


def conn(n, prefix="Pin"):
    return [(str(i + 1), f"{prefix}_{i + 1}", "L" if i < (n + 1) // 2 else "R", "passive") for i in range(n)]


for nm, n, fp in [("Conn_01x02", 2, "Connector_PinHeader_2.54mm:PinHeader_1x02_P2.54mm_Vertical"),
                  ("Conn_01x03", 3, "Connector_PinHeader_2.54mm:PinHeader_1x03_P2.54mm_Vertical"),
                  ("Conn_01x05", 5, "Connector_PinHeader_2.54mm:PinHeader_1x05_P2.54mm_Vertical"),
                  ("Conn_02x03", 6, "Connector_PinHeader_2.54mm:PinHeader_2x03_P2.54mm_Vertical"),
                  ("Conn_02x10", 20, "Connector_IDC:IDC-Header_2x10_P2.54mm_Vertical"),
                  ("DB25", 25, "Connector_Dsub:DSUB-25_Female_Horizontal_P2.77x2.84mm"),
                  ("USB_B", 5, "Connector_USB:USB_B_OST_USB-B1HSxx_Horizontal"),
                  ("BNC", 2, "Connector_Coaxial:BNC_Amphenol_B6252HB-NPP3G-50_Horizontal"),
                  ("Barrel_Jack", 2, "Connector_BarrelJack:BarrelJack_Horizontal")]:
    SYMBOLS[nm] = (nm, fp, conn(n))


def geometry(pins):
    left = [p for p in pins if p[2] == "L"]
    right = [p for p in pins if p[2] == "R"]
    rows = max(len(left), len(right))
    w = 15.24 if any(len(p[1]) > 3 for p in pins) else 7.62
    pos = {}
    for i, p in enumerate(left):
        pos[p[0]] = (-(w / 2 + G), (rows - 1) * G / 2 - i * G, 0)
    for i, p in enumerate(right):
        pos[p[0]] = (w / 2 + G, (rows - 1) * G / 2 - i * G, 180)
    return w, rows, pos


def fmt(v: float) -> str:
    s = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if s == "-0" else s


FONT = "(effects (font (size 1.27 1.27)))"


def lib_symbol(name):
    value, fp, pins = SYMBOLS[name]
    w, rows, pos = geometry(pins)
    h = rows * G / 2 + G / 2
    out = [f'    (symbol "racs:{name}" (in_bom yes) (on_board yes)',
           f'      (property "Reference" "X" (id 0) (at 0 {fmt(h + 1.27)} 0) {FONT})',
           f'      (property "Value" "{value}" (id 1) (at 0 {fmt(-h - 1.27)} 0) {FONT})',
           f'      (property "Footprint" "{fp}" (id 2) (at 0 0 0) (effects (font (size 1.27 1.27)) hide))',
           f'      (property "Datasheet" "" (id 3) (at 0 0 0) (effects (font (size 1.27 1.27)) hide))',
           f'      (symbol "{name}_0_1" (rectangle (start {fmt(-w / 2)} {fmt(h)}) (end {fmt(w / 2)} {fmt(-h)})'
           f' (stroke (width 0.254) (type default) (color 0 0 0 0)) (fill (type background))))',
           f'      (symbol "{name}_1_1"']
    for num, pname, _side, etype in pins:
        x, y, a = pos[num]
        out.append(f'        (pin {etype} line (at {fmt(x)} {fmt(y)} {a}) (length 2.54)'
                   f' (name "{pname}" {FONT}) (number "{num}" {FONT}))')
    out.append("      )\n    )")
    return "\n".join(out)


# ---- the board: reference -> (symbol, value override, (x, y), {pin number: net}) ----
PARTS = {}


def part(ref, sym, xy, nets, value=None):
    # placed on the 2.54 mm grid so every pin lands on KiCad's 1.27 mm connection grid
    x, y = (round(v / G) * G for v in xy)
    PARTS[ref] = (sym, value, (x, y), nets)


# MCU: the signal names are board.h's (BOARD_<NAME>_PIN) so the test can compare
part("U1", "ATmega328P-P", (100, 100), {
    "1": "RESET", "2": "UART_RXD", "3": "UART_TXD", "4": "INTERLOCK", "5": "CAMERA_GATE", "6": "XY2_EN",
    "7": "+5V", "8": "GND", "9": "XTAL1", "10": "XTAL2", "11": "GALVO_OE_N", "12": "LED_STATUS",
    "13": "LED_FAULT", "14": "VSYNC", "15": "LASER_EN", "16": "GALVO_LATCH", "17": "SPI_MOSI",
    "18": "XY2_SYNC", "19": "SPI_SCK", "20": "+5V", "21": "AREF", "22": "GND", "23": "LINE_AO",
    "24": "LINE_SI", "25": "LINE_CLK"})
part("Y1", "Crystal", (60, 140), {"1": "XTAL1", "2": "XTAL2"})
part("C1", "C", (50, 155), {"1": "XTAL1", "2": "GND"}, "22pF")
part("C2", "C", (70, 155), {"1": "XTAL2", "2": "GND"}, "22pF")
part("C3", "C", (50, 60), {"1": "+5V", "2": "GND"}, "100nF")
part("C4", "C", (70, 60), {"1": "AREF", "2": "GND"}, "100nF")
part("R1", "R", (50, 40), {"1": "+5V", "2": "RESET"}, "10k")
part("C5", "C", (200, 40), {"1": "FT_DTR", "2": "RESET"}, "100nF")   # auto-reset for the bootloader
# USB-UART
part("U2", "FT232RL", (230, 80), {
    "1": "UART_RXD", "5": "UART_TXD", "2": "FT_DTR", "4": "+5V", "20": "+5V", "15": "USB_DP",
    "16": "USB_DM", "17": "FT_3V3", "7": "GND", "18": "GND", "21": "GND", "25": "GND", "26": "GND",
    "19": "+5V"})
part("D1", "D_Schottky", (280, 110), {"2": "USB_VBUS", "1": "+5V"})  # USB can power the logic
part("C6", "C", (200, 120), {"1": "FT_3V3", "2": "GND"}, "100nF")
part("J1", "USB_B", (280, 80), {"1": "USB_VBUS", "2": "USB_DM", "3": "USB_DP", "4": "GND", "5": "GND"})
# galvo latch: U3 low byte (fed by MOSI), U4 high byte (fed by U3 QH'); one common RCLK
q = ["15", "1", "2", "3", "4", "5", "6", "7"]  # QA..QH
u3 = {q[i]: f"D{i}" for i in range(8)}
u3.update({"14": "SPI_MOSI", "11": "SPI_SCK", "12": "GALVO_LATCH", "13": "GALVO_OE_N", "10": "+5V",
           "9": "SR_CASCADE", "8": "GND", "16": "+5V"})
u4 = {q[i]: f"D{i + 8}" for i in range(8)}
u4.update({"14": "SR_CASCADE", "11": "SPI_SCK", "12": "GALVO_LATCH", "13": "GALVO_OE_N", "10": "+5V",
           "9": "SR_CASCADE2", "8": "GND", "16": "+5V"})
part("U3", "74HC595", (170, 180), u3)
part("U4", "74HC595", (230, 180), u4)
part("R2", "R", (200, 150), {"1": "+5V", "2": "GALVO_OE_N"}, "10k")  # outputs off until the MCU runs
j2 = {str(i + 1): f"D{i}" for i in range(16)}
j2.update({"17": "GALVO_LATCH", "18": "GND", "19": "GND", "20": "GND"})
part("J2", "Conn_02x10", (290, 180), j2, "Servo driver 16-bit input")
part("C7", "C", (170, 215), {"1": "+5V", "2": "GND"}, "100nF")
part("C8", "C", (230, 215), {"1": "+5V", "2": "GND"}, "100nF")
# galvo channel B (the second scanner): U9 low byte (fed by U4 QH'), U10 high byte; the same RCLK
u7 = {q[i]: f"E{i}" for i in range(8)}
u7.update({"14": "SR_CASCADE2", "11": "SPI_SCK", "12": "GALVO_LATCH", "13": "GALVO_OE_N", "10": "+5V",
           "9": "SR_CASCADE3", "8": "GND", "16": "+5V"})
u8 = {q[i]: f"E{i + 8}" for i in range(8)}
u8.update({"14": "SR_CASCADE3", "11": "SPI_SCK", "12": "GALVO_LATCH", "13": "GALVO_OE_N", "10": "+5V",
           "8": "GND", "16": "+5V"})
part("U9", "74HC595", (170, 340), u7)
part("U10", "74HC595", (230, 340), u8)
j13 = {str(i + 1): f"E{i}" for i in range(16)}
j13.update({"17": "GALVO_LATCH", "18": "GND", "19": "GND", "20": "GND"})
part("J13", "Conn_02x10", (290, 340), j13, "Servo driver 16-bit input, channel B")
part("C14", "C", (170, 375), {"1": "+5V", "2": "GND"}, "100nF")
part("C15", "C", (230, 375), {"1": "+5V", "2": "GND"}, "100nF")
# XY2-100: AM26LS31 differential drivers on a DB-25 (CLOCK, SYNC, X; Y parked)
part("U5", "AM26LS31", (170, 260), {
    "1": "SPI_SCK", "2": "XY2_CLK_P", "3": "XY2_CLK_N", "4": "XY2_EN", "12": "GND",
    "7": "XY2_SYNC", "6": "XY2_SYNC_P", "5": "XY2_SYNC_N",
    "9": "SPI_MOSI", "10": "XY2_X_P", "11": "XY2_X_N",
    "15": "GND", "14": "XY2_Y_P", "13": "XY2_Y_N", "8": "GND", "16": "+5V"})
part("C9", "C", (170, 290), {"1": "+5V", "2": "GND"}, "100nF")
part("J3", "DB25", (240, 260), {
    "1": "XY2_CLK_N", "14": "XY2_CLK_P", "2": "XY2_SYNC_N", "15": "XY2_SYNC_P",
    "3": "XY2_X_N", "16": "XY2_X_P", "4": "XY2_Y_N", "17": "XY2_Y_P", "9": "GND", "21": "GND"},
    "XY2-100")
# VSYNC: LM1881 from RS-170 video (BNC), or direct TTL; jumper JP1 selects
part("J4", "BNC", (20, 220), {"1": "VIDEO_IN", "2": "GND"}, "Video in (RS-170)")
part("C10", "C", (45, 220), {"1": "VIDEO_IN", "2": "VIDEO_AC"}, "100nF")
part("R5", "R", (45, 200), {"1": "VIDEO_IN", "2": "GND"}, "75R")
part("U6", "LM1881", (80, 230), {"2": "VIDEO_AC", "3": "VSYNC_LM1881", "4": "GND", "6": "LM1881_RSET",
                                  "8": "+5V"})
part("R6", "R", (80, 260), {"1": "LM1881_RSET", "2": "GND"}, "680k")
part("C11", "C", (100, 260), {"1": "+5V", "2": "GND"}, "100nF")
part("J5", "Conn_01x02", (20, 250), {"1": "VSYNC_TTL", "2": "GND"}, "VSYNC TTL in")
part("JP1", "Jumper3", (120, 230), {"1": "VSYNC_LM1881", "2": "VSYNC", "3": "VSYNC_TTL"})
# Laser: enable output -> key switch -> MOSFET; interlock loop with pull-up
part("R4", "R", (40, 110), {"1": "LASER_EN", "2": "GND"}, "10k")       # off while the pin floats
part("SW1", "SW_Key", (40, 130), {"1": "LASER_EN", "2": "LASER_GATE"}, "Laser enable key switch")
part("Q1", "Q_NMOS", (40, 160), {"1": "GND", "2": "LASER_GATE", "3": "LASER_ENABLE_OUT"})
part("R7", "R", (20, 160), {"1": "LASER_GATE", "2": "GND"}, "100k")
part("J6", "Conn_01x02", (20, 180), {"1": "LASER_ENABLE_OUT", "2": "+5V"}, "Laser module enable")
part("J7", "Conn_01x02", (20, 90), {"1": "INTERLOCK", "2": "GND"}, "Interlock loop")
part("R3", "R", (40, 80), {"1": "+5V", "2": "INTERLOCK"}, "4.7k")
# linear sensor, ISP, LEDs, power
part("J8", "Conn_01x05", (150, 30), {"1": "+5V", "2": "GND", "3": "LINE_SI", "4": "LINE_CLK", "5": "LINE_AO"},
     "TSL1401 sensor")
part("J9", "Conn_02x03", (150, 60), {"1": "XY2_SYNC", "2": "+5V", "3": "SPI_SCK", "4": "SPI_MOSI",
                                      "5": "RESET", "6": "GND"}, "ISP")
part("R8", "R", (120, 140), {"1": "LED_STATUS", "2": "LED_STATUS_A"}, "1k")
part("J10", "Conn_01x03", (130, 140), {"1": "LED_STATUS_A", "2": "LED_FAULT_A", "3": "GND"}, "Status LEDs")
part("R9", "R", (120, 150), {"1": "LED_FAULT", "2": "LED_FAULT_A"}, "1k")
part("J11", "Barrel_Jack", (280, 30), {"1": "VIN", "2": "GND"}, "7-12 V in")
# camera gate: to the cameras' trigger-gate / line-status inputs (high while a scan program runs)
part("J12", "Conn_01x02", (20, 300), {"1": "CAMERA_GATE", "2": "GND"}, "Camera gate out")
part("U7", "LM7805", (250, 30), {"1": "VIN", "2": "GND", "3": "+5V"})
part("C12", "C", (230, 45), {"1": "VIN", "2": "GND"}, "10uF")
part("C13", "C", (270, 45), {"1": "+5V", "2": "GND"}, "10uF")


def instance(ref):
    sym, value, (x, y), nets = PARTS[ref]
    v, fp, pins = SYMBOLS[sym]
    value = value or v
    _, _, pos = geometry(pins)
    out = [f'  (symbol (lib_id "racs:{sym}") (at {fmt(x)} {fmt(y)} 0) (unit 1)',
           f'    (in_bom yes) (on_board yes) (fields_autoplaced)',
           f'    (uuid {uid("sym", ref)})',
           f'    (property "Reference" "{ref}" (id 0) (at {fmt(x)} {fmt(y - 3)} 0) {FONT})',
           f'    (property "Value" "{value}" (id 1) (at {fmt(x)} {fmt(y + 3)} 0) {FONT})',
           f'    (property "Footprint" "{fp}" (id 2) (at {fmt(x)} {fmt(y)} 0) (effects (font (size 1.27 1.27)) hide))',
           f'    (property "Datasheet" "" (id 3) (at {fmt(x)} {fmt(y)} 0) (effects (font (size 1.27 1.27)) hide))']
    for num, *_ in pins:
        out.append(f'    (pin "{num}" (uuid {uid("pin", ref, num)}))')
    out.append("  )")
    labels = []
    for num, net in nets.items():
        px, py, a = pos[num]
        # library y points up, the sheet's y points down
        lx, ly = x + px, y - py
        just = "right" if a == 0 else "left"
        labels.append(f'  (label "{net}" (at {fmt(lx)} {fmt(ly)} 0)'
                      f' (effects (font (size 1.27 1.27)) (justify {just} bottom)) (uuid {uid("lbl", ref, num)}))')
    return "\n".join(out), labels, (ref, value, fp)


def main():
    used = sorted({p[0] for p in PARTS.values()})
    body, labels, inst = [], [], []
    for ref in PARTS:
        s, lab, meta = instance(ref)
        body.append(s)
        labels += lab
        inst.append(meta)
    text = ["(kicad_sch (version 20211123) (generator eeschema)",
            f"  (uuid {uid('sheet')})",
            '  (paper "A2")',
            '  (title_block (title "RACS scanner controller") (rev "1")'
            ' (comment 1 "ATmega328P: two-channel galvo latch (4x74HC595), XY2-100, VSYNC timestamps, camera gate, line sensor")'
            ' (comment 2 "Generated by hw/schematics/gen_schematic.py; pins must match firmware/src/board.h"))',
            "  (lib_symbols"]
    text += [lib_symbol(n) for n in used]
    text.append("  )")
    text += labels
    text += body
    text.append('  (sheet_instances (path "/" (page "1")))')
    text.append("  (symbol_instances")
    for ref, value, fp in inst:
        text.append(f'    (path "/{uid("sym", ref)}" (reference "{ref}") (unit 1) (value "{value}") (footprint "{fp}"))')
    text.append("  )")
    text.append(")")
    OUT.write_text("\n".join(text) + "\n")
    print(f"wrote {OUT} ({len(PARTS)} parts, {len(labels)} pin labels)")


if __name__ == "__main__":
    main()
