#!/usr/bin/env python3
"""plot_adapt.py: the body-change suite's PNG (issue 18) from bench_adapt's --csv.

For each change, the mean error over the seeds against the training trials after the change,
one line per learner, with its mean recovery threshold (max(1.5 x the pre-change error, the
changed body's oracle floor)) dotted and a bar chart of the trials to recovery of the mean
curve. Run with the project's venv:
  build/release/tools/bench/bench_adapt 1-5 --csv out/bench_adapt.csv
  .venv/bin/python tools/bench/plot_adapt.py out/bench_adapt.csv out/bench_adapt.png
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        print("usage: plot_adapt.py BENCH_ADAPT.csv OUT.png", file=sys.stderr)
        return 2
    curves = defaultdict(lambda: defaultdict(list))  # (learner, change) -> trials -> [mm]
    thr = defaultdict(dict)  # (learner, change) -> seed -> threshold
    with open(argv[1], newline="") as f:
        for row in csv.DictReader(f):
            key = (row["learner"], row["change"])
            curves[key][int(row["trials_after_change"])].append(float(row["mean_mm"]))
            thr[key][row["seed"]] = float(row["threshold_mm"])
    changes = sorted({c for _, c in curves}, key=lambda c: list(dict.fromkeys(
        c2 for _, c2 in curves)).index(c))
    learners = list(dict.fromkeys(l for l, _ in curves))
    colours = {"devreach": "tab:blue", "paper": "tab:orange", "devreach-off": "tab:grey"}
    n = len(changes)
    cols = 4
    rows = (n + cols - 1) // cols + 1
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.2 * rows), squeeze=False)
    recov = defaultdict(dict)
    for i, ch in enumerate(changes):
        ax = axes[i // cols][i % cols]
        for ln in learners:
            key = (ln, ch)
            if key not in curves:
                continue
            ts = sorted(curves[key])
            mean = [sum(curves[key][t]) / len(curves[key][t]) for t in ts]
            mthr = sum(thr[key].values()) / len(thr[key])
            c = colours.get(ln, None)
            ax.plot(ts, mean, "o-", color=c, label="%s (%d seeds)" % (ln, len(thr[key])))
            ax.axhline(mthr, color=c, ls=":", lw=1)
            rec = next((t for t, m in zip(ts, mean) if m <= mthr), None)
            recov[ln][ch] = rec
        ax.set_title(ch.split("@")[0])
        ax.set_xlabel("trials after the change")
        ax.set_ylabel("error (mm)")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        if i == 0:
            ax.legend(fontsize=7)
    for j in range(n, (rows - 1) * cols):
        axes[j // cols][j % cols].axis("off")
    bar = plt.subplot2grid((rows, cols), (rows - 1, 0), colspan=cols, fig=fig)
    for r in range(cols):
        axes[rows - 1][r].axis("off")
    width = 0.8 / max(1, len(learners))
    xmax = max([t for key in curves for t in curves[key]] + [1])
    for k, ln in enumerate(learners):
        pts = [(i + k * width, recov[ln][ch]) for i, ch in enumerate(changes) if ch in recov[ln]]
        xs = [x for x, _ in pts]
        ys = [y for _, y in pts]
        bar.bar(xs, [y if y is not None else xmax + 10 for y in ys], width,
                color=colours.get(ln, None), label=ln)
        for x, y in zip(xs, ys):
            bar.text(x, (y if y is not None else xmax + 10) + 1,
                     str(y) if y is not None else "> %d" % xmax, ha="center", fontsize=7)
    bar.axhline(50, color="k", ls="--", lw=1, label="target: 50 trials")
    bar.set_xticks([i + width * (len(learners) - 1) / 2 for i in range(n)])
    bar.set_xticklabels([c.split("@")[0] for c in changes], fontsize=8)
    bar.set_ylabel("trials to recovery (mean curve)")
    bar.legend(fontsize=7)
    fig.suptitle("Body-change suite: error after each change, mean over seeds "
                 "(dotted: recovery threshold)")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
