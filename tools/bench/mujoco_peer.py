#!/usr/bin/env python3
"""mujoco_peer.py: the peer of bench_sim's "arm alone" (issue 17): devreach's 2-link arm stepped
bare in MuJoCo (PyPI mujoco), from the same plant file as sim/arm.c builds its ODE model from.

Model, as sim/arm.c: two links on vertical hinges in the horizontal plane, no gravity; the upper
arm's mass at com_frac of its length with inertia_kgm2 about every axis; the forearm carries the
hand's point mass (one body: combined mass, centre of mass and inertia, as arm.c combines them);
joint stops q_min/q_max; viscous friction as joint damping, Coulomb friction as frictionloss
(MuJoCo's dry friction constraint: ODE's model uses tau_c tanh(qd / v_c) applied as a torque,
the closest built-in is this); the forearm's capsule and the hand's disc collide with the torso
box; the physics step is sim.dt_s. Torques: a joint PD towards a new posture every 2 s, as
bench_sim's arm alone, set every 10 steps from Python and held (mj_step(nstep=10)) so that the
Python loop stays out of the figure. The figure is CPU time per mj_step.

Usage: mujoco_peer.py [--plant FILE] [--seconds S]
Prints "mujoco: <us> us/step ..." (bench_sim reads that line)."""
import argparse
import configparser
import math
import sys
import time


def plant(path):
    cp = configparser.ConfigParser(inline_comment_prefixes=("#",))
    cp.read(path)

    def v(sec, key, default):
        if cp.has_option(sec, key):
            return [float(x) for x in cp.get(sec, key).split(",")]
        return default

    return {
        "link_mm": v("arm", "link_mm", [300, 300]),
        "mass_kg": v("arm", "mass_kg", [1.0, 0.8]),
        "inertia": v("arm", "inertia_kgm2", [0.0075, 0.006]),
        "com_frac": v("arm", "com_frac", [0.5, 0.5]),
        "hand_kg": v("arm", "hand_kg", [0.2])[0],
        "elbow_dir": v("arm", "elbow_dir", [1])[0],
        "viscous": v("arm", "viscous_nmsprad", [0.8, 0.5]),
        "coulomb": v("arm", "coulomb_nm", [0.08, 0.05]),
        "q_min": v("arm", "q_min_rad", [-1.6, 0.9]),
        "q_max": v("arm", "q_max_rad", [0.7, 2.9]),
        "q_rest": v("arm", "q_rest_rad", [-1.231, 2.462]),
        "link_r_mm": v("arm", "link_radius_mm", [20])[0],
        "link_z_mm": v("arm", "link_z_mm", [40])[0],
        "marker_r_mm": v("arm", "marker_radius_mm", [25])[0],
        "marker_h_mm": v("arm", "marker_height_mm", [2])[0],
        "body_min": v("body", "min_mm", [-250, -50]),
        "body_max": v("body", "max_mm", [-30, 350]),
        "body_h": v("body", "height_mm", [150])[0],
        "dt": v("sim", "dt_s", [0.001])[0],
    }


def mjcf(p):
    mm = 0.001
    l1, l2 = p["link_mm"][0] * mm, p["link_mm"][1] * mm
    z = p["link_z_mm"] * mm
    m1, m2, mh = p["mass_kg"][0], p["mass_kg"][1], p["hand_kg"]
    c1 = p["com_frac"][0] * l1
    c2 = p["com_frac"][1] * l2
    cc = (m2 * c2 + mh * l2) / (m2 + mh)
    i2 = p["inertia"][1] + m2 * (c2 - cc) ** 2 + mh * (l2 - cc) ** 2
    i1 = p["inertia"][0]
    r = p["link_r_mm"] * mm
    tip2 = l2 - (p["marker_r_mm"] + p["link_r_mm"]) * mm
    bx0, by0 = p["body_min"][0] * mm, p["body_min"][1] * mm
    bx1, by1 = p["body_max"][0] * mm, p["body_max"][1] * mm
    bh = p["body_h"] * mm
    axis2 = 1 if p["elbow_dir"] >= 0 else -1
    return f"""
<mujoco model="devreach-arm">
  <compiler angle="radian"/>
  <option timestep="{p['dt']}" gravity="0 0 0" integrator="Euler"/>
  <worldbody>
    <geom name="torso" type="box" pos="{(bx0 + bx1) / 2} {(by0 + by1) / 2} {bh / 2}"
          size="{(bx1 - bx0) / 2} {(by1 - by0) / 2} {bh / 2}" contype="1" conaffinity="2"/>
    <body name="upper" pos="0 0 {z}">
      <joint name="shoulder" type="hinge" axis="0 0 1" limited="true"
             range="{p['q_min'][0]} {p['q_max'][0]}" damping="{p['viscous'][0]}"
             frictionloss="{p['coulomb'][0]}"/>
      <inertial pos="{c1} 0 0" mass="{m1}" diaginertia="{i1} {i1} {i1}"/>
      <geom type="capsule" fromto="0 0 0 {l1} 0 0" size="{r}" contype="0" conaffinity="0"/>
      <body name="fore" pos="{l1} 0 0">
        <joint name="elbow" type="hinge" axis="0 0 {axis2}" limited="true"
               range="{p['q_min'][1]} {p['q_max'][1]}" damping="{p['viscous'][1]}"
               frictionloss="{p['coulomb'][1]}"/>
        <inertial pos="{cc} 0 0" mass="{m2 + mh}" diaginertia="{i2} {i2} {i2}"/>
        <geom type="capsule" fromto="0 0 0 {tip2} 0 0" size="{r}" contype="2" conaffinity="1"/>
        <geom type="cylinder" pos="{l2} 0 {p['marker_h_mm'] * mm / 2 - z}"
              size="{p['marker_r_mm'] * mm} {p['marker_h_mm'] * mm / 2}" contype="2"
              conaffinity="1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="shoulder" gear="1"/>
    <motor joint="elbow" gear="1"/>
  </actuator>
</mujoco>
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plant", default="sim/plants/default.ini")
    ap.add_argument("--seconds", type=float, default=12.0)
    a = ap.parse_args()
    try:
        import mujoco
    except ImportError as e:
        print(f"mujoco_peer: no mujoco here ({e}); pip install mujoco==4.1.0", file=sys.stderr)
        return 3
    p = plant(a.plant)
    m = mujoco.MjModel.from_xml_string(mjcf(p))
    d = mujoco.MjData(m)
    d.qpos[:] = p["q_rest"]
    mujoco.mj_forward(m, d)
    goals = [(0.6, 1.4), (1.5, 2.2)]
    chunk = 10
    n = int(round(a.seconds / p["dt"]))
    best = float("inf")
    for run in range(5):
        d.qpos[:] = p["q_rest"]
        d.qvel[:] = 0
        mujoco.mj_forward(m, d)
        steps = n // 5
        c0 = time.process_time()
        k = 0
        while k < steps:
            g = goals[(k // 2000) % 2]
            for j in range(2):
                d.ctrl[j] = 8.0 * (g[j] - d.qpos[j]) - 1.0 * d.qvel[j]
            mujoco.mj_step(m, d, nstep=chunk)
            k += chunk
        dc = time.process_time() - c0
        best = min(best, dc / k * 1e6)
    print(f"mujoco: {best:.3f} us/step (MuJoCo {mujoco.__version__}, bare mj_step of the same "
          f"2-link arm, dt {p['dt'] * 1e3:g} ms, CPU time, best of 5 runs of {n // 5} steps, "
          f"torques set every {chunk} steps; final q {d.qpos[0]:.3f} {d.qpos[1]:.3f} rad)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
