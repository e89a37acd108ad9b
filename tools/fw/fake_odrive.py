#!/usr/bin/env python3
"""fake_odrive.py: two pretend ODrive axes (CANSimple, nodes 0 and 1) on a SocketCAN interface,
for trying devreach-fw on vcan without the simulator. Uses tools/devreach.dbc (--odrive 0.6,
default) or tools/devreach-odrive05.dbc (--odrive 0.5) with cantools and python-can. Each axis
answers Set_Axis_State in its heartbeat (10 Hz; the layout of the version), sends encoder
estimates (--rate Hz) of a joint that integrates the commanded torque through a damped
first-order model, latches an error until Clear_Errors, and counts what it receives; at exit it
prints one summary line per axis. devreach-fw must run with the same --odrive.

usage: fake_odrive.py IFACE [--odrive 0.5|0.6] [--rate HZ] [--duration S] [--error-after S]
                      [--error-bits HEX]"""
import argparse
import os
import sys
import time

import can
import cantools

HERE = os.path.dirname(os.path.abspath(__file__))
DBC = os.path.join(HERE, "..", "devreach.dbc")
DBC05 = os.path.join(HERE, "..", "devreach-odrive05.dbc")
AXES = ("Shoulder", "Elbow")
REST = (-1.231, 2.462)  # rad, the firmware's default rest posture


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("iface")
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--duration", type=float, default=0.0)
    ap.add_argument("--odrive", choices=("0.5", "0.6"), default="0.6")
    ap.add_argument("--error-after", type=float, default=0.0,
                    help="latch an axis error on the elbow after S seconds (once; cleared by "
                         "Clear_Errors)")
    ap.add_argument("--error-bits", type=lambda s: int(s, 16), default=None,
                    help="the error's bits (hex; default WATCHDOG_TIMER_EXPIRED of the version)")
    a = ap.parse_args()
    v05 = a.odrive == "0.5"
    db = cantools.database.load_file(DBC05 if v05 else DBC)
    bits = a.error_bits if a.error_bits is not None else (0x800 if v05 else 0x01000000)
    raised = False
    bus = can.Bus(interface="socketcan", channel=a.iface)
    st = [dict(state=1, torque=0.0, q=REST[i], qd=0.0, torques=0, cmds=0, err=0) for i in range(2)]
    t0 = last_hb = last_est = time.monotonic()
    raw = 0
    print("fake_odrive: ready", flush=True)
    while not a.duration or time.monotonic() - t0 < a.duration:
        msg = bus.recv(timeout=0.001)
        if msg is not None:
            raw += 1
        if msg is not None and not msg.is_error_frame:
            try:
                m = db.get_message_by_frame_id(msg.arbitration_id)
            except KeyError:
                m = None
            if m is not None and m.name.split("_", 1)[0] in AXES and m.senders != [f"ODrive_{m.name.split('_', 1)[0]}"]:
                i = AXES.index(m.name.split("_", 1)[0])
                v = m.decode(msg.data, decode_choices=False) if m.length else {}
                st[i]["cmds"] += 1
                if "Axis_Requested_State" in v:
                    req = int(v["Axis_Requested_State"])
                    if req != 8 or not st[i]["err"]:  # closed loop refused while an error latches
                        st[i]["state"] = req
                if "Input_Torque" in v:
                    st[i]["torque"] = float(v["Input_Torque"])
                    st[i]["torques"] += 1
                if m.name.endswith("Clear_Errors"):
                    st[i]["err"] = 0
        now = time.monotonic()
        if a.error_after and now - t0 > a.error_after and not raised:
            raised = True
            st[1]["err"] = bits
            st[1]["state"] = 1  # an ODrive disarms on an error
        if now - last_est >= 1.0 / a.rate:
            dt = now - last_est
            last_est = now
            for i, s in enumerate(st):
                tau = s["torque"] if s["state"] == 8 else 0.0
                s["qd"] += dt * (tau / 0.05 - 5.0 * s["qd"])
                s["q"] += dt * s["qd"]
                m = db.get_message_by_name(f"{AXES[i]}_Encoder_Estimates")
                bus.send(can.Message(arbitration_id=m.frame_id, is_extended_id=False,
                                     data=m.encode({"Pos_Estimate": s["q"] / 6.283185307179586,
                                                    "Vel_Estimate": s["qd"] / 6.283185307179586})))
        if now - last_hb >= 0.1:
            last_hb = now
            for i, s in enumerate(st):
                m = db.get_message_by_name(f"{AXES[i]}_Heartbeat")
                hb = {"Axis_Error": s["err"], "Axis_State": s["state"], "Trajectory_Done_Flag": 0}
                if v05:
                    hb.update(Motor_Error_Flag=0, Encoder_Error_Flag=0, Controller_Error_Flag=0)
                else:
                    hb["Procedure_Result"] = 0
                bus.send(can.Message(arbitration_id=m.frame_id, is_extended_id=False,
                                     data=m.encode(hb)))
    print(f"fake_odrive: {raw} frames received")
    for i, s in enumerate(st):
        print(f"fake_odrive: {AXES[i]}: state={s['state']} commands={s['cmds']} "
              f"torque_frames={s['torques']} last_torque={s['torque']:.3f} q={s['q']:.3f}")
    bus.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
