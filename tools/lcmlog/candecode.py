"""candecode.py: decode a `candump -L` log (or live candump -L output) with devreach's DBC.
Run it as tools/candecode.

  tools/candecode [--odrive 0.5|0.6] [--dbc FILE] [LOG ...]
                                              LOG: a candump -L / candump -l file; none or '-': stdin
  candump -L can0 | tools/candecode           live

--odrive picks the DBC: 0.6 (default) tools/devreach.dbc, 0.5 tools/devreach-odrive05.dbc (ODrive
v3: its heartbeat layout and messages). Frames shorter than the DBC's length decode the way
ODrive's firmware reads them: with the bytes their signals cover (Set_Axis_State in 4 bytes), and
Clear_Errors / Reboot with no byte at all (as 0.5 tools send them); such lines say "(DLC n)".

One output line per frame: "(time) iface ID message: signal = value unit, ...". RTR frames are
shown as requests for their message. Frames of ids the DBC does not know, frames that do not
decode (wrong length), CAN FD and error frames are listed and counted; lines that are not
candump -L lines are counted and reported on stderr with their line number, never a crash.
At the end a summary goes to stderr. Exit status: 0 every line parsed and every known frame
decoded, 1 bad lines or undecodable frames (or unknown ids with --strict), 2 bad command line
or an unreadable file. The same decoding without the counts: python -m cantools decode
tools/devreach.dbc < LOG.
"""

import argparse
import os
import re
import sys

LINE = re.compile(r"^\((?P<t>\d+(?:\.\d+)?)\)\s+(?P<ifc>\S+)\s+"
                  r"(?P<id>[0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})(?P<sep>##?)(?P<data>\S*)$")
CAN_ERR_FLAG = 0x20000000


class Stats:
    def __init__(self):
        self.frames = self.decoded = self.rtr = self.unknown = self.undecodable = 0
        self.bad_lines = self.special = 0


def fmt_value(v, sig):
    if isinstance(v, float):
        s = "%.6g" % v
    else:
        s = str(v)
    unit = sig.unit if sig is not None and sig.unit else ""
    return s + (" " + unit if unit else "")


def decode_line(db, line, where, st, out, err, max_bad):
    """Decode one candump -L line; write the result to out, problems to err."""
    line = line.strip()
    if not line or line.startswith("#"):
        return
    m = LINE.match(line)
    if not m:
        st.bad_lines += 1
        if st.bad_lines <= max_bad:
            err.write("candecode: %s: not a candump -L line: %r\n" % (where, line[:120]))
        return
    st.frames += 1
    raw_id = int(m.group("id"), 16)
    ext = len(m.group("id")) == 8
    head = "(%s) %s %s" % (m.group("t"), m.group("ifc"), m.group("id").upper())
    data_s = m.group("data")
    if ext and raw_id & CAN_ERR_FLAG:
        st.special += 1
        out.write("%s error frame (class 0x%X) data %s\n" % (head, raw_id & 0x1FFFFFFF, data_s))
        return
    frame_id = raw_id & 0x1FFFFFFF
    if m.group("sep") == "##":
        st.special += 1
        out.write("%s CAN FD frame (devreach's bus is classic CAN) data %s\n" % (head, data_s))
        return
    try:
        msg = db.get_message_by_frame_id(frame_id)
    except KeyError:
        msg = None
    if msg is not None and msg.is_extended_frame != ext:
        msg = None
    if data_s[:1] in ("R", "r"):
        st.rtr += 1
        name = msg.name if msg is not None else "unknown id"
        out.write("%s RTR request for %s\n" % (head, name))
        if msg is None:
            st.unknown += 1
        return
    if len(data_s) % 2 or not re.fullmatch(r"[0-9A-Fa-f]*", data_s) or len(data_s) > 16:
        st.frames -= 1
        st.bad_lines += 1
        if st.bad_lines <= max_bad:
            err.write("candecode: %s: bad data field %r\n" % (where, data_s[:40]))
        return
    data = bytes.fromhex(data_s)
    if msg is None:
        st.unknown += 1
        out.write("%s unknown id (not in the DBC) data %s\n" % (head, data_s or "(none)"))
        return
    short = ""
    if len(data) < msg.length and is_odrive(msg):
        need = max([(s.start + s.length + 7) // 8 for s in msg.signals] or [0])
        if len(data) >= need or msg.name.endswith(("_Clear_Errors", "_Reboot")):
            short = " (DLC %d)" % len(data)
            data = data + bytes(msg.length - len(data))
    try:
        values = db.decode_message(frame_id, data, decode_choices=True, scaling=True)
    except Exception as e:  # cantools.database.DecodeError: wrong length, bad multiplexer
        st.undecodable += 1
        out.write("%s %s undecodable (%d data bytes, the DBC says %d): %s\n"
                  % (head, msg.name, len(data), msg.length, str(e).splitlines()[0][:80]))
        return
    st.decoded += 1
    sigs = {s.name: s for s in msg.signals}
    body = ", ".join("%s = %s" % (k, fmt_value(v, sigs.get(k))) for k, v in values.items())
    out.write("%s %s%s: %s\n" % (head, msg.name, short, body))


def is_odrive(msg):
    """An ODrive CANSimple message of the DBC (sent or received by an ODrive node)."""
    nodes = list(msg.senders or []) + [r for s in msg.signals for r in s.receivers]
    return any(n.startswith("ODrive") for n in nodes) or not msg.signals


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    default_dbc = os.path.join(os.path.dirname(here), "devreach.dbc")
    p = argparse.ArgumentParser(
        prog="tools/candecode",
        description="Decode a candump -L log (or candump -L on stdin) with devreach's DBC: one "
                    "line per frame with its message and signal values; unknown ids, bad frames "
                    "and bad lines are counted.",
        epilog="exit status: 0 all parsed and decoded, 1 bad lines or undecodable frames (or "
               "unknown ids with --strict), 2 bad command line or unreadable file. "
               "Example: candump -L can0 | tools/candecode")
    p.add_argument("logs", nargs="*", metavar="LOG", help="candump -L files ('-' or none: stdin)")
    p.add_argument("--odrive", choices=("0.5", "0.6"), default="0.6",
                   help="ODrive protocol version: the default DBC (0.6: tools/devreach.dbc, 0.5: "
                        "tools/devreach-odrive05.dbc)")
    p.add_argument("--dbc", default=None,
                   help="the DBC (default: by --odrive)")
    p.add_argument("--strict", action="store_true", help="unknown ids are errors too")
    p.add_argument("--max-problems", type=int, default=20, metavar="N",
                   help="bad lines reported one by one (default 20; all are counted)")
    p.add_argument("-q", "--quiet", action="store_true", help="only the summary")
    a = p.parse_args(argv)
    if a.odrive == "0.5":
        default_dbc = os.path.join(os.path.dirname(here), "devreach-odrive05.dbc")
    if a.dbc is None:
        a.dbc = default_dbc
    try:
        import cantools
    except ImportError:
        print("candecode: the Python cantools package is missing: use the project venv "
              "(tools/bootstrap)", file=sys.stderr)
        return 2
    if not os.path.isfile(a.dbc):
        print("candecode: %s: no such DBC file%s" % (
            a.dbc, " (tools/devreach.dbc is written by the HAL engineer; pass --dbc)"
            if a.dbc == default_dbc else ""), file=sys.stderr)
        return 2
    try:
        db = cantools.database.load_file(a.dbc, strict=True)
    except Exception as e:
        print("candecode: %s: not a usable DBC: %s" % (a.dbc, e), file=sys.stderr)
        return 2

    st = Stats()
    out = open(os.devnull, "w") if a.quiet else sys.stdout
    for path in a.logs or ["-"]:
        name = "stdin" if path == "-" else path
        try:
            if path == "-":
                sys.stdin.reconfigure(errors="replace")  # binary junk is a bad line, not a crash
                f = sys.stdin
            else:
                f = open(path, "r", encoding="utf-8", errors="replace")
        except OSError as e:
            print("candecode: %s: %s" % (path, e.strerror), file=sys.stderr)
            return 2
        with f:
            for n, line in enumerate(f, 1):
                decode_line(db, line, "%s:%d" % (name, n), st, out, sys.stderr, a.max_problems)
                if path == "-":
                    out.flush()
    print("candecode: %d frames: %d decoded, %d RTR requests, %d unknown ids, %d undecodable, "
          "%d CAN FD or error frames; %d bad lines" % (st.frames, st.decoded, st.rtr, st.unknown,
                                                     st.undecodable, st.special, st.bad_lines),
          file=sys.stderr)
    bad = st.bad_lines or st.undecodable or (a.strict and (st.unknown or st.special))
    return 1 if bad else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BrokenPipeError:
        sys.exit(0)
    except KeyboardInterrupt:
        sys.exit(130)
