"""test_fw_lcm: what devreach-fw's LCM port publishes is recorded, decoded and plotted.

tests/tools/fw_lcm_pub.c publishes telemetry through hal/linux/lcm_port.c, the port devreach-fw
uses (DEVREACH_GAZE, DEVREACH_STATUS, DEVREACH_TRIAL, DEVREACH_MAP_CELL), with Q15.16 values
that are integer functions of the round. Recorded with tools/lcmlog/record (lcm-logger), the log
must hold every message with the values converted from Q15.16 (value / 65536), decode in Java the
way lcm-spy does (DecodeAll: class by fingerprint, byte-exact re-encode), and give the plots
that need no simulator: activations, map, trials, and a joint-space trajectory.
"""

import os
import sys

import toolstest as t

ROUNDS = 120
FW_CHANNELS = ("DEVREACH_GAZE", "DEVREACH_STATUS", "DEVREACH_TRIAL", "DEVREACH_MAP_CELL")


def record_fw(path):
    """Record fw_lcm_pub's telemetry; retried when UDP lost events. Returns (rc, events)."""
    want_n = ROUNDS * 3 + ROUNDS // 10
    events = []
    for attempt in range(3):
        url = t.lcm_url()
        rec = t.start_recorder(path, url)
        pub = t.run([t.env("DR_FW_LCM_PUB"), "--url", url, "--rounds", str(ROUNDS),
                     "--period-ms", "2"])
        rc, err = t.stop_recorder(rec, path)
        events = t.read_events(path)
        if pub.returncode != 0 or rc != 0 or len(events) >= want_n:
            return pub.returncode or rc, events
        print("attempt %d: %d of %d events recorded (UDP loss); again" %
              (attempt + 1, len(events), want_n))
    return 0, events


def main():
    work = t.workdir()
    log = os.path.join(work, "fw.lcm")
    rc, events = record_fw(log)
    t.check(rc == 0, "fw_lcm_pub and the recorder exit 0", rc)
    t.check(len(events) == ROUNDS * 3 + ROUNDS // 10, "every message recorded", len(events))

    import devreach_log
    try:
        s = devreach_log.read_log(log)
    except devreach_log.LogError as e:
        t.check(False, "the recorded log reads", e)
        return t.end()
    st = s.messages("DEVREACH_STATUS")
    t.check(len(st) == ROUNDS, "STATUS decoded in Python", len(st))
    ok = all(m.q_rad[0] == 655 * k / 65536.0 and m.q_rad[1] == (65536 + 300 * k) / 65536.0 and
             m.c[2] == (8192 * 3 + 64 * k) / 65536.0 and
             m.torque_nm[0] == (100 * k - 5000) / 65536.0 and m.trials == k // 10
             for k, m in enumerate(st))
    t.check(ok, "STATUS fields are the published Q15.16 values / 65536",
            [(m.q_rad, m.c, m.trials) for m in st[:3]])
    gz = s.messages("DEVREACH_GAZE")
    t.check([(m.seq, m.look_at) for m in gz] == [(k, k % 2) for k in range(ROUNDS)],
            "GAZE seq and look_at", [(m.seq, m.look_at) for m in gz[:4]])
    mc = s.messages("DEVREACH_MAP_CELL")
    t.check([m.index for m in mc] == [(37 * k) % 1024 for k in range(ROUNDS)],
            "MAP_CELL indices", [m.index for m in mc[:4]])
    tr = s.messages("DEVREACH_TRIAL")
    t.check([m.trial for m in tr] == list(range(ROUNDS // 10)), "TRIAL numbers",
            [m.trial for m in tr])
    t.check(len(tr) > 3 and tr[3].cell == -1 and tr[4].cell == (37 * 4) % 1024,
            "a trial without a cell (0xFFFF) arrives as cell -1", [m.cell for m in tr])
    t.check(len(tr) > 2 and tr[2].hand_pan_rad == (13107 + (30000 >> 2)) / 65536.0,
            "TRIAL hand angle", [m.hand_pan_rad for m in tr[:3]])

    java = os.environ.get("DR_JAVA")
    if java:
        cp = ":".join([t.env("DR_LCM_JAR"), "/usr/share/java/jchart2d.jar",
                       t.env("DR_LCMTYPES_JAR"), t.env("DR_JAVA_TEST_CLASSES")])
        p = t.run([java, "-cp", cp, "DecodeAll", log, "--require", ",".join(FW_CHANNELS)])
        t.check(p.returncode == 0 and "DecodeAll: OK" in p.stdout,
                "DecodeAll (lcm-spy's path) decodes every firmware message", p.stdout + p.stderr)

    out = os.path.join(work, "plots")
    p = t.run([os.path.join(t.TOP, "tools/lcmlog/plot"), log, "-o", out], timeout=90)
    t.check(p.returncode == 0, "plot exits 0 on the firmware's log", p.stderr)
    for name in ("trajectory", "activations", "map", "trials"):
        t.check(os.path.exists(os.path.join(out, name + ".png")), "%s.png made" % name,
                p.stdout + p.stderr)
    return t.end()


if __name__ == "__main__":
    sys.exit(main())
