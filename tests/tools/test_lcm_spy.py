"""test_lcm_spy: tools/lcm-spy starts Debian's lcm-spy on Java 17 under Xvfb and shows every
devreach channel decoded.

The fixture publisher (tests/tools/lcm_fixture_pub.c) publishes every devreach type on its
channel; tools/lcm-spy runs under xvfb-run with the SpyProbe agent (tests/tools/java/SpyProbe.java)
that reads lcm-spy's channel table from its window. Checked: lcm-spy's class-path scan found
the devreach types ("Found N LCM types"), and each of the six channels appears in the window
with its devreach type, messages counted and none undecodable; lcm-spy's last decoded object of
each channel holds the values the fixture published, and each channel's viewer window opens.
Negative control: with a jar
without the types, the channels appear but with no type, and the probe does not report OK.
"""

import os
import random
import re
import shutil
import sys

import toolstest as t

SPY = os.path.join(t.TOP, "tools/lcm-spy")


def spy(url, jar, timeout_s, channels):
    probe = t.env("DR_SPYPROBE_JAR")
    spec = ",".join("%s:%s" % (ch, cls) for ch, cls in channels.items())
    # -a -n N: a free display from a random N on, so parallel xvfb-runs rarely race for one
    server = str(random.randrange(100, 5000))
    return t.run(["xvfb-run", "-a", "-n", server, SPY, "--lcm-url=" + url],
                 timeout=timeout_s + 40,
                 env_extra={"DR_LCMTYPES_JAR": jar,
                            "JAVA_TOOL_OPTIONS":
                                "-javaagent:%s=channels=%s;timeout=%d" % (probe, spec, timeout_s)})


def rows(stdout, tag):
    out = {}
    for line in stdout.splitlines():
        f = line.split("\t")
        if f[0] == tag and len(f) >= 3:
            out[f[1]] = f[2:]
    return out


def main():
    work = t.workdir()
    if not shutil.which("xvfb-run"):
        t.check(False, "xvfb-run is installed (tools/bootstrap: xvfb)")
        return t.end()
    types_jar = t.env("DR_LCMTYPES_JAR")
    url = t.lcm_url()
    pub = t.start([t.env("DR_FIXTURE_PUB"), "--url", url, "--rounds", "0", "--period-ms", "20"])
    try:
        p = spy(url, types_jar, 40, t.CHANNELS)
        out = p.stdout
        t.check(p.returncode == 0 and "SPYPROBE: OK" in out,
                "lcm-spy shows every devreach channel decoded",
                "rc %d\n%s%s" % (p.returncode, out, p.stderr[-3000:]))
        m = re.search(r"Found (\d+) LCM types", out)
        t.check(m is not None and int(m.group(1)) >= len(t.CHANNELS),
                "lcm-spy's class-path scan found the devreach types", out)
        t.check("Unrecognized option" not in p.stderr, "Java 17 accepts the launch",
                p.stderr[-2000:])
        t.check("types jar " + types_jar in p.stderr, "the launcher says which jar it uses",
                p.stderr[-2000:])
        final = rows(out, "SPYFINAL")
        for ch, cls in t.CHANNELS.items():
            r = final.get(ch)
            t.check(r is not None and r[0] == cls.split(".")[-1] and int(r[1]) > 0
                    and r[-1].strip() == "0",
                    "%s listed as %s with messages, none undecodable" % (ch, cls), r)

        # lcm-spy's own decoded objects: the fixture's fields, recomputed from utime.
        last = {}
        for l in out.splitlines():
            f = l.split("\t")
            if f[0] == "SPYLAST" and len(f) == 4:
                last[f[1]] = (f[2], dict(kv.split("=", 1) for kv in f[3].split(";")))
        for ch, cls in t.CHANNELS.items():
            got = last.get(ch)
            t.check(got is not None and got[0] == cls, "lcm-spy decoded %s into %s" % (ch, cls),
                    got)
            if got is None:
                continue
            v = got[1]
            k = (int(v["utime"]) - 1000000) // 20000
            want = {"DEVREACH_FIXATION": ("seq", k), "DEVREACH_GAZE": ("seq", k),
                    "DEVREACH_STATUS": ("trials", k // 10), "DEVREACH_TRIAL": ("trial", k // 10),
                    "DEVREACH_MAP_CELL": ("index", (k * 37) % 1024),
                    "DEVREACH_SIM_TRUTH": ("trial", k // 10)}[ch]
            t.check(v.get(want[0]) == str(want[1]),
                    "%s.%s in lcm-spy is the value the fixture published" % (ch, want[0]), v)
        windows = [l.split("\t", 1)[1] for l in out.splitlines() if l.startswith("SPYWINDOW\t")]
        t.check(all(ch in windows for ch in t.CHANNELS),
                "lcm-spy opens a viewer window for each channel", windows)

        # Negative control: the probe's jar holds no LCM type.
        p = spy(url, t.env("DR_SPYPROBE_JAR"), 6, t.CHANNELS)
        t.check(p.returncode == 3 and "SPYPROBE: TIMEOUT" in p.stdout,
                "without the types the probe does not report the channels decoded",
                "rc %d\n%s\n%s" % (p.returncode, p.stdout, p.stderr[-1500:]))
        seen = rows(p.stdout, "SPYROW")
        t.check(set(t.CHANNELS) <= set(seen) and
                all(seen[ch][0].strip() != cls.split(".")[-1] for ch, cls in t.CHANNELS.items()),
                "without the types the channels appear, undecoded", p.stdout)
    finally:
        t.stop(pub, timeout=5)

    p = t.run([SPY, "--print-jar"], env_extra={"DR_LCMTYPES_JAR": types_jar})
    t.check(p.returncode == 0 and p.stdout.strip() == types_jar, "--print-jar", p.stdout)
    p = t.run([SPY, "--print-jar"], env_extra={"DR_LCMTYPES_JAR": os.path.join(work, "no.jar")})
    t.check(p.returncode == 1 and "no such file" in p.stderr, "a missing DR_LCMTYPES_JAR is named",
            p.stderr)
    # No jar in build/: the launcher makes one (lcm-gen -j, javac) in its cache folder.
    clone = os.path.join(work, "clone")
    os.makedirs(os.path.join(clone, "tools", "lcmtypes"))
    shutil.copy(SPY, os.path.join(clone, "tools", "lcm-spy"))
    for f in os.listdir(os.path.join(t.TOP, "tools", "lcmtypes")):
        if f.endswith(".lcm"):
            shutil.copy(os.path.join(t.TOP, "tools", "lcmtypes", f),
                        os.path.join(clone, "tools", "lcmtypes"))
    cache_env = {"XDG_CACHE_HOME": os.path.join(work, "cache"), "DR_LCMTYPES_JAR": ""}
    p = t.run([os.path.join(clone, "tools", "lcm-spy"), "--print-jar"], env_extra=cache_env)
    jar = p.stdout.strip()
    t.check(p.returncode == 0 and jar.startswith(os.path.join(work, "cache")) and
            os.path.isfile(jar), "without a build the launcher makes the types jar", p.stderr)
    if os.path.isfile(jar):
        import zipfile
        names = set(zipfile.ZipFile(jar).namelist())
        t.check(all("devreach/%s.class" % c.split(".")[1] in names for c in t.CHANNELS.values()),
                "the jar it made holds the six devreach classes", sorted(names))
    p = t.run([SPY], env_extra={"DISPLAY": "", "WAYLAND_DISPLAY": ""})
    t.check(p.returncode == 1 and "no display" in p.stderr, "no display: a clear error",
            p.stderr)
    p = t.run([SPY, "--help"])
    t.check(p.returncode == 0 and "tools/lcm-spy" in p.stdout, "--help", p.stdout)
    # What the launcher works around (informational: Debian may fix its script one day).
    r = t.run(["/usr/bin/lcm-spy", "--help"], timeout=20, env_extra={"JDK_JAVA_OPTIONS": ""})
    print("stock /usr/bin/lcm-spy without the workaround: rc %d%s" % (
        r.returncode, " (Unrecognized option: -Xincgc)" if "Unrecognized option" in r.stderr else ""))
    return t.end()


if __name__ == "__main__":
    sys.exit(main())
