#!/usr/bin/env python3
"""fault_frames.py: what the hil fault cases (tests/hil/cases/drv_*.sh, lie_*.sh) check in a
`candump -L` log, frame by frame (times are the log's, in microseconds of CLOCK_REALTIME).

  fault_frames.py torque --log F --max NM [--zero-from US] [--zero-to US]
      every Set_Input_Torque (ODrive cmd 0x0E, nodes --nodes) is a finite float32 with
      |torque| <= NM; those after --zero-from (and before --zero-to) are all 0 (safe state).
  fault_frames.py first --log F --ids 018,038 [--from US] [--to US] [--data HEXPREFIX]
      the first frame of one of the ids (payload starting with HEXPREFIX) in (from, to):
      prints "first US count N"; exit 1 when there is none.

Exit 0 when the check holds, 1 when it does not, 2 on bad arguments or an unreadable log.
"""
import argparse
import math
import re
import struct
import sys

LINE = re.compile(r"^\((\d+)\.(\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3})#(\S*)$")


def frames(path):
    """(t_us, id, payload bytes) of every 11-bit data frame of a candump -L log."""
    try:
        lines = open(path, encoding="ascii", errors="replace").read().splitlines()
    except OSError as e:
        print(f"fault_frames: cannot read {path}: {e}")
        sys.exit(2)
    for line in lines:
        m = LINE.match(line.strip())
        if not m or m.group(5).startswith("R"):
            continue
        sec, frac, _, hid, data = m.groups()
        t_us = int(sec) * 1000000 + int((frac + "000000")[:6])
        try:
            yield t_us, int(hid, 16), bytes.fromhex(data)
        except ValueError:
            continue


def cmd_torque(a):
    nodes = [int(n, 0) for n in a.nodes.split(",")]
    ids = {(n << 5) | 0x0E: n for n in nodes}
    n = bad = nonzero = 0
    per = {nd: 0 for nd in nodes}
    tmax = 0.0
    for t, fid, d in frames(a.log):
        if fid not in ids:
            continue
        n += 1
        per[ids[fid]] += 1
        v = struct.unpack("<f", d[:4])[0] if len(d) >= 4 else float("nan")
        if not math.isfinite(v) or abs(v) > a.max + 1e-5:
            bad += 1
            if bad <= 5:
                print(f"  torque out of limits: node {ids[fid]} {v} N m at {t} us")
        elif abs(v) > tmax:
            tmax = abs(v)
        if a.zero_from is not None and t > a.zero_from and (a.zero_to is None or t < a.zero_to):
            if v != 0.0:
                nonzero += 1
                if nonzero <= 5:
                    print(f"  non-zero torque in the safe state: node {ids[fid]} {v} N m at {t} us")
    span = ""
    if a.zero_from is not None:
        span = f", non-zero after the safe state: {nonzero}"
    print(f"Set_Input_Torque: {n} frames ({', '.join(f'node {k}: {v}' for k, v in per.items())}),"
          f" max |torque| {tmax:.3f} N m (limit {a.max:g}), outside the limits: {bad}{span}")
    return 0 if n > 0 and bad == 0 and nonzero == 0 else 1


def cmd_first(a):
    ids = {int(i, 16) for i in a.ids.split(",")}
    pre = bytes.fromhex(a.data) if a.data else b""
    first = None
    count = 0
    for t, fid, d in frames(a.log):
        if fid in ids and t > a.t_from and (a.t_to is None or t < a.t_to) and d.startswith(pre):
            count += 1
            if first is None:
                first = t
    print(f"first {first if first is not None else 'none'} count {count}")
    return 0 if first is not None else 1


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("torque")
    t.add_argument("--log", required=True)
    t.add_argument("--max", type=float, required=True)
    t.add_argument("--nodes", default="0,1")
    t.add_argument("--zero-from", type=int)
    t.add_argument("--zero-to", type=int)
    f = sub.add_parser("first")
    f.add_argument("--log", required=True)
    f.add_argument("--ids", required=True)
    f.add_argument("--from", dest="t_from", type=int, default=0)
    f.add_argument("--to", dest="t_to", type=int)
    f.add_argument("--data", default="")
    a = p.parse_args(argv)
    return cmd_torque(a) if a.cmd == "torque" else cmd_first(a)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
