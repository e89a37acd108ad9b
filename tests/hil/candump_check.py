#!/usr/bin/env python3
"""candump_check.py: protocol conformance of a `candump -L` log against tools/devreach.dbc.

Every frame of the log must decode with the DBC (cantools, strict): a known frame id, the DBC's
DLC, each signal inside its [minimum, maximum]; no RTR, no 29-bit id, no error frame, no CAN FD; no
"DROPCOUNT" line (candump -d: the recorder dropped frames, so the log is not the bus).
Optionally, frame rates: --rate ID_OR_NAME=HZ checks that the frames of that id (a hex id such as
0x00E, or a DBC message name) came at HZ within --tol (relative), measured over the log's frames
of that id after --warmup seconds. --min-count ID_OR_NAME=N asks for at least N frames.

  candump_check.py --dbc tools/devreach.dbc --log out/candump.log [--rate 0x00E=200 ...]

Prints one line per message id (count, rate) and every problem; exit 0 when there is none,
1 when the log does not conform, 2 on bad arguments or an unreadable file.
"""
import argparse
import re
import sys

LINE = re.compile(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})(#|##)(\S*)$")
# candump -d's report of frames its socket dropped (the log then misses them)
DROPS = re.compile(r"^DROPCOUNT: dropped (\d+) CAN frame")


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--dbc", required=True)
    p.add_argument("--log", required=True)
    p.add_argument("--rate", action="append", default=[], metavar="ID=HZ")
    p.add_argument("--min-count", action="append", default=[], metavar="ID=N")
    p.add_argument("--tol", type=float, default=0.25, help="relative rate tolerance")
    p.add_argument("--warmup", type=float, default=1.0, help="seconds ignored for rates")
    p.add_argument("--interface", help="only frames of this interface")
    p.add_argument("--max-problems", type=int, default=20)
    return p.parse_args(argv)


def resolve(db, key):
    """A frame id from '0x00E', '14' or a DBC message name."""
    try:
        return int(key, 0)
    except ValueError:
        pass
    try:
        return db.get_message_by_name(key).frame_id
    except KeyError:
        raise SystemExit(f"candump_check: no message '{key}' in the DBC (2)") from None


def spec_pairs(db, specs, conv):
    out = []
    for s in specs:
        if "=" not in s:
            raise SystemExit(f"candump_check: '{s}' is not ID=VALUE")
        k, v = s.split("=", 1)
        try:
            out.append((resolve(db, k), conv(v)))
        except ValueError:
            raise SystemExit(f"candump_check: bad value in '{s}'") from None
    return out


def main(argv):
    a = parse_args(argv)
    try:
        import cantools
    except ImportError:
        print("candump_check: cantools is missing (tools/bootstrap installs it into .venv)")
        return 2
    try:
        db = cantools.database.load_file(a.dbc, strict=True)
    except Exception as e:  # cantools raises several kinds
        print(f"candump_check: cannot load {a.dbc}: {e}")
        return 2
    try:
        rates = spec_pairs(db, a.rate, float)
        mins = spec_pairs(db, a.min_count, int)
    except SystemExit as e:
        print(e)
        return 2
    try:
        lines = open(a.log, encoding="ascii", errors="replace").read().splitlines()
    except OSError as e:
        print(f"candump_check: cannot read {a.log}: {e}")
        return 2

    problems = []
    times = {}
    total = 0

    def problem(n, text):
        problems.append(f"{a.log}:{n}: {text}")

    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        d = DROPS.match(line.strip())
        if d:
            problem(n, f"candump dropped {d.group(1)} frame(s) here: the log misses them")
            continue
        m = LINE.match(line.strip())
        if not m:
            problem(n, f"not a candump -L line: {line!r}")
            continue
        t, iface, hid, sep, payload = m.groups()
        if a.interface and iface != a.interface:
            continue
        total += 1
        if sep == "##":
            problem(n, f"CAN FD frame {hid}: devreach uses classic CAN")
            continue
        fid = int(hid, 16)
        if len(hid) == 8:
            kind = "error frame" if fid & 0x20000000 else "29-bit frame"
            problem(n, f"{kind} {hid}: devreach uses 11-bit ids")
            continue
        if payload.startswith("R"):
            problem(n, f"remote frame {hid}")
            continue
        if len(payload) % 2 or not re.fullmatch(r"[0-9A-Fa-f]*", payload):
            problem(n, f"bad payload {payload!r}")
            continue
        data = bytes.fromhex(payload)
        try:
            msg = db.get_message_by_frame_id(fid)
        except KeyError:
            problem(n, f"unknown id 0x{fid:03X} ({len(data)} bytes)")
            continue
        if len(data) != msg.length:
            problem(n, f"{msg.name} (0x{fid:03X}) has DLC {len(data)}, the DBC says {msg.length}")
            continue
        try:
            values = msg.decode(data, decode_choices=False, scaling=True)
        except Exception as e:
            problem(n, f"{msg.name} (0x{fid:03X}) does not decode: {e}")
            continue
        for sig in msg.signals:
            v = values.get(sig.name)
            if v is None:
                continue
            if v != v:
                problem(n, f"{msg.name}.{sig.name} is NaN")
                continue
            lo, hi = sig.minimum, sig.maximum
            eps = 1e-6 * max(1.0, abs(lo or 0), abs(hi or 0))
            if (lo is not None and v < lo - eps) or (hi is not None and v > hi + eps):
                problem(n, f"{msg.name}.{sig.name} = {v} outside [{lo}, {hi}]")
        times.setdefault(fid, []).append(float(t))

    if total == 0:
        problems.append(f"{a.log}: no frames")

    t0 = min((ts[0] for ts in times.values()), default=0.0)
    for fid in sorted(times):
        ts = times[fid]
        name = db.get_message_by_frame_id(fid).name
        span = ts[-1] - ts[0]
        rate = (len(ts) - 1) / span if span > 0 else 0.0
        print(f"0x{fid:03X} {name:32s} {len(ts):7d} frames  {rate:9.2f} Hz")

    for fid, hz in rates:
        name = db.get_message_by_frame_id(fid).name
        ts = [t for t in times.get(fid, []) if t >= t0 + a.warmup]
        if len(ts) < 3:
            problems.append(f"rate of {name} (0x{fid:03X}): {len(ts)} frames after the warm-up")
            continue
        rate = (len(ts) - 1) / (ts[-1] - ts[0])
        ok = abs(rate - hz) <= a.tol * hz
        print(f"rate {name} (0x{fid:03X}): {rate:.2f} Hz, configured {hz:g} Hz "
              f"(tolerance {a.tol * 100:.0f} %): {'ok' if ok else 'WRONG'}")
        if not ok:
            problems.append(f"rate of {name} (0x{fid:03X}) is {rate:.2f} Hz, not {hz:g} Hz")
    for fid, want in mins:
        name = db.get_message_by_frame_id(fid).name
        got = len(times.get(fid, []))
        if got < want:
            problems.append(f"{name} (0x{fid:03X}): {got} frames, want at least {want}")

    print(f"candump_check: {total} frames, {len(times)} ids, {len(problems)} problems")
    for p in problems[: a.max_problems]:
        print("  " + p)
    if len(problems) > a.max_problems:
        print(f"  ... and {len(problems) - a.max_problems} more")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
