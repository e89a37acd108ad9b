"""test_candecode: tools/candecode decodes a candump -L log with a DBC; bad input is counted.

1. The fixture DBC (tests/tools/fixture.dbc, ODrive CANSimple frames of two nodes): a log with
   known float32 values decodes to those values with their units; an RTR, an unknown id, a frame
   of the wrong length, a CAN FD frame, an error frame and lines that are not candump -L are each
   reported and counted, and the exit status says so.
2. tools/devreach.dbc (when it exists): every message of the DBC, encoded by cantools with values
   inside each signal's range, is written as candump -L lines; candecode must name every message
   and give back every value. Until the DBC exists this part checks that candecode says so.
"""

import os
import struct
import subprocess
import sys

import toolstest as t

CANDECODE = os.path.join(t.TOP, "tools/candecode")
FIXTURE_DBC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fixture.dbc")
DEVREACH_DBC = os.path.join(t.TOP, "tools/devreach.dbc")


def line(ts, fid, data, ext=False):
    return "(%.6f) can0 %s#%s" % (ts, ("%08X" if ext else "%03X") % fid, data.hex().upper())


def fixture_part(work):
    lines = [
        line(1.0, 0x001, bytes([0, 0, 0, 0, 8, 0, 0, 0])),
        line(1.001, 0x009, struct.pack("<ff", 0.25, -1.5)),
        line(1.002, 0x02E, struct.pack("<f", -2.75)),
        "(1.003000) can0 029#R",
        line(1.004, 0x3FF, b"\x01\x02"),
        line(1.005, 0x00E, b"\x01\x02"),
        "this is not candump output",
        "(1.006000) can0 02E##1DEADBEEF",
        "(1.007000) can0 20000004#0004000000000000",
        "(1.008000) can0 00E#0G",
        "",
    ]
    log = os.path.join(work, "fixture.log")
    with open(log, "w") as f:
        f.write("\n".join(lines))
    p = t.run([CANDECODE, "--dbc", FIXTURE_DBC, log])
    out = p.stdout.splitlines()
    t.check(p.returncode == 1, "bad lines and an undecodable frame give exit 1", p.returncode)
    t.check(len(out) == 8, "one output line per frame (8 frames)", p.stdout)
    t.check(any("Shoulder_Heartbeat" in l and "Axis_State = CLOSED_LOOP_CONTROL" in l
                for l in out), "heartbeat with its axis-state name", p.stdout)
    t.check(any("Shoulder_Get_Encoder_Estimates" in l and "Pos_Estimate = 0.25 turn" in l and
                "Vel_Estimate = -1.5 turn/s" in l for l in out),
            "encoder estimates with values and units", p.stdout)
    t.check(any("Elbow_Set_Input_Torque" in l and "Input_Torque = -2.75 N m" in l for l in out),
            "torque command of the elbow", p.stdout)
    t.check(any("RTR request for Elbow_Get_Encoder_Estimates" in l for l in out), "RTR",
            p.stdout)
    t.check(any("3FF unknown id" in l for l in out), "unknown id listed", p.stdout)
    t.check(any("undecodable (2 data bytes, the DBC says 4)" in l for l in out),
            "wrong length is undecodable, with both lengths", p.stdout)
    t.check(any("CAN FD frame" in l for l in out) and any("error frame" in l for l in out),
            "CAN FD and error frames named", p.stdout)
    t.check("fixture.log:7: not a candump -L line" in p.stderr and
            "fixture.log:10: bad data field" in p.stderr, "bad lines with their line numbers",
            p.stderr)
    t.check("8 frames: 3 decoded, 1 RTR requests, 1 unknown ids, 1 undecodable, "
            "2 CAN FD or error frames; 2 bad lines" in p.stderr, "summary counts", p.stderr)

    good = os.path.join(work, "good.log")
    with open(good, "w") as f:
        f.write("\n".join(lines[:5]) + "\n")
    p = t.run([CANDECODE, "--dbc", FIXTURE_DBC, good])
    t.check(p.returncode == 0, "a clean log with an unknown id exits 0", p.stderr)
    p = t.run([CANDECODE, "--dbc", FIXTURE_DBC, "--strict", good])
    t.check(p.returncode == 1, "--strict: an unknown id exits 1", p.stderr)
    with open(good) as f:
        p = t.run([CANDECODE, "--dbc", FIXTURE_DBC], stdin=f)
    t.check(p.returncode == 0 and len(p.stdout.splitlines()) == 5, "reads stdin", p.stdout)

    binary = os.path.join(work, "binary.bin")
    with open(binary, "wb") as f:
        f.write(bytes(range(256)) * 8)
    with open(binary, "rb") as f:
        r = subprocess.run([CANDECODE, "--dbc", FIXTURE_DBC], stdin=f, capture_output=True,
                           timeout=60)
    err = r.stderr.decode("utf-8", "replace")
    t.check(r.returncode == 1 and "bad lines" in err and "Traceback" not in err,
            "binary junk on stdin: counted bad lines, no crash", err[-1500:])

    p = t.run([CANDECODE, "--dbc", os.path.join(work, "nope.dbc"), good])
    t.check(p.returncode == 2 and "no such DBC" in p.stderr, "a missing DBC exits 2", p.stderr)
    bad_dbc = os.path.join(work, "bad.dbc")
    with open(bad_dbc, "w") as f:
        f.write("BO_ this is not a dbc\n")
    p = t.run([CANDECODE, "--dbc", bad_dbc, good])
    t.check(p.returncode == 2 and "not a usable DBC" in p.stderr, "a broken DBC exits 2",
            p.stderr)
    p = t.run([CANDECODE, "--dbc", FIXTURE_DBC, os.path.join(work, "nope.log")])
    t.check(p.returncode == 2 and "nope.log" in p.stderr, "a missing log exits 2", p.stderr)
    p = t.run([CANDECODE, "--help"])
    t.check(p.returncode == 0 and "candump -L" in p.stdout, "--help", p.stdout)


def devreach_dbc_part(work):
    if not os.path.exists(DEVREACH_DBC):
        p = t.run([CANDECODE, os.path.join(work, "good.log")])
        t.check(p.returncode == 2 and "tools/devreach.dbc" in p.stderr,
                "without tools/devreach.dbc candecode says it is missing", p.stderr)
        print("note: tools/devreach.dbc does not exist yet: only the fixture DBC was tested")
        return
    import cantools
    db = cantools.database.load_file(DEVREACH_DBC)
    lines, want = [], []
    for i, m in enumerate(db.messages):
        values = {}
        for s in m.signals:
            lo = s.minimum if s.minimum is not None else 0
            hi = s.maximum if s.maximum is not None else lo
            if s.choices:
                values[s.name] = sorted(s.choices)[0]
            elif s.is_float:
                values[s.name] = float(struct.unpack("<f", struct.pack("<f", (lo + hi) / 2.0))[0])
            else:
                values[s.name] = s.scale * round(((lo + hi) / 2.0 - s.offset) / s.scale) + s.offset
        try:
            data = m.encode(values, strict=False)
        except Exception as e:  # multiplexed or otherwise special: say which
            t.check(False, "encode %s with cantools" % m.name, e)
            continue
        lines.append(line(2.0 + i * 0.001, m.frame_id, data, ext=m.is_extended_frame))
        want.append((m, m.decode(data, decode_choices=True)))
    log = os.path.join(work, "devreach.log")
    with open(log, "w") as f:
        f.write("\n".join(lines) + "\n")
    p = t.run([CANDECODE, log])
    out = p.stdout.splitlines()
    t.check(p.returncode == 0, "every message of tools/devreach.dbc decodes", p.stdout + p.stderr)
    t.check(len(out) == len(want), "one line per message", len(out))
    for (m, vals), o in zip(want, out):
        ok = " %s:" % m.name in o and o.split()[2] == ("%08X" if m.is_extended_frame
                                                       else "%03X") % m.frame_id
        sigs = {sg.name: sg for sg in m.signals}
        for k, v in vals.items():
            shown = ("%.6g" % v) if isinstance(v, float) else str(v)
            unit = sigs[k].unit
            ok = ok and ("%s = %s%s" % (k, shown, " " + unit if unit else "")) in o
        t.check(ok, "%s decoded with every signal's value and unit" % m.name,
                "%s\nwant %s" % (o, vals))
    # what ODrive's tools and boards send besides: a DLC-0 Clear_Errors (0.5 tools), a 4-byte
    # Set_Axis_State, a heartbeat with an axis state newer than the DBC; the 0.5 DBC
    log = os.path.join(work, "odrive.log")
    with open(log, "w") as f:
        f.write("(3.0) can0 038#\n(3.1) can0 007#08000000\n(3.2) can0 001#0000000011000000\n")
    p = t.run([CANDECODE, log])
    out = p.stdout.splitlines()
    t.check(p.returncode == 0 and len(out) == 3 and "Elbow_Clear_Errors (DLC 0)" in out[0]
            and "CLOSED_LOOP_CONTROL" in out[1] and "Axis_State = 17" in out[2],
            "DLC-0 Clear_Errors, 4-byte Set_Axis_State, unknown axis state decode", p.stdout)
    with open(log, "w") as f:
        f.write("(4.0) can0 018#\n(4.1) can0 001#0008000008000080\n")
    p = t.run([CANDECODE, "--odrive", "0.5", log])
    t.check(p.returncode == 0 and "Controller_Error_Flag" in p.stdout, "--odrive 0.5", p.stdout)


def main():
    work = t.workdir()
    fixture_part(work)
    devreach_dbc_part(work)
    return t.end()


if __name__ == "__main__":
    sys.exit(main())
