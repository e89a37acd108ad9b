#!/usr/bin/env python3
"""m4_profile.py: where a Cortex-M4 image's instructions go, per function (a benchmark aid,
not a test).

Runs an mps2-an386 image under
    qemu-system-arm -M mps2-an386 -icount shift=0,sleep=off -singlestep -d exec,nochain
(one trace line per executed instruction, named by QEMU after the ELF symbol it falls in),
for at most --max-insns instructions, and splits the trace into the invocations of the root
functions (default: dr_app_poll, dr_app_tick, dr_core_step, dr_core_on_fixation): a call is
the first instruction of a function (arm-none-eabi-nm) reached by a jump, it returns when the
caller's instruction after the call runs. For each root it prints the number of calls, the
mean and the worst, and per function the instructions inclusive (callees included) and self,
for the mean call and for the worst call. Tracing is slow (~1 us per instruction on these
machines): profile the first ticks of a run, or build an image that stops early.

Usage: m4_profile.py ELF [--max-insns N] [--root NAME ...] [--qemu PATH] [--nm PATH]
                     [--top N] [--call K ...] [--trace FILE (a saved trace instead of QEMU)]
"""
import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile

LINE = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (\S+)")


def symbols(nm, elf):
    """function name -> start address (Thumb bit cleared)"""
    out = subprocess.run([nm, "--defined-only", elf], capture_output=True, text=True,
                         check=True).stdout
    starts = {}
    for ln in out.splitlines():
        parts = ln.split()
        if len(parts) == 3 and parts[1] in "tTwW":
            starts[int(parts[0], 16) & ~1] = parts[2]
    return starts


def trace_lines(args):
    if args.trace:
        with open(args.trace) as f:
            yield from f
        return
    with tempfile.TemporaryDirectory() as d:
        fifo = os.path.join(d, "trace")
        os.mkfifo(fifo)
        cmd = [args.qemu, "-M", "mps2-an386", "-icount", "shift=0,sleep=off", "-nographic",
               "-monitor", "none", "-serial", "none", "-semihosting-config",
               "enable=on,target=native", "-singlestep", "-d", "exec,nochain", "-D", fifo,
               "-kernel", args.elf]
        q = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
        try:
            with open(fifo) as f:
                for n, ln in enumerate(f):
                    if n >= args.max_insns:
                        break
                    yield ln
        finally:
            q.kill()
            q.wait()


class Call:
    __slots__ = ("name", "caller", "ret_lo", "ret_hi", "incl", "self_")

    def __init__(self, name, caller, prev_pc):
        self.name, self.caller = name, caller
        self.ret_lo, self.ret_hi = prev_pc + 2, prev_pc + 4
        self.incl = collections.Counter()
        self.self_ = collections.Counter()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("elf")
    ap.add_argument("--max-insns", type=int, default=3_000_000)
    ap.add_argument("--root", action="append")
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--nm", default="arm-none-eabi-nm")
    ap.add_argument("--top", type=int, default=14)
    ap.add_argument("--trace")
    ap.add_argument("--call", type=int, action="append",
                    help="also list the functions of this call (index) of each root")
    args = ap.parse_args()
    roots = set(args.root or ["dr_app_poll", "dr_app_tick", "dr_core_step",
                              "dr_core_on_fixation"])
    starts = symbols(args.nm, args.elf)
    stack = []  # frames: [name, caller, ret_lo, ret_hi, root Call or None]
    active = []  # root Calls in progress (outermost first)
    done = collections.defaultdict(list)  # root -> [(total, incl, self)]
    prev_pc, prev_name, total = -8, "", 0
    for ln in trace_lines(args):
        m = LINE.match(ln)
        if not m:
            continue
        pc, name = int(m.group(1), 16), m.group(2)
        total += 1
        # a return: the instruction after a call site in the caller
        for i in range(len(stack) - 1, -1, -1):
            fr = stack[i]
            if name == fr[1] and fr[2] <= pc <= fr[3]:
                for f in stack[i:]:
                    if f[4] is not None:
                        c = active.pop()
                        done[c.name].append((sum(c.self_.values()), c.incl, c.self_))
                del stack[i:]
                break
        # a call (or a tail call): a function's first instruction reached by a jump
        if pc in starts and not (prev_name == name and 0 < pc - prev_pc <= 4):
            fname = starts[pc]
            c = None
            if fname in roots:
                c = Call(fname, prev_name, prev_pc)
                active.append(c)
            stack.append([fname, prev_name, prev_pc + 2, prev_pc + 4, c])
        if active:
            on = {f[0] for f in stack}
            for c in active:
                c.self_[name] += 1
                for f in on:
                    c.incl[f] += 1
        prev_pc, prev_name = pc, name
    print(f"m4_profile: {total} instructions traced ({args.elf})")
    for r in sorted(done):
        calls = done[r]
        n = len(calls)
        tot = [t for t, _, _ in calls]
        worst = max(range(n), key=lambda i: tot[i])
        print(f"\n== {r}: {n} calls, mean {sum(tot) / n:.0f}, worst {tot[worst]} "
              f"(call {worst}; call 0: {tot[0]})")
        mi, ms = collections.Counter(), collections.Counter()
        for _, inc, sf in calls:
            mi.update(inc)
            ms.update(sf)
        _, wi, ws = calls[worst]
        names = sorted(set(mi) | set(ms), key=lambda k: -(mi[k] + ms[k]))
        print(f"   {'function':34} {'mean incl':>9} {'mean self':>9} {'worst incl':>10} "
              f"{'worst self':>10}")
        for k in names[: args.top]:
            print(f"   {k:34} {mi[k] / n:9.0f} {ms[k] / n:9.0f} {wi[k]:10d} {ws[k]:10d}")
        extra = sorted(set(wi) - set(names[: args.top]), key=lambda k: -wi[k])[:6]
        for k in extra:
            print(f"   {k:34} {mi[k] / n:9.0f} {ms[k] / n:9.0f} {wi[k]:10d} {ws[k]:10d}")
        for k in args.call or []:
            if k < n:
                t, ci, cs = calls[k]
                print(f"   -- call {k}: {t} instructions; function: inclusive / self")
                for f in sorted(ci, key=lambda f: -ci[f])[: args.top]:
                    print(f"      {f:34} {ci[f]:6d} {cs[f]:6d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
