#!/usr/bin/env python3
"""test_odrive_crossdecode: devreach against ODrive's CANSimple as ODrive publishes it, both ways.

The reference below is written from ODrive's published definitions, not from frames.def:
  0.6: the CAN Protocol page of docs.odriverobotics.com and odrive-cansimple-0.6.x.dbc (message
       ids, DLCs, signal layouts, enums AxisState / ControlMode / InputMode / ProcedureResult /
       ODriveError of enums.py);
  0.5: Firmware/communication/can/can_simple.cpp of ODrive 0.5.x and tools/odrive-cansimple.dbc
       (heartbeat with Motor/Encoder/Controller error flags, DLC-0 Clear_Errors and Reboot).
The test builds a DBC per version for nodes 0 and 1 from it and, with cantools (strict):
  A. every frame devreach's encoders produce for ODrive ids (dr_frames_dump) decodes in the
     reference: its DLC is ODrive's, and the values equal what devreach meant;
  B. every message of the reference, encoded by cantools with random values in what a board
     sends (and a DLC-0 Clear_Errors as 0.5 tools send it), decodes in devreach
     (dr_frames_dump --decode) to the same values, through the table codec and the driver
     profile; heartbeats with axis states 15, 16 and 200 decode (unknown states are tolerated).

usage: test_odrive_crossdecode.py DUMP_EXECUTABLE"""
import json
import random
import re
import subprocess
import sys

import cantools

U, S, F = "u", "s", "f"
# (cmd, name, dlc, sender ('O' ODrive, 'M' master), [(signal, start, len, kind, scale, unit)])
COMMON = [
    (0x02, "Estop", 0, "M", []),
    (0x07, "Set_Axis_State", 8, "M", [("Axis_Requested_State", 0, 32, U, 1, "")]),
    (0x09, "Get_Encoder_Estimates", 8, "O",
     [("Pos_Estimate", 0, 32, F, 1, "rev"), ("Vel_Estimate", 32, 32, F, 1, "rev/s")]),
    (0x0B, "Set_Controller_Mode", 8, "M",
     [("Control_Mode", 0, 32, U, 1, ""), ("Input_Mode", 32, 32, U, 1, "")]),
    (0x0C, "Set_Input_Pos", 8, "M",
     [("Input_Pos", 0, 32, F, 1, "rev"), ("Vel_FF", 32, 16, S, 0.001, "rev/s"),
      ("Torque_FF", 48, 16, S, 0.001, "Nm")]),
    (0x0D, "Set_Input_Vel", 8, "M",
     [("Input_Vel", 0, 32, F, 1, "rev/s"), ("Input_Torque_FF", 32, 32, F, 1, "Nm")]),
    (0x0E, "Set_Input_Torque", 8, "M", [("Input_Torque", 0, 32, F, 1, "Nm")]),
    (0x0F, "Set_Limits", 8, "M",
     [("Velocity_Limit", 0, 32, F, 1, "rev/s"), ("Current_Limit", 32, 32, F, 1, "A")]),
    (0x11, "Set_Traj_Vel_Limit", 8, "M", [("Traj_Vel_Limit", 0, 32, F, 1, "rev/s")]),
    (0x12, "Set_Traj_Accel_Limits", 8, "M",
     [("Traj_Accel_Limit", 0, 32, F, 1, "rev/s^2"), ("Traj_Decel_Limit", 32, 32, F, 1, "rev/s^2")]),
    (0x13, "Set_Traj_Inertia", 8, "M", [("Traj_Inertia", 0, 32, F, 1, "Nm/(rev/s^2)")]),
    (0x14, "Get_Iq", 8, "O", [("Iq_Setpoint", 0, 32, F, 1, "A"), ("Iq_Measured", 32, 32, F, 1, "A")]),
    (0x17, "Get_Bus_Voltage_Current", 8, "O",
     [("Bus_Voltage", 0, 32, F, 1, "V"), ("Bus_Current", 32, 32, F, 1, "A")]),
    (0x1A, "Set_Pos_Gain", 8, "M", [("Pos_Gain", 0, 32, F, 1, "(rev/s)/rev")]),
    (0x1B, "Set_Vel_Gains", 8, "M",
     [("Vel_Gain", 0, 32, F, 1, "Nm/(rev/s)"), ("Vel_Integrator_Gain", 32, 32, F, 1, "Nm/rev")]),
]
V06 = COMMON + [
    (0x00, "Get_Version", 8, "O",
     [(n, 8 * i, 8, U, 1, "") for i, n in enumerate(
         ["Protocol_Version", "Hw_Version_Major", "Hw_Version_Minor", "Hw_Version_Variant",
          "Fw_Version_Major", "Fw_Version_Minor", "Fw_Version_Revision", "Fw_Version_Unreleased"])]),
    (0x01, "Heartbeat", 8, "O",
     [("Axis_Error", 0, 32, U, 1, ""), ("Axis_State", 32, 8, U, 1, ""),
      ("Procedure_Result", 40, 8, U, 1, ""), ("Trajectory_Done_Flag", 48, 1, U, 1, "")]),
    (0x03, "Get_Error", 8, "O",
     [("Active_Errors", 0, 32, U, 1, ""), ("Disarm_Reason", 32, 32, U, 1, "")]),
    (0x04, "RxSdo", 8, "M",
     [("Opcode", 0, 8, U, 1, ""), ("Endpoint_ID", 8, 16, U, 1, ""), ("Reserved", 24, 8, U, 1, ""),
      ("Value", 32, 32, U, 1, "")]),
    (0x05, "TxSdo", 8, "O",
     [("Reserved0", 0, 8, U, 1, ""), ("Endpoint_ID", 8, 16, U, 1, ""),
      ("Reserved1", 24, 8, U, 1, ""), ("Value", 32, 32, U, 1, "")]),
    (0x06, "Address", 8, "O", [("Node_ID", 0, 8, U, 1, ""), ("Serial_Number", 8, 48, U, 1, "")]),
    (0x15, "Get_Temperature", 8, "O",
     [("FET_Temperature", 0, 32, F, 1, "degC"), ("Motor_Temperature", 32, 32, F, 1, "degC")]),
    (0x16, "Reboot", 1, "M", [("Action", 0, 8, U, 1, "")]),
    (0x18, "Clear_Errors", 1, "M", [("Identify", 0, 8, U, 1, "")]),
    (0x19, "Set_Absolute_Position", 8, "M", [("Position", 0, 32, F, 1, "rev")]),
    (0x1C, "Get_Torques", 8, "O",
     [("Torque_Target", 0, 32, F, 1, "Nm"), ("Torque_Estimate", 32, 32, F, 1, "Nm")]),
    (0x1D, "Get_Powers", 8, "O",
     [("Electrical_Power", 0, 32, F, 1, "W"), ("Mechanical_Power", 32, 32, F, 1, "W")]),
    (0x1F, "Enter_DFU_Mode", 0, "M", []),
]
V05 = COMMON + [
    (0x01, "Heartbeat", 8, "O",
     [("Axis_Error", 0, 32, U, 1, ""), ("Axis_State", 32, 8, U, 1, ""),
      ("Motor_Error_Flag", 40, 1, U, 1, ""), ("Encoder_Error_Flag", 48, 1, U, 1, ""),
      ("Controller_Error_Flag", 56, 1, U, 1, ""), ("Trajectory_Done_Flag", 63, 1, U, 1, "")]),
    (0x03, "Get_Motor_Error", 8, "O", [("Motor_Error", 0, 32, U, 1, "")]),
    (0x04, "Get_Encoder_Error", 8, "O", [("Encoder_Error", 0, 32, U, 1, "")]),
    (0x05, "Get_Sensorless_Error", 8, "O", [("Sensorless_Error", 0, 32, U, 1, "")]),
    (0x06, "Set_Axis_Node_ID", 8, "M", [("Axis_Node_ID", 0, 32, U, 1, "")]),
    (0x0A, "Get_Encoder_Count", 8, "O",
     [("Shadow_Count", 0, 32, S, 1, "counts"), ("Count_in_CPR", 32, 32, S, 1, "counts")]),
    (0x10, "Start_Anticogging", 0, "M", []),
    (0x15, "Get_Sensorless_Estimates", 8, "O",
     [("Sensorless_Pos_Estimate", 0, 32, F, 1, "rev"),
      ("Sensorless_Vel_Estimate", 32, 32, F, 1, "rev/s")]),
    (0x16, "Reboot", 0, "M", []),
    (0x18, "Clear_Errors", 0, "M", []),
    (0x19, "Set_Linear_Count", 8, "M", [("Position", 0, 32, S, 1, "counts")]),
    (0x1C, "Get_ADC_Voltage", 8, "O", [("ADC_Voltage", 0, 32, F, 1, "V")]),
    (0x1D, "Get_Controller_Error", 8, "O", [("Controller_Error", 0, 32, U, 1, "")]),
]
# physical ranges a board sends / a host commands (devreach's checks allow these)
RANGE = {"Pos_Estimate": 4000, "Vel_Estimate": 4000, "Input_Torque": 50, "Position": 4000}
LINE = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-F]{3,8})#([0-9A-F]*)$")


def ref_dbc(spec):
    out = ['VERSION ""', "", "NS_ :", "", "BS_:", "", "BU_: Master ODrive_Axis0 ODrive_Axis1", ""]
    vt = []
    for node in (0, 1):
        for cmd, name, dlc, snd, sigs in sorted(spec):
            fid = node << 5 | cmd
            tx = "ODrive_Axis%d" % node if snd == "O" else "Master"
            rx = "Master" if snd == "O" else "ODrive_Axis%d" % node
            out.append("BO_ %d Axis%d_%s: %d %s" % (fid, node, name, dlc, tx))
            for sn, st, ln, kind, sc, unit in sigs:
                out.append(' SG_ %s : %d|%d@1%s (%g,0) [0|0] "%s" %s'
                           % (sn, st, ln, "-" if kind == S else "+", sc, unit, rx))
                if kind == F:
                    vt.append("SIG_VALTYPE_ %d %s : 1;" % (fid, sn))
            out.append("")
    return cantools.database.load_string("\n".join(out + vt) + "\n", strict=True)


def rand_value(sig):
    if sig.is_float:
        r = RANGE.get(sig.name, 1000.0)
        return round(random.uniform(-r, r), 3)
    if sig.is_signed:
        return random.randint(-(1 << (sig.length - 1)), (1 << (sig.length - 1)) - 1) * sig.scale
    return random.randint(0, (1 << sig.length) - 1) * sig.scale


def close(a, b, sig_float, scale):
    # float32 fields live in Q15.16 in devreach: 1/65536 absolute, 1e-6 relative
    tol = 1e-6 * max(1.0, abs(b)) + 1.0 / 65536 if sig_float else scale / 2 + 1e-9
    return abs(a - b) <= tol


def main():
    dump = sys.argv[1]
    fails = checks = 0
    random.seed(13)
    for ver, spec in (("0.6", V06), ("0.5", V05)):
        db = ref_dbc(spec)
        # A. devreach -> reference
        lines = subprocess.run([dump, ver], check=True, capture_output=True,
                               text=True).stdout.splitlines()
        seen = set()
        for i in range(0, len(lines), 2):
            m = LINE.match(lines[i])
            fid, data = int(m.group(3), 16), bytes.fromhex(m.group(4))
            if fid >> 5 not in (0, 1):
                continue  # devreach's own frames (nodes 16, 17): not ODrive's
            want = json.loads(lines[i + 1][2:])
            msg = db.get_message_by_frame_id(fid)
            seen.add(msg.name.split("_", 1)[1])
            checks += 1
            if len(data) != msg.length:
                print(f"FAIL A {ver} {msg.name}: devreach sends DLC {len(data)}, ODrive's is "
                      f"{msg.length}")
                fails += 1
                continue
            got = msg.decode(data, decode_choices=False) if msg.length else {}
            for k, w in want.items():
                if k not in got:
                    continue  # devreach splits Address.Serial_Number in two
                sig = msg.get_signal_by_name(k)
                checks += 1
                if not close(float(got[k]), float(w), sig.is_float, sig.scale):
                    print(f"FAIL A {ver} {msg.name}.{k}: reference reads {got[k]}, devreach "
                          f"meant {w}")
                    fails += 1
        # B. reference -> devreach
        frames, expect = [], []
        for msg in db.messages:
            for rep in range(5):
                vals = {s.name: rand_value(s) for s in msg.signals}
                data = msg.encode(vals, strict=True) if msg.length else b""
                frames.append((msg.frame_id, data))
                expect.append((msg, vals))
        for st in (15, 16, 200):  # future axis states
            hb = db.get_message_by_name("Axis1_Heartbeat")
            vals = {s.name: 0 for s in hb.signals}
            vals["Axis_State"] = st
            frames.append((hb.frame_id, hb.encode(vals)))
            expect.append((hb, vals))
        ce = db.get_message_by_name("Axis0_Clear_Errors")
        frames.append((ce.frame_id, b""))  # DLC 0, as 0.5 tools send it
        expect.append((ce, {}))
        text = "".join("(0.%06d) vcan0 %03X#%s\n" % (i, fid, d.hex().upper())
                       for i, (fid, d) in enumerate(frames))
        res = subprocess.run([dump, "--decode", ver], input=text, check=True,
                             capture_output=True, text=True).stdout.splitlines()
        assert len(res) == len(frames), (len(res), len(frames))
        for (msg, vals), r in zip(expect, res):
            checks += 1
            if not r.startswith("OK "):
                print(f"FAIL B {ver} {msg.name} {vals}: devreach: {r}")
                fails += 1
                continue
            got = json.loads(r.split(" ", 2)[2])
            for k, w in vals.items():
                if k not in got:
                    continue
                sig = msg.get_signal_by_name(k)
                checks += 1
                if not close(float(got[k]), float(w), sig.is_float, sig.scale):
                    print(f"FAIL B {ver} {msg.name}.{k}: devreach reads {got[k]}, sent {w}")
                    fails += 1
        print(f"{ver}: {len(seen)} ODrive messages devreach sends decode in the reference; "
              f"{len(frames)} reference frames of {len(db.messages)} messages to devreach")
    print(f"{checks} checks, {fails} failed")
    return 1 if fails or checks == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
