"""test_lcm_record: tools/lcmlog/record (lcm-logger) and tools/lcmlog/replay (lcm-logplayer).

A session published on LCM and recorded with tools/lcmlog/record must hold exactly the events a
direct write of the same session holds (channel and bytes, in order); the PyPI lcm module's
EventLog must read the log Debian's lcm-logger wrote; replaying the recording with
tools/lcmlog/replay while recording again must give the same events back. Bad arguments and
bad files get clear errors.
"""

import os
import sys

import toolstest as t

ROUNDS = 150


def main():
    work = t.workdir()
    direct = t.fixture_log(os.path.join(work, "direct.lcm"), ROUNDS)
    rec = os.path.join(work, "recorded.lcm")
    want = t.read_events(direct)
    rc, err, got, tries = t.record_exact(rec, ROUNDS, want)
    t.check(rc == 0, "record exits 0 on SIGINT", "rc %s, stderr: %s" % (rc, err))
    t.check("recording DEVREACH_.*" in err, "record says what it records", err)
    t.check(len(want) == ROUNDS * 5 + ROUNDS // 10, "direct log has every fixture event",
            len(want))
    t.check(len(got) == len(want), "recorded log has as many events as were published",
            "%d recorded, %d published" % (len(got), len(want)))
    t.check(got == want, "recorded events equal the published ones (channel, bytes, order)")
    channels = sorted({c for c, _ in got})
    t.check(channels == sorted(t.CHANNELS), "all six devreach channels recorded", channels)

    # The project's reader accepts the recording (no truncation, no unknown channel).
    import devreach_log
    try:
        s = devreach_log.read_log(rec)
    except devreach_log.LogError as e:
        t.check(False, "devreach_log reads the recording", e)
        return t.end()
    t.check(s.truncated_at is None and not s.warnings, "devreach_log reads it cleanly",
            s.warnings)
    t.check(s.counts()["DEVREACH_STATUS"] == ROUNDS, "STATUS events decoded",
            s.counts())

    # Replay onto another URL while recording it again (retried on pure UDP loss).
    url2 = t.lcm_url()
    again = os.path.join(work, "replayed.lcm")
    for attempt in range(3):
        r2 = t.start_recorder(again, url2)
        p = t.run([os.path.join(t.TOP, "tools/lcmlog/replay"), rec, "--url", url2, "--speed",
                   "1"], timeout=30)
        t.stop_recorder(r2, again, t.log_bytes(got))
        replayed = t.read_events(again)
        if replayed == got or not t.is_subsequence(replayed, got):
            break
        print("replay attempt %d lost %d events (UDP); again" % (attempt + 1,
                                                                 len(got) - len(replayed)))
    t.check(p.returncode == 0, "replay exits 0 at the end of the log", p.stderr)
    t.check(replayed == got, "the replayed session re-records to the same events",
            "%d replayed, %d recorded" % (len(replayed), len(got)))

    # Channel filter of replay.
    url3 = t.lcm_url()
    only = os.path.join(work, "only_trial.lcm")
    r3 = t.start_recorder(only, url3)
    t.run([os.path.join(t.TOP, "tools/lcmlog/replay"), rec, "--url", url3, "--speed", "4",
           "--channels", "DEVREACH_TRIAL"], timeout=30)
    t.stop_recorder(r3, only, t.log_bytes([e for e in got if e[0] == "DEVREACH_TRIAL"]))
    ev3 = t.read_events(only)
    t.check(len(ev3) == ROUNDS // 10 and all(c == "DEVREACH_TRIAL" for c, _ in ev3),
            "replay --channels plays only the matching channel", len(ev3))

    # Clear errors.
    p = t.run([os.path.join(t.TOP, "tools/lcmlog/record"), "-o", rec, "--url", url2])
    t.check(p.returncode == 1 and "exists" in p.stderr and "--force" in p.stderr,
            "record refuses to overwrite a log without --force", p.stderr)
    junk = os.path.join(work, "junk.lcm")
    with open(junk, "w") as f:
        f.write("not a log\n")
    p = t.run([os.path.join(t.TOP, "tools/lcmlog/replay"), junk, "--url", url2])
    t.check(p.returncode == 1 and "not an LCM log" in p.stderr, "replay rejects a non-log",
            p.stderr)
    p = t.run([os.path.join(t.TOP, "tools/lcmlog/replay"), rec, "--speed", "fast"])
    t.check(p.returncode == 2 and "--speed" in p.stderr, "replay rejects a bad --speed", p.stderr)
    p = t.run([os.path.join(t.TOP, "tools/lcmlog/record"), "--bogus"])
    t.check(p.returncode == 2 and "unknown argument" in p.stderr, "record rejects a bad flag",
            p.stderr)
    for tool in ("record", "replay"):
        p = t.run([os.path.join(t.TOP, "tools/lcmlog", tool), "--help"])
        t.check(p.returncode == 0 and "tools/lcmlog/" + tool in p.stdout, tool + " --help",
                p.stdout + p.stderr)
    return t.end()


if __name__ == "__main__":
    sys.exit(main())
