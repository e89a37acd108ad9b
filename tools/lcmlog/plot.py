"""plot.py: PNG plots of a recorded devreach session (an LCM log). Run it as tools/lcmlog/plot.

  tools/lcmlog/plot LOG                       every plot (same as: plot all LOG)
  tools/lcmlog/plot trajectory LOG            hand path in the plane and joint angles vs time
  tools/lcmlog/plot activations LOG           ramped activations C_t (Eq. 11) and joint torques
  tools/lcmlog/plot map LOG                   the motor-motor map filling in (Eq. 16)
  tools/lcmlog/plot trials LOG                the reaching error trial after trial
  tools/lcmlog/plot info LOG                  what the log holds (events per channel, time span)

PNGs go to --out-dir (default: <LOG without .lcm>-plots/). Exit status: 0 done, 2 bad command
line, 3 a log that cannot be used (missing, not an LCM log, truncated, unknown channels, other
types), 4 the log lacks the channel a plot needs, 5 the PNGs cannot be written.
"""

import argparse
import math
import os
import sys

import devreach_log as dl

EXIT_BAD_LOG = 3
EXIT_NO_DATA = 4
EXIT_OUTPUT = 5

PLOTS = ("trajectory", "activations", "map", "trials")


class NoData(Exception):
    """The log lacks what a plot needs."""


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


# The two clocks of a session: the firmware stamps its messages with its clock, the simulator
# with simulated time. Each time axis uses the earliest utime of its own clock as origin; the
# recorder's timestamps (one clock for all) pair messages across the two.
FW = ("DEVREACH_STATUS", "DEVREACH_TRIAL", "DEVREACH_MAP_CELL", "DEVREACH_GAZE")
SIM = ("DEVREACH_SIM_TRUTH", "DEVREACH_FIXATION")


def _t0(s, channels):
    """The earliest message utime (us) on channels: the origin of their time axes."""
    ts = [m.utime for ch in channels for _, m in s.events[ch]]
    return min(ts) if ts else 0


def _secs(msgs, t0):
    return [(m.utime - t0) * 1e-6 for m in msgs]


def _title(fig, what, s):
    fig.suptitle("devreach: %s\n%s" % (what, os.path.basename(s.path)), fontsize=12)


def plot_trajectory(s, out, args):
    """Hand path in the plane (DEVREACH_SIM_TRUTH) or in joint space, and q(t)."""
    truth = s.messages("DEVREACH_SIM_TRUTH")
    status = s.messages("DEVREACH_STATUS")
    if not truth and not status:
        raise NoData("no DEVREACH_SIM_TRUTH or DEVREACH_STATUS events: no trajectory to draw")
    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 5.5))
    _title(fig, "arm trajectory", s)
    if truth:
        x = [m.hand_mm[0] for m in truth]
        y = [m.hand_mm[1] for m in truth]
        sc = ax1.scatter(x, y, c=_secs(truth, _t0(s, SIM)), s=4, cmap="viridis")
        clock = "simulator's clock"
        ax1.plot(x, y, color="0.7", linewidth=0.5, zorder=0)
        tx = {}
        for m in truth:  # the simulator sends NaN while no target is shown
            if math.isfinite(m.target_mm[0]) and math.isfinite(m.target_mm[1]):
                tx.setdefault((round(m.target_mm[0], 1), round(m.target_mm[1], 1)), m.trial)
        ax1.scatter([p[0] for p in tx], [p[1] for p in tx], marker="x", color="red", s=60,
                    label="targets (%d)" % len(tx))
        ax1.plot([0], [0], marker="o", color="black", label="shoulder")
        ax1.set_xlabel("hand x (mm, shoulder frame)")
        ax1.set_ylabel("hand y (mm, shoulder frame)")
        ax1.set_title("hand path in the plane (simulator's truth)")
        ax1.set_aspect("equal", adjustable="datalim")
        ax1.legend(loc="best", fontsize=8)
    else:
        q0 = [m.q_rad[0] for m in status]
        q1 = [m.q_rad[1] for m in status]
        sc = ax1.scatter(q0, q1, c=_secs(status, _t0(s, FW)), s=4, cmap="viridis")
        clock = "firmware's clock"
        ax1.set_xlabel("shoulder angle q1 (rad)")
        ax1.set_ylabel("elbow angle q2 (rad)")
        ax1.set_title("joint-space path (no DEVREACH_SIM_TRUTH in the log)")
    fig.colorbar(sc, ax=ax1, label="time (s, %s)" % clock)
    ax1.grid(True, alpha=0.3)

    src = status if status else truth
    ts = _secs(src, _t0(s, FW if status else SIM))
    ax2.plot(ts, [m.q_rad[0] for m in src], label="shoulder q1")
    ax2.plot(ts, [m.q_rad[1] for m in src], label="elbow q2")
    ax2.set_xlabel("time (s, %s)" % ("firmware's clock" if status else "simulator's clock"))
    ax2.set_ylabel("joint angle (rad)")
    ax2.set_title("joint angles (%s)" % ("DEVREACH_STATUS" if status else "DEVREACH_SIM_TRUTH"))
    ax2.grid(True, alpha=0.3)
    ax2.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def plot_activations(s, out, args):
    """C_t of the four primitives (Eq. 11) and the commanded torques vs time."""
    status = s.messages("DEVREACH_STATUS")
    if not status:
        raise NoData("no DEVREACH_STATUS events: no activations to draw")
    t0 = _t0(s, FW)
    ts = _secs(status, t0)
    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(12, 7), sharex=True)
    _title(fig, "activations and torques", s)
    for i in range(4):
        ax1.plot(ts, [m.c[i] for m in status], label="C%d" % (i + 1), linewidth=1)
    trials = s.messages("DEVREACH_TRIAL")
    if 0 < len(trials) <= 60:
        for m in trials:
            ax1.axvline((m.utime - t0) * 1e-6, color="0.85", linewidth=0.8, zorder=0)
    ax1.set_ylabel("ramped activation C_t (1)")
    ax1.set_title("activations of the four motor primitives (Eq. 11)"
                  + ("; grey: end of a trial" if 0 < len(trials) <= 60 else ""))
    ax1.grid(True, alpha=0.3)
    ax1.legend(loc="upper right", fontsize=8, ncol=4)
    ax2.plot(ts, [m.torque_nm[0] for m in status], label="shoulder")
    ax2.plot(ts, [m.torque_nm[1] for m in status], label="elbow")
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("commanded torque (N m)")
    ax2.set_title("joint torques")
    ax2.grid(True, alpha=0.3)
    ax2.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def _map_shape(args):
    n_pan = args.map_pan or args.map_size
    n_tilt = args.map_tilt or args.map_size
    return n_pan, n_tilt


def plot_map(s, out, args):
    """Visited cells vs time and the visit counts of the map at four moments (Eq. 16)."""
    import numpy as np
    cells = s.messages("DEVREACH_MAP_CELL")
    if not cells:
        raise NoData("no DEVREACH_MAP_CELL events: no map to draw")
    n_pan, n_tilt = _map_shape(args)
    n = n_pan * n_tilt
    bad = [m.index for m in cells if not 0 <= m.index < n]
    if bad:
        raise NoData("DEVREACH_MAP_CELL index %d is outside a %d x %d map (%d such events): "
                     "pass the firmware's map size with --map-size (or --map-pan, --map-tilt)"
                     % (bad[0], n_pan, n_tilt, len(bad)))
    t0 = _t0(s, FW)
    ts = _secs(cells, t0)
    seen = set()
    visited = []
    for m in cells:
        seen.add(m.index)
        visited.append(len(seen))
    plt = _plt()
    fig = plt.figure(figsize=(14, 7.5))
    _title(fig, "motor-motor map filling in", s)
    gs = fig.add_gridspec(2, 4, height_ratios=[1, 1.3])
    ax = fig.add_subplot(gs[0, :])
    ax.step(ts, visited, where="post", label="cells updated in this log (DEVREACH_MAP_CELL)")
    status = s.messages("DEVREACH_STATUS")
    if status:
        ax.plot(_secs(status, t0), [m.visited_cells for m in status], linestyle="--",
                label="visited cells reported by the firmware (DEVREACH_STATUS)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("visited cells (of %d)" % n)
    ax.set_title("cells visited over time")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    grids = []
    tmax = ts[-1]
    marks = [tmax * f for f in (0.25, 0.5, 0.75, 1.0)]
    grid = np.zeros((n_tilt, n_pan))
    j = 0
    for mark in marks:
        while j < len(cells) and ts[j] <= mark:
            m = cells[j]
            grid[m.index // n_pan, m.index % n_pan] = m.visits
            j += 1
        grids.append(grid.copy())
    vmax = max(1.0, float(grids[-1].max()))
    im = None
    for k, (mark, g) in enumerate(zip(marks, grids)):
        a = fig.add_subplot(gs[1, k])
        im = a.imshow(np.ma.masked_equal(g, 0), origin="lower", cmap="viridis", vmin=0,
                      vmax=vmax, interpolation="nearest",
                      extent=(-0.5, n_pan - 0.5, -0.5, n_tilt - 0.5))
        a.set_facecolor("0.92")
        a.set_title("t = %.1f s: %d cells" % (mark, int((g > 0).sum())), fontsize=10)
        a.set_xlabel("pan cell index")
        if k == 0:
            a.set_ylabel("tilt cell index")
    fig.subplots_adjust(left=0.06, right=0.9, top=0.88, bottom=0.08, hspace=0.45, wspace=0.3)
    bottom = fig.axes[-1].get_position()
    cax = fig.add_axes((0.92, bottom.y0, 0.012, bottom.height))
    fig.colorbar(im, cax=cax, label="visits (grey: never updated)")
    fig.savefig(out, dpi=100)
    plt.close(fig)


# The paper's Table 1: endpoint error (mm, mean and s.d.) after 0, 51 and 134 training trials.
PAPER_TABLE1 = ((0, 77.8, 15.0), (51, 39.5, 12.0), (134, 28.8, 8.9))

MODES = {0: ("train", "tab:blue", "o"), 1: ("evaluate", "tab:orange", "s"),
         2: ("track", "tab:green", "^")}


def _error_panel(ax, trials, err, ylabel, title):
    """Scatter err(m) per trial by mode, timeouts circled, with a running mean."""
    for mode, (name, color, marker) in MODES.items():
        ms = [m for m in trials if m.mode == mode]
        if ms:
            ax.scatter([m.trial for m in ms], [err(m) for m in ms], s=14, color=color,
                       marker=marker, label="%s (%d)" % (name, len(ms)))
    other = [m for m in trials if m.mode not in MODES]
    if other:
        ax.scatter([m.trial for m in other], [err(m) for m in other], s=14, color="0.5",
                   label="mode ? (%d)" % len(other))
    timeouts = [m for m in trials if not m.settled]
    if timeouts:
        ax.scatter([m.trial for m in timeouts], [err(m) for m in timeouts], s=60,
                   facecolors="none", edgecolors="red", label="settle timeout (%d)" % len(timeouts))
    if len(trials) >= 2:
        w = max(1, min(20, len(trials) // 5))
        es = [err(m) for m in trials]
        mean = [sum(es[max(0, i - w + 1):i + 1]) / len(es[max(0, i - w + 1):i + 1])
                for i in range(len(es))]
        ax.plot([m.trial for m in trials], mean, color="black", linewidth=1.2,
                label="running mean of %d" % w)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)


def _truth_at_trials(s):
    """For each DEVREACH_TRIAL, the last DEVREACH_SIM_TRUTH the recorder got before it (None if
    none): paired by the recorder's timestamps, the firmware and the simulator having clocks of
    their own."""
    import bisect
    truth = s.events["DEVREACH_SIM_TRUTH"]
    ts = [t for t, _ in truth]
    out = []
    for t, m in s.events["DEVREACH_TRIAL"]:
        i = bisect.bisect_right(ts, t) - 1
        out.append(truth[i][1] if i >= 0 else None)
    return out


def plot_trials(s, out, args):
    """Per trial: endpoint error (mm, simulator's truth, the paper's Table 1 measure) when the
    log has DEVREACH_SIM_TRUTH, error |hand - target| in head angles, and the reach duration."""
    trials = s.messages("DEVREACH_TRIAL")
    if not trials:
        raise NoData("no DEVREACH_TRIAL events: no trials to draw")
    truth = _truth_at_trials(s)
    with_mm = [(m, tr) for m, tr in zip(trials, truth) if tr is not None and
               all(math.isfinite(v) for v in tuple(tr.hand_mm) + tuple(tr.target_mm))]
    n = 3 if with_mm else 2
    plt = _plt()
    fig, axes = plt.subplots(n, 1, figsize=(12, 3.4 * n + 0.6), sharex=True)
    _title(fig, "trial errors", s)
    k = 0
    if with_mm:
        mm = {id(m): math.hypot(tr.hand_mm[0] - tr.target_mm[0], tr.hand_mm[1] - tr.target_mm[1])
              for m, tr in with_mm}
        ax = axes[0]
        _error_panel(ax, [m for m, _ in with_mm], lambda m: mm[id(m)],
                     "endpoint error (mm)",
                     "distance hand - target at the end of each reach (simulator's truth)")
        ax.errorbar([p[0] for p in PAPER_TABLE1], [p[1] for p in PAPER_TABLE1],
                    yerr=[p[2] for p in PAPER_TABLE1], fmt="D", color="purple", capsize=4,
                    label="paper, Table 1: evaluation after 0, 51, 134 training trials")
        ax.legend(loc="upper right", fontsize=8)
        k = 1
    seen = [m for m in trials if not (m.hand_pan_rad == 0.0 and m.hand_tilt_rad == 0.0)]
    unseen = len(trials) - len(seen)
    _error_panel(axes[k], seen,
                 lambda m: math.hypot(m.hand_pan_rad - m.target_pan_rad,
                                      m.hand_tilt_rad - m.target_tilt_rad),
                 "|hand - target| (rad of head angle)",
                 "error seen by the head: fixation of the hand vs of the target" +
                 ("; %d trials without a hand fixation left out" % unseen if unseen else ""))
    axes[k].legend(loc="upper right", fontsize=8)
    ax = axes[-1]
    ax.plot([m.trial for m in trials], [m.duration_us * 1e-3 for m in trials], marker=".",
            linestyle="-", linewidth=0.6)
    ax.set_xlabel("trial")
    ax.set_ylabel("command to settle (ms)")
    ax.set_title("reach duration")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


DRAW = {"trajectory": plot_trajectory, "activations": plot_activations, "map": plot_map,
        "trials": plot_trials}


def info(s, args):
    rec = [t for ch in s.events for t, _ in s.events[ch]]
    print("%s: %d events over %.3f s of the recorder's clock" % (
        s.path, s.n_events, (max(rec) - min(rec)) * 1e-6 if rec else 0.0))
    for name, group in (("firmware", FW), ("simulator", SIM)):
        ts = [m.utime for ch in group for _, m in s.events[ch]]
        if ts:
            print("  %s messages span %.3f s of the %s's clock" % (
                name, (max(ts) - min(ts)) * 1e-6, name))
    for ch, n in sorted(s.counts().items()):
        print("  %-20s %8d  devreach.%s" % (ch, n, dl.CHANNELS[ch]))
    for ch, n in sorted(s.unknown.items()):
        print("  %-20s %8d  (not a devreach channel, skipped)" % (ch, n))
    return 0


def _out_dir(args):
    if args.out_dir:
        return args.out_dir
    stem = args.log[:-4] if args.log.endswith(".lcm") else args.log
    return stem + "-plots"


def run(args):
    try:
        s = dl.read_log(args.log, skip_unknown=args.skip_unknown,
                        allow_truncated=args.allow_truncated)
    except dl.LogError as e:
        print("plot: error: %s" % e, file=sys.stderr)
        return EXIT_BAD_LOG
    for w in s.warnings:
        print("plot: warning: %s" % w, file=sys.stderr)
    if args.cmd == "info":
        return info(s, args)
    names = PLOTS if args.cmd == "all" else (args.cmd,)
    out_dir = _out_dir(args)
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        print("plot: error: cannot make the output folder %s: %s" % (out_dir, e.strerror),
              file=sys.stderr)
        return EXIT_OUTPUT
    made, missing = [], []
    for name in names:
        out = os.path.join(out_dir, name + ".png")
        try:
            DRAW[name](s, out, args)
            made.append(out)
            print(out)
        except OSError as e:
            print("plot: error: cannot write %s: %s" % (out, e.strerror or e), file=sys.stderr)
            return EXIT_OUTPUT
        except NoData as e:
            missing.append(name)
            print("plot: %s: %s" % ("skipped " + name if args.cmd == "all" else "error", e),
                  file=sys.stderr)
    if not made:
        return EXIT_NO_DATA
    return 0


HELP = {
    "all": "every plot: trajectory, activations, map, trials (the ones the log has data for)",
    "trajectory": "hand path in the plane (DEVREACH_SIM_TRUTH; joint space without it) and "
                  "joint angles vs time (DEVREACH_STATUS)",
    "activations": "ramped activations C_t of the four primitives (Eq. 11) and the joint "
                   "torques vs time (DEVREACH_STATUS)",
    "map": "the motor-motor map filling in: visited cells vs time and the visit counts at "
           "25/50/75/100%% of the session (DEVREACH_MAP_CELL, Eq. 16)",
    "trials": "per trial, by mode: the endpoint error in mm at the end of the reach (from "
              "DEVREACH_SIM_TRUTH, the paper's Table 1 measure, with its values), the error "
              "|hand - target| in head angles, and the reach duration (DEVREACH_TRIAL)",
    "info": "print the events per channel and the time span of the log",
}


def parser():
    p = argparse.ArgumentParser(
        prog="tools/lcmlog/plot",
        description="PNG plots of a recorded devreach session (an LCM log written by "
                    "lcm-logger, e.g. by tools/lcmlog/record). 'plot LOG' makes every plot.",
        epilog="exit status: 0 done, 2 bad command line, 3 unusable log (missing, not an LCM "
               "log, truncated, unknown channels, other LCM types), 4 no data for the plot, "
               "5 cannot write the PNGs",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", metavar="COMMAND")
    for name in ("all",) + PLOTS + ("info",):
        sp = sub.add_parser(name, help=HELP[name], description=HELP[name] + ".")
        sp.add_argument("log", metavar="LOG", help="the LCM log file")
        sp.add_argument("-o", "--out-dir", metavar="DIR",
                        help="where the PNGs go (default: LOG without .lcm, plus -plots)")
        sp.add_argument("--skip-unknown", action="store_true",
                        help="ignore channels that are not devreach's instead of failing")
        sp.add_argument("--allow-truncated", action="store_true",
                        help="use the complete events of a truncated log instead of failing")
        if name in ("all", "map"):
            sp.add_argument("--map-size", type=int, default=32, metavar="N",
                            help="cells per side of the map (default 32: firmware default)")
            sp.add_argument("--map-pan", type=int, default=0, metavar="N",
                            help="pan cells (default: --map-size)")
            sp.add_argument("--map-tilt", type=int, default=0, metavar="N",
                            help="tilt cells (default: --map-size)")
    return p


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    cmds = ("all",) + PLOTS + ("info",)
    if argv and argv[0] not in cmds and argv[0] not in ("-h", "--help"):
        argv.insert(0, "all")  # plot LOG == plot all LOG
    p = parser()
    args = p.parse_args(argv)
    if not args.cmd:
        p.print_help(sys.stderr)
        return 2
    if hasattr(args, "map_size"):
        for k in ("map_size", "map_pan", "map_tilt"):
            v = getattr(args, k)
            if v < 0 or v > 4096 or (k == "map_size" and v == 0):
                p.error("--%s must be between 1 and 4096" % k.replace("_", "-"))
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
