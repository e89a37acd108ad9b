#!/usr/bin/env python3
"""test_dbc_cantools: tools/devreach.dbc, loaded with cantools (strict), decodes the frames that
the firmware's encoders produce (tests/firmware/can/frames_dump.c, candump -L lines each followed
by '# {json}' with the expected physical values) to the same values, within half a step of each
integer signal's factor (float32 signals: 1e-6 relative); cantools re-encodes the decoded values
to the same bytes; every message of the DBC is exercised.

usage: test_dbc_cantools.py DBC DUMP_EXECUTABLE [0.5|0.6]"""
import json
import re
import subprocess
import sys

import cantools

LINE = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-F]{3,8})#([0-9A-F]*)$")


def main():
    dbc, dump = sys.argv[1], sys.argv[2]
    db = cantools.database.load_file(dbc, strict=True)
    out = subprocess.run([dump] + sys.argv[3:4], check=True, capture_output=True,
                         text=True).stdout.splitlines()
    fails, checks, seen = 0, 0, set()
    for i in range(0, len(out), 2):
        m = LINE.match(out[i])
        assert m, f"not a candump -L line: {out[i]!r}"
        assert out[i + 1].startswith("# "), out[i + 1]
        want = json.loads(out[i + 1][2:])
        fid, data = int(m.group(3), 16), bytes.fromhex(m.group(4))
        msg = db.get_message_by_frame_id(fid)
        seen.add(msg.name)
        if len(data) != msg.length:
            print(f"FAIL {msg.name}: DLC {len(data)} != {msg.length}")
            fails += 1
            continue
        got = msg.decode(data, decode_choices=False, scaling=True) if msg.length else {}
        if set(got) != set(want):
            print(f"FAIL {msg.name}: signals {sorted(got)} != {sorted(want)}")
            fails += 1
            continue
        for sig in msg.signals:
            g, w = float(got[sig.name]), float(want[sig.name])
            tol = 1e-6 * max(1.0, abs(w)) if sig.is_float else sig.scale / 2 + 1e-9
            checks += 1
            if abs(g - w) > tol:
                print(f"FAIL {msg.name}.{sig.name}: DBC decodes {g!r}, firmware meant {w!r} "
                      f"(tol {tol:g}) in {out[i]}")
                fails += 1
        if msg.length:
            again = msg.encode(got, scaling=True, strict=True)
            checks += 1
            if again != data:
                print(f"FAIL {msg.name}: cantools re-encodes {again.hex()} != {data.hex()}")
                fails += 1
    missing = {m.name for m in db.messages} - seen
    if missing:
        print(f"FAIL messages never produced by the firmware's encoders: {sorted(missing)}")
        fails += 1
    print(f"{len(out) // 2} frames, {len(seen)} of {len(db.messages)} messages, {checks} checks, "
          f"{fails} failed")
    return 1 if fails or checks == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
