#!/usr/bin/env python3
"""report.py: the PNG report of devreach-experiment, drawn the way the paper shows it.

usage: report.py OUT_DIR        reads OUT_DIR/results.json and OUT_DIR/csv/*.csv, writes
                                OUT_DIR/report/*.png; exit 0, or 1 naming what is missing

Figures (Metta, Sandini & Konczak 1999):
  fig06_10_map_planes.png   the four map planes C1..C4 over (tilt, pan) before and after training
  fig02_basis_joint.png     two basis fields as torque fields in joint coordinates (Fig. 2)
  fig03_basis_cartesian.png the same two as force fields in Cartesian coordinates (Fig. 3)
  fig11_reach.png           a reach in joint and Cartesian coordinates with its virtual
                            trajectory and torques / forces every 5 samples (Fig. 11)
  fig12_three_targets.png   the end-point paths to the three targets, before and after (Fig. 12)
  fig13_tracking.png        tracking the moving target before and after training (Fig. 13)
  learning_curve.png        error vs training trials beside the paper's Table 1 and the oracle
                            floor (and the adaptation curve after a body change, if any)
Needs numpy and matplotlib (tools/requirements.txt, in .venv)."""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DPI = 110


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def col(rows, key, cast=float):
    out = []
    for r in rows:
        v = r.get(key, "")
        out.append(cast(v) if v not in ("", None) else float("nan"))
    return np.array(out)


def save(fig, out, name):
    path = os.path.join(out, "report", name)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def learner_label(m):
    g = m["grid"]
    return "devreach, %s learner (%dx%d %s)" % (m["learner"], g[0], g[1], m["readout"])


# ---------------------------------------------------------------- Figs. 6 and 10: map planes
def fig_map_planes(out, res):
    paths = [("before training (reflexes only)", "map_before.csv"),
             ("after %d trials" % res["trials"], "map_after.csv")]
    have = [(t, os.path.join(out, "csv", p)) for t, p in paths
            if os.path.exists(os.path.join(out, "csv", p))]
    if not have:
        return None
    fig, axes = plt.subplots(len(have), 4, figsize=(13, 3.3 * len(have) + 0.6), squeeze=False)
    for row, (title, path) in enumerate(have):
        rows = read_csv(path)
        pi = col(rows, "pan_i", int).astype(int)
        ti = col(rows, "tilt_i", int).astype(int)
        npan, ntilt = pi.max() + 1, ti.max() + 1
        pan = col(rows, "pan_rad")
        tilt = col(rows, "tilt_rad")
        vis = col(rows, "visits")
        pan_deg = np.degrees([pan.min(), pan.max()])
        tilt_deg = np.degrees([tilt.min(), tilt.max()])
        dp = (pan_deg[1] - pan_deg[0]) / max(npan - 1, 1) / 2
        dt = (tilt_deg[1] - tilt_deg[0]) / max(ntilt - 1, 1) / 2
        for k in range(4):
            grid = np.full((npan, ntilt), np.nan)
            c = col(rows, "c%d" % (k + 1))
            for a, b, v, n in zip(pi, ti, c, vis):
                if n > 0:
                    grid[a, b] = v
            ax = axes[row][k]
            im = ax.imshow(grid, origin="lower", cmap="gray_r", vmin=0, vmax=1,
                           extent=[tilt_deg[0] - dt, tilt_deg[1] + dt,
                                   pan_deg[0] - dp, pan_deg[1] + dp], aspect="auto",
                           interpolation="nearest")
            ax.set_facecolor("#f3e9d2")
            if title.startswith("before"):
                sel = vis > 0
                ax.scatter(np.degrees(tilt[sel]), np.degrees(pan[sel]), s=90,
                           facecolors="none", edgecolors="r", linewidths=1.2,
                           label="visited cells (ATNR reflexes)")
                if k == 0:
                    ax.legend(loc="lower left", fontsize=7)
            ax.set_title("C%d, %s" % (k + 1, title), fontsize=9)
            ax.set_xlabel("head tilt (deg)")
            if k == 0:
                ax.set_ylabel("head pan (deg)")
            fig.colorbar(im, ax=ax, fraction=0.046, pad=0.03, label="activation")
    fig.suptitle("Motor-motor map C = f(q_head), Figs. 6 and 10 (grey: activation; "
                 "beige: never visited)", fontsize=11)
    fig.tight_layout()
    return save(fig, out, "fig06_10_map_planes.png")


# ---------------------------------------------------------------- Figs. 2 and 3: basis fields
def fig_basis(out):
    path = os.path.join(out, "csv", "basis.csv")
    if not os.path.exists(path):
        return []
    rows = read_csv(path)
    prim = col(rows, "prim", int).astype(int)
    made = []
    shown = [p for p in (1, 2) if (prim == p).any()]
    # joint coordinates
    fig, axes = plt.subplots(1, len(shown), figsize=(5.6 * len(shown), 5), squeeze=False)
    for ax, p in zip(axes[0], shown):
        sel = prim == p
        q1 = np.degrees(col(rows, "q1_rad")[sel])
        q2 = np.degrees(col(rows, "q2_rad")[sel])
        t1 = col(rows, "tau1_nm")[sel]
        t2 = col(rows, "tau2_nm")[sel]
        ax.quiver(q1, q2, t1, t2, np.hypot(t1, t2), cmap="viridis", angles="xy")
        e1 = np.degrees(col(rows, "eq1_rad")[sel][0])
        e2 = np.degrees(col(rows, "eq2_rad")[sel][0])
        ax.plot(e1, e2, "r*", ms=14, label="equilibrium point (Eq. 12)")
        ax.set_xlabel("joint 1, shoulder (deg)")
        ax.set_ylabel("joint 2, elbow (deg)")
        ax.set_title("basis field T%d (C%d = 1): torques (N m)" % (p, p))
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 2: basis fields in joint coordinates", fontsize=11)
    fig.tight_layout()
    made.append(save(fig, out, "fig02_basis_joint.png"))
    # Cartesian coordinates
    fig, axes = plt.subplots(1, len(shown), figsize=(5.6 * len(shown), 5), squeeze=False)
    for ax, p in zip(axes[0], shown):
        sel = prim == p
        x = col(rows, "x_mm")[sel]
        y = col(rows, "y_mm")[sel]
        fx = col(rows, "fx_n")[sel]
        fy = col(rows, "fy_n")[sel]
        ok = np.isfinite(fx) & np.isfinite(fy)
        mag = np.hypot(fx[ok], fy[ok])
        # clip the few huge forces near singular postures so the field stays readable
        lim = np.percentile(mag, 95) if mag.size else 1.0
        s = np.minimum(1.0, lim / np.maximum(mag, 1e-9))
        ax.quiver(x[ok], y[ok], fx[ok] * s, fy[ok] * s, mag, cmap="viridis", angles="xy")
        ex = col(rows, "eqx_mm")[sel][0]
        ey = col(rows, "eqy_mm")[sel][0]
        ax.plot(ex, ey, "r*", ms=14, label="equilibrium point")
        ax.plot(0, 0, "ks", ms=7, label="shoulder")
        ax.set_aspect("equal")
        ax.set_xlabel("x, forward (mm)")
        ax.set_ylabel("y, to the side (mm)")
        ax.set_title("basis field F%d = J^-T T%d: forces (N)" % (p, p))
        ax.legend(loc="best", fontsize=8)
    fig.suptitle("Fig. 3: the same basis fields in Cartesian coordinates (Eq. 7)", fontsize=11)
    fig.tight_layout()
    made.append(save(fig, out, "fig03_basis_cartesian.png"))
    return made


# ---------------------------------------------------------------- Fig. 11: one reach
def load_traj(out):
    path = os.path.join(out, "csv", "traj.csv")
    if not os.path.exists(path):
        return None
    return read_csv(path)


def traj_select(rows, tag, target):
    sel = [r for r in rows if r["tag"] == tag and int(r["target"]) == target]
    if not sel:
        return None
    keys = ["t_ms", "q1_rad", "q2_rad", "qv1_rad", "qv2_rad", "x_mm", "y_mm", "xv_mm",
            "yv_mm", "tau1_nm", "tau2_nm", "fx_n", "fy_n", "tx_mm", "ty_mm"]
    return {k: col(sel, k) for k in keys}


def fig_reach(out, rows, targets):
    if rows is None:
        return None
    tr = None
    for t in (1, 2, 3):
        tr = traj_select(rows, "after", t)
        if tr is not None:
            break
    if tr is None:
        return None
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 5.2))
    q1, q2 = np.degrees(tr["q1_rad"]), np.degrees(tr["q2_rad"])
    v1, v2 = np.degrees(tr["qv1_rad"]), np.degrees(tr["qv2_rad"])
    a.plot(q1, q2, ":", color="C0", lw=2, label="real trajectory")
    a.plot(v1, v2, "-", color="C3", lw=1.5, label="virtual trajectory (equilibrium, Eq. 12)")
    k = slice(None, None, max(1, len(q1) // 40))
    a.quiver(q1[k], q2[k], tr["tau1_nm"][k], tr["tau2_nm"][k], color="0.4", angles="xy",
             width=0.003, label="torque (N m)")
    a.plot(q1[0], q2[0], "ko", label="start (rest)")
    a.plot(q1[-1], q2[-1], "bx", ms=10, mew=2, label="final")
    a.set_xlabel("joint 1, shoulder (deg)")
    a.set_ylabel("joint 2, elbow (deg)")
    a.set_title("joint coordinates")
    a.legend(fontsize=8)
    x, y = tr["x_mm"], tr["y_mm"]
    b.plot(x, y, ":", color="C0", lw=2, label="real end-point path")
    b.plot(tr["xv_mm"], tr["yv_mm"], "-", color="C3", lw=1.5, label="virtual trajectory")
    fx, fy = tr["fx_n"][k], tr["fy_n"][k]
    ok = np.isfinite(fx) & np.isfinite(fy)
    b.quiver(x[k][ok], y[k][ok], fx[ok], fy[ok], color="0.4", angles="xy", width=0.003,
             label="force (N)")
    b.plot(x[-1], y[-1], "bx", ms=10, mew=2, label="final end point")
    half = 25.0
    b.add_patch(plt.Rectangle((tr["tx_mm"][0] - half, tr["ty_mm"][0] - half), 2 * half,
                              2 * half, fill=False, ec="g", lw=1.5, label="target (5 x 5 cm)"))
    b.plot(tr["tx_mm"][0], tr["ty_mm"][0], "g+", ms=12, mew=2, label="target centre")
    b.set_aspect("equal")
    b.set_xlabel("x, forward (mm)")
    b.set_ylabel("y, to the side (mm)")
    err = math.hypot(x[-1] - tr["tx_mm"][0], y[-1] - tr["ty_mm"][0])
    b.set_title("Cartesian coordinates (plane of the arm); error %.1f mm" % err)
    b.legend(fontsize=8)
    fig.suptitle("Fig. 11: a reach after training, %.2f s" % ((tr["t_ms"][-1] - tr["t_ms"][0])
                                                             / 1000.0), fontsize=11)
    fig.tight_layout()
    return save(fig, out, "fig11_reach.png")


# ---------------------------------------------------------------- Fig. 12: three targets
def fig_three(out, rows, res):
    if rows is None:
        return None
    tags = [t for t in ("before", "after") if any(r["tag"] == t for r in rows)]
    fig, axes = plt.subplots(1, len(tags), figsize=(5 * len(tags), 5.8), squeeze=False)
    styles = {1: "-", 2: "--", 3: "-."}
    for ax, tag in zip(axes[0], tags):
        for t in (1, 2, 3):
            tr = traj_select(rows, tag, t)
            if tr is None:
                continue
            ax.plot(tr["x_mm"], tr["y_mm"], styles[t], color="C%d" % t, lw=1.8,
                    label="reach to target %d" % t)
            ax.plot(tr["x_mm"][-1], tr["y_mm"][-1], "o", mfc="none", mec="C%d" % t, ms=10,
                    mew=2)
            ax.plot(tr["tx_mm"][0], tr["ty_mm"][0], "x", color="k", ms=10, mew=2)
            half = 25.0
            ax.add_patch(plt.Rectangle((tr["tx_mm"][0] - half, tr["ty_mm"][0] - half),
                                       2 * half, 2 * half, fill=False, ec="g", lw=0.8))
        ax.plot([], [], "ko", mfc="none", label="final end point")
        ax.plot([], [], "kx", label="target (5 x 5 cm)")
        ax.set_aspect("equal")
        ax.set_xlabel("x, forward (mm)")
        ax.set_ylabel("y, to the side (mm)")
        ax.set_title("%s training" % ("before" if tag == "before" else
                                      "after %d trials of" % res["trials"]))
        ax.legend(fontsize=8, loc="best")
    fig.suptitle("Fig. 12: end-point paths to the three calibrated targets (start at rest)",
                 fontsize=11)
    fig.tight_layout()
    return save(fig, out, "fig12_three_targets.png")


# ---------------------------------------------------------------- Fig. 13: tracking
def fig_track(out, res):
    path = os.path.join(out, "csv", "track.csv")
    if not os.path.exists(path):
        return None
    rows = read_csv(path)
    tags = [t for t in ("before", "after") if any(r["tag"] == t for r in rows)]
    if not tags:
        return None
    fig, axes = plt.subplots(1, len(tags), figsize=(5 * len(tags), 5.8), squeeze=False)
    for ax, tag in zip(axes[0], tags):
        sel = [r for r in rows if r["tag"] == tag]
        tx, ty = col(sel, "target_x_mm"), col(sel, "target_y_mm")
        hx, hy = col(sel, "hand_x_mm"), col(sel, "hand_y_mm")
        ax.plot(tx, ty, "-", color="g", lw=2, label="target (about 80 mm/s)")
        ax.plot(hx, hy, ":", color="C0", lw=2, label="end point")
        d = np.hypot(hx - tx, hy - ty)
        # distance to the target's path (segment from the first to the last target point)
        p0 = np.array([tx[0], ty[0]])
        p1 = np.array([tx[-1], ty[-1]])
        u = (p1 - p0) / max(np.linalg.norm(p1 - p0), 1e-9)
        rel = np.stack([hx, hy], 1) - p0
        along = np.clip(rel @ u, 0, np.linalg.norm(p1 - p0))
        dpath = np.linalg.norm(rel - np.outer(along, u), axis=1)
        half = len(d) // 2
        ax.set_title("%s training: to target %.0f mm, to path %.0f mm\n(means over the 2nd "
                     "half), final %.0f mm" % ("before" if tag == "before" else
                                               "after %d trials of" % res["trials"],
                                               np.nanmean(d[half:]), np.nanmean(dpath[half:]),
                                               d[-1]), fontsize=9)
        ax.annotate("start", (tx[0], ty[0]), xytext=(tx[0] - 40, ty[0] - 40), color="g",
                    arrowprops=dict(arrowstyle="->", color="g"))
        ax.annotate("", (tx[-1], ty[-1]), xytext=(0.8 * tx[-1] + 0.2 * tx[0],
                                                  0.8 * ty[-1] + 0.2 * ty[0]),
                    arrowprops=dict(arrowstyle="->", color="g", lw=2))
        ax.set_aspect("equal")
        ax.set_xlabel("x, forward (mm)")
        ax.set_ylabel("y, to the side (mm)")
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 13: tracking a moving target", fontsize=11)
    fig.tight_layout()
    return save(fig, out, "fig13_tracking.png")


# ---------------------------------------------------------------- learning curve
def fig_curve(out, res):
    adapts = [(res["map"], res.get("adaptation"))]
    adapts += [(c["map"], c.get("adaptation")) for c in res.get("compare", [])]
    adapts = [(m, a) for m, a in adapts if a is not None]
    have_adapt = bool(adapts)
    fig, axes = plt.subplots(1, 2 if have_adapt else 1, figsize=(13 if have_adapt else 7.5, 5),
                             squeeze=False)
    ax = axes[0][0]
    p = res["paper"]["checkpoints"]
    ax.errorbar([c["trials"] for c in p], [c["mean_mm"] for c in p],
                yerr=[c["sd_mm"] for c in p], fmt="ks--", capsize=4,
                label="paper (1999), Table 1")
    runs = [(res["map"], res["checkpoints"], res["oracle"])]
    runs += [(c["map"], c["checkpoints"], c["oracle"]) for c in res.get("compare", [])]
    for i, (m, cks, orc) in enumerate(runs):
        color = "C%d" % i
        ax.errorbar([c["trials"] for c in cks], [c["mean_mm"] for c in cks],
                    yerr=[c["sd_mm"] for c in cks], fmt="o-", color=color, capsize=4,
                    label=learner_label(m))
        if orc:
            ax.axhline(orc["mean_mm"], color=color, ls=":", lw=1.5,
                       label="oracle floor, %dx%d %s: %.1f mm" % (m["grid"][0], m["grid"][1],
                                                                m["readout"], orc["mean_mm"]))
    # training misses (every training reach) as a faint running mean
    path = os.path.join(out, "csv", "reaches.csv")
    if os.path.exists(path):
        rows = [r for r in read_csv(path) if r["phase"] == "train" and r["learner"] == "0"
                and int(r["trials"]) <= res["trials"]]
        if rows:
            t = col(rows, "trials")
            e = col(rows, "error_mm")
            order = np.argsort(t, kind="stable")
            t, e = t[order], e[order]
            w = max(1, min(15, len(e) // 5))
            run = np.convolve(e, np.ones(w) / w, mode="valid")
            ax.plot(t[w - 1:], run, "-", color="0.6", lw=1,
                    label="training reaches (noise on, random targets), running mean of %d" % w)
    ax.set_xlabel("training trials")
    ax.set_ylabel("reaching error (mm), mean ± s.d.")
    ax.set_ylim(bottom=0)
    ax.set_title("learning curve: %d seed(s), 3 targets x %d reaches"
                 % (len(res["seeds"]), res["protocol"]["reaches_per_target"]))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    if have_adapt:
        ax2 = axes[0][1]
        verdicts = []
        for i, (m, a) in enumerate(adapts):
            color = "C%d" % i
            cur = a["curve"]
            ax2.errorbar([c["trials_after_change"] for c in cur], [c["mean_mm"] for c in cur],
                         yerr=[c["sd_mm"] for c in cur], fmt="o-", color=color, capsize=3,
                         label=learner_label(m))
            ax2.axhline(a["pre_change_mean_mm"], color=color, ls=":", lw=1,
                        label="before the change: %.1f mm" % a["pre_change_mean_mm"])
            ax2.axhline(a["threshold_mm"], color=color, ls="--", lw=1,
                        label="%.2g x that: %.1f mm" % (a["recover_ratio"], a["threshold_mm"]))
            rec = a["recovered_after_trials"]
            if rec is None:
                verdicts.append("%s: not back in %d" % (m["learner"], a["extra_trials"]))
            elif rec == 0:
                verdicts.append("%s: stayed within %.2g x" % (m["learner"], a["recover_ratio"]))
            else:
                verdicts.append("%s: back after %d" % (m["learner"], rec))
        a = adapts[0][1]
        ax2.set_title("%s x %.3g after %d trials; %s" % (a["link"], a["scale"], a["at_trial"],
                                                        "; ".join(verdicts)), fontsize=9)
        ax2.set_xlabel("training trials after the body change")
        ax2.set_ylabel("reaching error (mm)")
        ax2.set_ylim(bottom=0)
        ax2.legend(fontsize=7)
        ax2.grid(alpha=0.3)
    fig.tight_layout()
    return save(fig, out, "learning_curve.png")


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: report.py OUT_DIR\n")
        return 2
    out = argv[1]
    try:
        with open(os.path.join(out, "results.json")) as f:
            res = json.load(f)
    except (OSError, ValueError) as e:
        sys.stderr.write("report.py: %s\n" % e)
        return 1
    os.makedirs(os.path.join(out, "report"), exist_ok=True)
    made = []
    rows = load_traj(out)
    targets = res["protocol"]["targets"]
    for fn in (lambda: fig_map_planes(out, res), lambda: fig_basis(out),
               lambda: fig_reach(out, rows, targets), lambda: fig_three(out, rows, res),
               lambda: fig_track(out, res), lambda: fig_curve(out, res)):
        r = fn()
        if isinstance(r, list):
            made += r
        elif r:
            made.append(r)
    for m in made:
        print("report.py: wrote %s" % m)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
