"""toolstest: the small harness of tests/tools/*.py (the Python drivers of the lcm-label tests).

Like tests/testlib.h: check(cond, what) records a check and prints the failures, end() prints
"<prog>: N passed, N failed" and returns the exit status. Paths come from the environment that
tests/tools/CMakeLists.txt gives each test (DR_TOP, DR_FIXTURE_PUB, DR_LCMTYPES_JAR, ...).
"""

import atexit
import os
import random
import signal
import subprocess
import sys
import time

_passed = 0
_failed = 0

TOP = os.environ.get("DR_TOP", os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
CHANNELS = {
    "DEVREACH_FIXATION": "devreach.fixation_t",
    "DEVREACH_GAZE": "devreach.gaze_request_t",
    "DEVREACH_STATUS": "devreach.arm_status_t",
    "DEVREACH_TRIAL": "devreach.trial_t",
    "DEVREACH_MAP_CELL": "devreach.map_cell_t",
    "DEVREACH_SIM_TRUTH": "devreach.sim_truth_t",
}


def env(name):
    v = os.environ.get(name)
    if not v:
        print("toolstest: %s is not set (run the test through ctest)" % name, file=sys.stderr)
        sys.exit(2)
    return v


def check(cond, what, detail=""):
    """Record one check; print it when it fails. Returns cond."""
    global _passed, _failed
    if cond:
        _passed += 1
    else:
        _failed += 1
        print("FAIL: %s%s" % (what, ("\n      " + str(detail).replace("\n", "\n      "))
                              if detail else ""))
    return bool(cond)


def end():
    print("%s: %d passed, %d failed" % (os.path.basename(sys.argv[0]), _passed, _failed))
    return 0 if _failed == 0 and _passed > 0 else 1


def workdir():
    """A fresh ./work folder (the ctest working directory holds the previous run's files)."""
    import shutil
    w = os.path.join(os.getcwd(), "work")
    shutil.rmtree(w, ignore_errors=True)
    os.makedirs(w)
    return w


def lcm_url():
    """A udpm URL on a port of its own, so tests running at the same time do not hear each other."""
    port = random.Random(os.getpid() * 1000003 + time.time_ns()).randrange(20000, 60000)
    return "udpm://239.255.76.67:%d?ttl=0" % port


def run(argv, timeout=60, env_extra=None, **kw):
    """Run argv to completion; returns CompletedProcess with text stdout and stderr."""
    e = dict(os.environ)
    if env_extra:
        e.update(env_extra)
    try:
        return subprocess.run(argv, capture_output=True, text=True, timeout=timeout, env=e, **kw)
    except OSError as x:  # not built, not executable
        return subprocess.CompletedProcess(argv, 127, "", "[toolstest: cannot run %s: %s]"
                                           % (argv[0], x))
    except subprocess.TimeoutExpired as t:
        def text(b):
            return b.decode("utf-8", "replace") if isinstance(b, bytes) else (b or "")
        return subprocess.CompletedProcess(argv, -999, text(t.stdout), text(t.stderr) +
                                           "\n[toolstest: timed out after %ds]" % timeout)


_started = []


def _stop_leftovers():
    """At exit (a failed check, an exception): stop every process start() made that still runs,
    so that no recorder or publisher outlives its test."""
    for p in _started:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
            try:
                p.wait(timeout=5)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


atexit.register(_stop_leftovers)


def start(argv, env_extra=None, **kw):
    """Start argv in the background (stdout and stderr piped); stopped at exit if still running."""
    e = dict(os.environ)
    if env_extra:
        e.update(env_extra)
    p = subprocess.Popen(argv, env=e, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, **kw)
    _started.append(p)
    return p


def stop(p, sig=signal.SIGINT, timeout=10):
    """Send sig to p and collect it: returns (returncode, stdout, stderr)."""
    if p.poll() is None:
        p.send_signal(sig)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    return p.returncode, out, err


def wait_for_file(path, timeout=5.0):
    t = time.time() + timeout
    while time.time() < t:
        if os.path.exists(path):
            return True
        time.sleep(0.05)
    return False


def read_events(path):
    """[(channel, data)] of an LCM log, read with the PyPI lcm module's EventLog."""
    import lcm
    log = lcm.EventLog(path, "r")
    out = [(ev.channel, bytes(ev.data)) for ev in log]
    log.close()
    return out


def is_subsequence(got, want):
    """got is want with some events missing (UDP loss), nothing changed or reordered."""
    it = iter(want)
    return all(any(g == w for w in it) for g in got)


def record_exact(path, rounds, want, period_ms=5, attempts=3):
    """record() until the recording equals want (the published events). UDP multicast may drop
    events when the machine is loaded: a recording that is want minus some events is retried;
    anything else (changed, reordered, extra events) is returned at once. Returns
    (recorder's returncode, its stderr, recorded events, attempts used)."""
    got = []
    for i in range(1, attempts + 1):
        rc, err = record(path, rounds, period_ms, expect_bytes=log_bytes(want))
        got = read_events(path)
        if got == want or rc != 0 or not is_subsequence(got, want):
            return rc, err, got, i
        print("toolstest: attempt %d lost %d of %d events (UDP); again" %
              (i, len(want) - len(got), len(want)))
    return rc, err, got, attempts


def fixture_log(path, rounds):
    """Write the fixture session (tests/tools/lcm_fixture_pub.c) straight into a log."""
    r = run([env("DR_FIXTURE_PUB"), "--log", path, "--rounds", str(rounds)])
    if r.returncode != 0:
        print("toolstest: lcm_fixture_pub --log failed: %s" % r.stderr, file=sys.stderr)
        sys.exit(1)
    return path


def log_bytes(events):
    """The size of an LCM log holding events [(channel, data)]: 28 header bytes per event."""
    return sum(28 + len(c) + len(d) for c, d in events)


def start_recorder(path, url):
    """tools/lcmlog/record on url into path, once lcm-logger is (very likely) subscribed: it
    creates the file first, then subscribes; on a loaded machine that takes a while."""
    if os.path.exists(path):
        os.remove(path)
    rec = start([os.path.join(TOP, "tools/lcmlog/record"), "-o", path, "--url", url])
    wait_for_file(path)
    time.sleep(1.0)
    return rec


def stop_recorder(rec, path, expect_bytes=None, settle=2.0, limit=20.0):
    """Stop the recorder once the log holds expect_bytes (or has not grown for settle seconds,
    at most limit): lcm-logger writes what it received every 100 ms, and a SIGINT sent while it
    is behind loses what is still in its socket. Returns (returncode, stderr)."""
    t_end = time.time() + limit
    last, last_change = -1, time.time()
    while time.time() < t_end:
        size = os.path.getsize(path) if os.path.exists(path) else 0
        if expect_bytes is not None and size >= expect_bytes:
            time.sleep(0.15)
            break
        if size != last:
            last, last_change = size, time.time()
        elif time.time() - last_change > settle:
            break
        time.sleep(0.1)
    rc, _, err = stop(rec)
    return rc, err


def record(path, rounds, period_ms=2, url=None, expect_bytes=None):
    """Record `rounds` fixture rounds published on LCM with tools/lcmlog/record (lcm-logger).
    Returns (recorder's returncode, its stderr)."""
    url = url or lcm_url()
    pub_exe = env("DR_FIXTURE_PUB")
    rec = start_recorder(path, url)
    pub = run([pub_exe, "--url", url, "--rounds", str(rounds),
               "--period-ms", str(period_ms)])
    rc, err = stop_recorder(rec, path, expect_bytes)
    if pub.returncode != 0:
        print("toolstest: publisher failed: %s" % pub.stderr, file=sys.stderr)
    return rc, err
