"""test_lcm_java_decode: decode every devreach type the way lcm-spy does, in Java.

Runs tests/tools/java/DecodeAll.java (lcm.jar's lcm.spy.LCMTypeDatabase class-path scan, the
fingerprint lookup and the DataInput constructor, as lcm-spy does, then a byte-exact re-encode
and the fixture's field values) on a log written directly and on one recorded by lcm-logger.
Without the types jar on the class path the same program must fail (the check is not vacuous).
"""

import glob
import os
import sys

import toolstest as t


def java(cp, *args):
    return t.run([t.env("DR_JAVA"), "-cp", ":".join(cp), "DecodeAll"] + list(args), timeout=60)


def main():
    work = t.workdir()
    lcm_jar = t.env("DR_LCM_JAR")
    types_jar = t.env("DR_LCMTYPES_JAR")
    classes = t.env("DR_JAVA_TEST_CLASSES")
    chart = "/usr/share/java/jchart2d.jar"  # lcm-spy's chart library: quiets the class scan
    cp = [lcm_jar, chart, types_jar, classes]

    direct = t.fixture_log(os.path.join(work, "direct.lcm"), 120)
    p = java(cp, direct, "--fixture")
    t.check(p.returncode == 0 and "DecodeAll: OK" in p.stdout,
            "DecodeAll decodes every event of the direct log", p.stdout + p.stderr)
    for ch, cls in t.CHANNELS.items():
        t.check(any(l.split()[:2] == [ch, cls] and len(l.split()) >= 6
                    and l.split()[2] == l.split()[4].rstrip(",") and int(l.split()[4]) > 0
                    for l in p.stdout.splitlines()),
                "%s decoded as %s" % (ch, cls), p.stdout)
    # every type of tools/lcmtypes (the channels above, and DEVREACH_IMAGE / DEVREACH_HEAD_STATE
    # of devreach-head, docs/head.md)
    n_types = len(glob.glob(os.path.join(t.TOP, "tools", "lcmtypes", "*.lcm")))
    t.check("Found %d LCM types" % n_types in p.stdout,
            "the class-path scan finds the %d devreach types" % n_types, p.stdout)

    rec = os.path.join(work, "recorded.lcm")
    rc, err = t.record(rec, 60)
    p = java(cp, rec, "--fixture")
    t.check(rc == 0 and p.returncode == 0 and "DecodeAll: OK" in p.stdout,
            "DecodeAll decodes a log recorded by lcm-logger", p.stdout + p.stderr + err)

    # Negative controls: no types jar -> nothing decodes; a channel missing -> failure.
    p = java([lcm_jar, chart, classes], direct)
    t.check(p.returncode == 1 and "no class on the class path" in p.stdout,
            "without the types jar DecodeAll fails", p.stdout)
    only = os.path.join(work, "status_only.lcm")
    import lcm
    src = lcm.EventLog(direct, "r")
    dst = lcm.EventLog(only, "w", overwrite=True)
    for ev in src:
        if ev.channel == "DEVREACH_STATUS":
            dst.write_event(ev.timestamp, ev.channel, ev.data)
    src.close()
    dst.close()
    p = java(cp, only)
    t.check(p.returncode == 1 and "no decoded event on DEVREACH_TRIAL" in p.stdout,
            "a log without DEVREACH_TRIAL fails the all-channels requirement", p.stdout)
    p = java(cp, only, "--require", "DEVREACH_STATUS")
    t.check(p.returncode == 0, "--require DEVREACH_STATUS passes on it", p.stdout)
    return t.end()


if __name__ == "__main__":
    sys.exit(main())
