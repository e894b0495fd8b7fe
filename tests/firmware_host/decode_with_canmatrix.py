#!/usr/bin/python3
"""Independent decoder for the Galibr CAN frames: loads config/galibr.dbc with canmatrix, reads a
candump log, checks CRC-8/SAE-J1850 (own implementation, not the C++ one) and prints one JSON
object per frame: {"name", "alive", "crc_ok", "signals": {name: physical}}.
Exit code 3 when canmatrix is missing (the calling test skips then)."""
import json
import re
import sys

try:
    import canmatrix.formats
except ImportError:
    sys.stderr.write("canmatrix not installed\n")
    sys.exit(3)


def crc8_j1850(data):
    crc = 0xFF
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def main():
    dbc_path, log_path = sys.argv[1], sys.argv[2]
    db = list(canmatrix.formats.loadp(dbc_path).values())[0]
    line_re = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#([0-9A-Fa-f]*)$")
    for line in open(log_path):
        m = line_re.match(line.strip())
        if not m:
            print(json.dumps({"unparsed": line.strip()}))
            continue
        can_id = int(m.group(4), 16)
        data = bytes.fromhex(m.group(5))
        frame = db.frame_by_id(canmatrix.ArbitrationId(can_id))
        if frame is None:
            print(json.dumps({"unknown_id": can_id}))
            continue
        decoded = frame.decode(data)
        signals = {name: float(sig.phys_value) for name, sig in decoded.items()}
        raws = {name: int(sig.raw_value) for name, sig in decoded.items()}
        crc = crc8_j1850(bytes([can_id & 0xFF, (can_id >> 8) & 0xFF]) + data[1:])
        print(json.dumps({"name": frame.name, "id": can_id, "alive": raws["AliveCounter"],
                          "crc_ok": crc == data[0], "signals": signals, "raw": raws}))


if __name__ == "__main__":
    main()
