"""test_lcm_hil_session: the real devreach-fw and devreach-sim, watched with devreach's tools.

On a SocketCAN bus (tests/hil/hil-run: vcan here, or its QEMU VM), devreach-sim and devreach-fw
run for a few seconds while tools/lcmlog/record (lcm-logger) records LCM and candump -L records
CAN. Then, on this side: every event of the log decodes in Python and in Java the way lcm-spy
does (DecodeAll: class by fingerprint, byte-exact re-encode) with the firmware's and the
simulator's channels present (status and truth always; gaze, fixation, trial and map-cell
messages when the pair got that far); lcm-spy, through tools/lcm-spy under Xvfb, shows every
recorded channel decoded while tools/lcmlog/replay plays the log; tools/lcmlog/plot makes its
plots from it; tools/candecode decodes
every CAN frame with tools/devreach.dbc. Labels hil and lcm; exit 77 (skipped) when hil-run finds
no way to a vcan bus.
"""

import os
import random
import shutil
import sys
import time

import toolstest as t

SCRIPT = r'''#!/bin/sh
set -u
"$HIL_SRC/tools/lcmlog/record" -o "$HIL_OUT/session.lcm" --url "$HIL_LCM" --force --quiet &
rec=$!
candump -L "$HIL_CAN" > "$HIL_OUT/can.log" &
dump=$!
sleep 1
"$HIL_BUILD/sim/devreach-sim" --can "$HIL_CAN" --lcm "$HIL_LCM" --scenario train:5 \
    --duration 4 > "$HIL_OUT/sim.out" 2>&1 &
sim=$!
sleep 0.5
"$HIL_BUILD/tools/fw/devreach-fw" --can "$HIL_CAN" --lcm "$HIL_LCM" --mode train --lockstep \
    --duration 4 > "$HIL_OUT/fw.out" 2>&1
echo "fw rc=$?"
wait $sim
echo "sim rc=$?"
sleep 1
kill -INT $rec
wait $rec
kill $dump
wait $dump 2>/dev/null
tail -n 2 "$HIL_OUT/fw.out" "$HIL_OUT/sim.out"
exit 0
'''

# Always there: the firmware's status (50 Hz) and the simulator's truth (50 Hz). The others
# (gaze requests, fixations, trials, map cells) depend on how far the pair gets in a few seconds
# on a loaded machine: whatever of them was recorded must decode and show in lcm-spy too.
FW = ("DEVREACH_STATUS",)
SIM = ("DEVREACH_SIM_TRUTH",)


def main():
    work = t.workdir()
    script = os.path.join(work, "session.sh")
    with open(script, "w") as f:
        f.write(SCRIPT)
    os.chmod(script, 0o755)
    hil_out = os.path.join(work, "hil")
    p = t.run([os.path.join(t.TOP, "tests/hil/hil-run"), "--build-dir", t.env("DR_BUILD"),
               "--out", hil_out, "--timeout", "300", "--exec", "--", script], timeout=360)
    print(p.stdout[-2000:])
    if p.returncode == 77:
        print("test_lcm_hil_session: no vcan bus here or in a VM (hil-run: skipped)")
        print(p.stderr[-1000:])
        return 77
    t.check(p.returncode == 0, "the session ran on the vcan bus", p.stderr[-3000:])
    out = os.path.join(hil_out, "exec")
    log = os.path.join(out, "session.lcm")
    can = os.path.join(out, "can.log")
    t.check(os.path.exists(log) and os.path.getsize(log) > 0, "lcm-logger recorded the session",
            os.listdir(out) if os.path.isdir(out) else hil_out)
    if not os.path.exists(log):
        return t.end()

    import devreach_log
    try:
        s = devreach_log.read_log(log)
    except devreach_log.LogError as e:
        t.check(False, "the session's log reads", e)
        return t.end()
    counts = s.counts()
    print("events per channel: %s" % counts)
    for ch in FW + SIM:
        t.check(counts[ch] > 0, "%s (%s) recorded and decoded" % (
            ch, "devreach-fw" if ch in FW else "devreach-sim"), counts)
    present = [ch for ch, n in counts.items() if n > 0]

    java = os.environ.get("DR_JAVA")
    if java:
        cp = ":".join([t.env("DR_LCM_JAR"), "/usr/share/java/jchart2d.jar",
                       t.env("DR_LCMTYPES_JAR"), t.env("DR_JAVA_TEST_CLASSES")])
        p = t.run([java, "-cp", cp, "DecodeAll", log, "--require", ",".join(present)])
        t.check(p.returncode == 0 and "DecodeAll: OK" in p.stdout,
                "every event decodes the way lcm-spy does", p.stdout + p.stderr)
        print(p.stdout)

    # lcm-spy (through tools/lcm-spy, under Xvfb) on the session replayed by tools/lcmlog/replay.
    probe = os.environ.get("DR_SPYPROBE_JAR")
    if probe and shutil.which("xvfb-run"):
        url = t.lcm_url()
        spec = ",".join("%s:%s" % (ch, t.CHANNELS[ch]) for ch in present)
        spy = t.start(["xvfb-run", "-a", "-n", str(random.randrange(100, 5000)),
                       os.path.join(t.TOP, "tools/lcm-spy"), "--lcm-url=" + url],
                      env_extra={"JAVA_TOOL_OPTIONS":
                                 "-javaagent:%s=channels=%s;timeout=60" % (probe, spec)})
        time.sleep(4)
        for _ in range(6):
            if spy.poll() is not None:
                break
            t.run([os.path.join(t.TOP, "tools/lcmlog/replay"), log, "--url", url,
                   "--speed", "8"], timeout=60)
        rc, sout, serr = t.stop(spy, timeout=70) if spy.poll() is None else \
            (spy.returncode,) + spy.communicate()
        t.check(rc == 0 and "SPYPROBE: OK" in sout,
                "lcm-spy shows the session's channels decoded", sout + serr[-2000:])
        print("\n".join(l for l in sout.splitlines() if l.startswith("SPYFINAL")))

    p = t.run([os.path.join(t.TOP, "tools/lcmlog/plot"), log, "-o", os.path.join(work, "plots")],
              timeout=120)
    t.check(p.returncode == 0 and
            all(os.path.exists(os.path.join(work, "plots", n + ".png"))
                for n in ("trajectory", "activations")),
            "plots from the session", p.stdout + p.stderr)

    p = t.run([os.path.join(t.TOP, "tools/candecode"), "-q", can], timeout=120)
    summary = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
    print(summary)
    t.check(p.returncode == 0 and " 0 unknown ids, 0 undecodable" in summary and
            "; 0 bad lines" in summary, "every CAN frame decodes with tools/devreach.dbc",
            p.stderr[-2000:])
    n = int(summary.split()[1]) if summary.startswith("candecode:") else 0
    t.check(n > 100, "CAN frames flowed (%d)" % n)
    return t.end()


if __name__ == "__main__":
    sys.exit(main())
