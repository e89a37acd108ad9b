"""test_lcmlog_plot: tools/lcmlog/plot turns a recorded log into its PNGs; bad logs get clear
errors.

A fixture session (tests/tools/lcm_fixture_pub.c) recorded with lcm-logger becomes four PNGs
(trajectory, activations, map, trials) with one command; each PNG is a real image of a sensible
size with more than a blank canvas. `plot info` reports the events per channel the fixture wrote.
A truncated log, a log with an unknown channel, a log of other types, a file that is not a log,
an empty file and a missing file each exit 3 with a message that says what is wrong; a log that
lacks a plot's channel exits 4 for that plot. --help works on every subcommand.
"""

import os
import struct
import sys

import toolstest as t

PLOT = os.path.join(t.TOP, "tools/lcmlog/plot")
ROUNDS = 250  # 5 s of fixture session, 25 trials
NAMES = ("trajectory", "activations", "map", "trials")


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def png_colours(path):
    import matplotlib.image as mpimg
    import numpy as np
    a = mpimg.imread(path)
    flat = (a[:, :, :3] * 255).astype(np.uint8).reshape(-1, 3)
    return len(np.unique(flat, axis=0))


def plot(*args):
    """tools/lcmlog/plot ARGS as a person runs it (the wrapper, the venv, the types)."""
    return t.run([PLOT] + list(args), timeout=90)


def plot_here(*args):
    """plot.py's main(ARGS) in this process (matplotlib imported once: the error cases and
    the smaller plots cost less on a loaded machine). Same result shape as plot()."""
    import contextlib
    import io
    import subprocess
    import plot as plot_py
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = plot_py.main(list(args))
        except SystemExit as e:  # argparse: --help (0) and usage errors (2)
            rc = e.code if isinstance(e.code, int) else 2
    return subprocess.CompletedProcess(args, rc, out.getvalue(), err.getvalue())


def main():
    import lcm
    work = t.workdir()
    log = os.path.join(work, "session.lcm")
    want = t.read_events(t.fixture_log(os.path.join(work, "direct.lcm"), ROUNDS))
    # 5 ms between rounds (1.25 s of session), five tries: at 2 ms a loaded machine left
    # lcm-logger unscheduled long enough for its socket buffer to overflow in all three tries.
    rc, err, got, _ = t.record_exact(log, ROUNDS, want, period_ms=5, attempts=5)
    t.check(rc == 0 and got == want, "recorded a session with lcm-logger, every event", err)

    out = os.path.join(work, "plots")
    p = plot(log, "-o", out)
    t.check(p.returncode == 0, "plot LOG exits 0", p.stdout + p.stderr)
    for name in NAMES:
        png = os.path.join(out, name + ".png")
        t.check(png in p.stdout.split(), "plot lists %s" % png, p.stdout)
        size = png_size(png) if os.path.exists(png) else None
        t.check(size is not None and size[0] >= 800 and size[1] >= 400,
                "%s.png is a PNG of a readable size" % name, size)
        if size:
            t.check(png_colours(png) > 50, "%s.png draws something (colours)" % name)
    p = plot_here("trials", log)  # default folder next to the log
    t.check(p.returncode == 0 and os.path.exists(os.path.join(work, "session-plots",
                                                              "trials.png")),
            "default out dir is <log>-plots", p.stdout + p.stderr)

    p = plot_here("info", log)
    for ch in t.CHANNELS:
        want = ROUNDS // 10 if ch == "DEVREACH_TRIAL" else ROUNDS
        t.check(any(l.split()[:2] == [ch, str(want)] for l in p.stdout.splitlines()),
                "info counts %d events on %s" % (want, ch), p.stdout)

    # --help on each.
    p = plot("--help")
    t.check(p.returncode == 0 and all(n in p.stdout for n in NAMES), "plot --help", p.stdout)
    for sub in ("all",) + NAMES + ("info",):
        p = plot_here(sub, "--help")
        t.check(p.returncode == 0 and "LOG" in p.stdout, "plot %s --help" % sub, p.stdout)

    # Truncated: cut in the middle of an event.
    data = open(log, "rb").read()
    trunc = os.path.join(work, "truncated.lcm")
    with open(trunc, "wb") as f:
        f.write(data[:len(data) // 2 + 7])
    p = plot(trunc, "-o", os.path.join(work, "tplots"))
    t.check(p.returncode == 3 and "truncated" in p.stderr and "--allow-truncated" in p.stderr,
            "a truncated log exits 3 and says truncated", p.stderr)
    t.check(not os.path.exists(os.path.join(work, "tplots", "map.png")),
            "no plots from a truncated log by default")
    p = plot_here("trials", trunc, "-o", os.path.join(work, "tplots"), "--allow-truncated")
    t.check(p.returncode == 0 and "warning" in p.stderr and "truncated" in p.stderr,
            "--allow-truncated plots the complete events with a warning", p.stderr)
    # Cut right after the header of an event (the reader must not pass it as complete).
    hdr = os.path.join(work, "header_only.lcm")
    first_len = 28 + len("DEVREACH_STATUS") + struct.unpack(">i", data[24:28])[0]
    with open(hdr, "wb") as f:
        f.write(data[:first_len + 28])
    p = plot_here("info", hdr)
    t.check(p.returncode == 3 and "truncated" in p.stderr, "a log cut after a header: truncated",
            p.stderr)

    # Unknown channel.
    unk = os.path.join(work, "unknown.lcm")
    src = lcm.EventLog(log, "r")
    dst = lcm.EventLog(unk, "w", overwrite=True)
    for i, ev in enumerate(src):
        dst.write_event(ev.timestamp, ev.channel, ev.data)
        if i == 10:
            dst.write_event(ev.timestamp, "SOMEONE_ELSE", b"\x00" * 12)
    src.close()
    dst.close()
    p = plot_here(unk, "-o", os.path.join(work, "uplots"))
    t.check(p.returncode == 3 and "SOMEONE_ELSE" in p.stderr and "--skip-unknown" in p.stderr,
            "an unknown channel exits 3 and names it", p.stderr)
    p = plot_here("activations", unk, "-o", os.path.join(work, "uplots"), "--skip-unknown")
    t.check(p.returncode == 0 and "SOMEONE_ELSE" in p.stderr,
            "--skip-unknown plots and still warns", p.stderr)

    # Other types on a devreach channel (fingerprint mismatch).
    other = os.path.join(work, "other_types.lcm")
    dst = lcm.EventLog(other, "w", overwrite=True)
    dst.write_event(1, "DEVREACH_STATUS", b"\x01\x02\x03\x04\x05\x06\x07\x08" + b"\x00" * 200)
    dst.close()
    p = plot_here(other)
    t.check(p.returncode == 3 and "do not decode" in p.stderr and "DEVREACH_STATUS" in p.stderr,
            "events of other types exit 3 with a fingerprint message", p.stderr)

    # Not a log, empty, missing.
    junk = os.path.join(work, "junk.lcm")
    with open(junk, "w") as f:
        f.write("(1700000000.000000) can0 021#0000000008000000\n")
    p = plot_here(junk)
    t.check(p.returncode == 3 and "not an LCM log" in p.stderr, "a text file is not a log",
            p.stderr)
    empty = os.path.join(work, "empty.lcm")
    open(empty, "wb").close()
    p = plot_here(empty)
    t.check(p.returncode == 3 and "empty" in p.stderr, "an empty file is reported empty",
            p.stderr)
    p = plot_here(os.path.join(work, "nope.lcm"))
    t.check(p.returncode == 3 and "no such file" in p.stderr, "a missing file", p.stderr)

    # A log without trials: `plot trials` exits 4; `plot all` makes the others, says why not.
    st = os.path.join(work, "status_only.lcm")
    src = lcm.EventLog(log, "r")
    dst = lcm.EventLog(st, "w", overwrite=True)
    for ev in src:
        if ev.channel == "DEVREACH_STATUS":
            dst.write_event(ev.timestamp, ev.channel, ev.data)
    src.close()
    dst.close()
    p = plot_here("trials", st, "-o", os.path.join(work, "splots"))
    t.check(p.returncode == 4 and "no DEVREACH_TRIAL" in p.stderr,
            "plot trials without trials exits 4", p.stderr)
    p = plot_here(st, "-o", os.path.join(work, "splots"))
    t.check(p.returncode == 0 and "skipped trials" in p.stderr and
            os.path.exists(os.path.join(work, "splots", "activations.png")),
            "plot all makes what it can and names what it skipped", p.stdout + p.stderr)

    # Two clocks: the firmware's messages 1000 s ahead of the simulator's (as devreach-fw's
    # CLOCK_MONOTONIC against devreach-sim's simulated time). Trials pair with the same truth
    # samples (by the recorder's timestamps), and each clock's axis starts at 0.
    import devreach
    import devreach_log
    import plot as plot_py
    shifted = os.path.join(work, "two_clocks.lcm")
    src = lcm.EventLog(log, "r")
    dst = lcm.EventLog(shifted, "w", overwrite=True)
    for ev in src:
        data = ev.data
        if ev.channel in plot_py.FW:
            m = getattr(devreach, devreach_log.CHANNELS[ev.channel]).decode(ev.data)
            m.utime += 1000 * 1000000
            data = m.encode()
        dst.write_event(ev.timestamp, ev.channel, data)
    src.close()
    dst.close()
    a = devreach_log.read_log(log)
    b = devreach_log.read_log(shifted)
    pa = [m.utime if m else None for m in plot_py._truth_at_trials(a)]
    pb = [m.utime if m else None for m in plot_py._truth_at_trials(b)]
    t.check(pa == pb and all(x is not None for x in pa),
            "trials pair with the same truth samples whatever the firmware's clock", (pa, pb))
    t.check(all(tr.utime - 1000 * 1000000 >= u for tr, u in
                zip(b.messages("DEVREACH_TRIAL"), pb)),
            "each trial pairs with a truth sample from before its end", pb[:5])
    t.check(plot_py._t0(b, plot_py.FW) - plot_py._t0(b, plot_py.SIM) == 1000 * 1000000 and
            plot_py._secs(b.messages("DEVREACH_STATUS"), plot_py._t0(b, plot_py.FW))[0] == 0.0,
            "each clock's time axis has its own origin")
    p = plot_here("trajectory", shifted, "-o", os.path.join(work, "cplots"))
    t.check(p.returncode == 0, "plots of a two-clock log", p.stderr)

    # NaN targets (devreach-sim sends NaN while no target is shown): plots still made.
    nan_log = os.path.join(work, "nan_targets.lcm")
    src = lcm.EventLog(log, "r")
    dst = lcm.EventLog(nan_log, "w", overwrite=True)
    for ev in src:
        data = ev.data
        if ev.channel == "DEVREACH_SIM_TRUTH":
            m = devreach.sim_truth_t.decode(ev.data)
            if m.trial % 2 == 0:
                m.target_mm = [float("nan"), float("nan")]
                m.hand_mm = [float("nan"), m.hand_mm[1]]
            data = m.encode()
        dst.write_event(ev.timestamp, ev.channel, data)
    src.close()
    dst.close()
    p = plot_here(nan_log, "-o", os.path.join(work, "nplots"))
    t.check(p.returncode == 0 and all(os.path.exists(os.path.join(work, "nplots", n + ".png"))
                                      for n in NAMES),
            "a log with NaN targets still gives every plot", p.stderr)

    # An output folder that cannot be made.
    blocker = os.path.join(work, "a_file")
    open(blocker, "w").close()
    p = plot_here("trials", log, "-o", blocker)
    t.check(p.returncode == 5 and "cannot make the output folder" in p.stderr,
            "an unusable output folder exits 5 with a message", p.stderr)

    # Bad flags.
    p = plot_here("map", log, "--map-size", "0")
    t.check(p.returncode == 2 and "--map-size" in p.stderr, "--map-size 0 is refused", p.stderr)
    p = plot_here("map", log, "--map-size", "8", "-o", os.path.join(work, "mplots"))
    t.check(p.returncode == 4 and "outside a 8 x 8 map" in p.stderr,
            "map cells outside --map-size are reported", p.stderr)
    return t.end()


if __name__ == "__main__":
    sys.exit(main())
