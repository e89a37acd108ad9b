#!/bin/sh
# drv_unknown_state: a driver's heartbeat with an axis state devreach does not know (issue 13):
# a newer ODrive firmware's procedure. devreach-sim --inject state:42@10:0: at 10 s
# (simulated) the shoulder's axis enters state 42 (no torque, no error) until the host requests
# a state, as a board running a new procedure does. The documented outcome (docs/odrive.md):
# counted (drv_unknown_states) and tolerated, not a fault: the axis is simply not in closed
# loop, and devreach asks for closed loop again. Asserts:
#   1. the shoulder's heartbeat says state 42 (0x2A) without error; drv_unknown_states grows;
#   2. devreach-fw asks again: Set_Axis_State(CLOSED_LOOP_CONTROL) to the shoulder (0x007
#      08000000) after that heartbeat, and the heartbeat says CLOSED_LOOP_CONTROL again;
#   3. no fault from it: no DEVREACH_STATUS with DR_FAULT_DRIVER_ERROR or FEEDBACK_IMPLAUSIBLE,
#      drv_latched 0, from before the injection to 5 s after the re-arm;
#   4. every Set_Input_Torque within the limits; the whole log decodes with tools/devreach.dbc.
. "$HIL_SRC/tests/hil/lib.sh"
. "$HIL_SRC/tests/hil/cases/faults.inc"
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
FL_CAN_FILTER=009~7DF          # everything but the encoder estimates
fl_start --inject state:42@10:0
fl_wait_fw_t 7 60
c0=$(fl_off "$FL_DUMP"); l0=$(fl_off "$FL_LCM")
u0=$(fl_stf drv_unknown_states)
if ! t_i=$(fl_injected state 200); then
  hil_tail "$HIL_OUT/sim.log"
  hil_fail "devreach-sim did not inject the state"
  hil_end drv_unknown_state
fi
fl_before "$t_i"   # judged at the injection: the check may come after it
hil_note "devreach-sim: shoulder in axis state 42 at $t_i us"
# the marks from 1 s before the injection, found in the logs from their start: in lockstep the
# pair may run faster than real time, and the injection come before the wait above ends
c0=$(fl_off_at "$FL_DUMP" 0 $((t_i - 1000000))); l0=$(fl_off_at "$FL_LCM" 0 $((t_i - 1000000)))
u0=$(fl_st_before 0 "$t_i" drv_unknown_states)

# 1
hb=$(fl_wait_frame "$c0" 001 000000002A 10)
[ -n "$hb" ] && hil_ok "shoulder heartbeat: axis state 42 without error" \
  || hil_fail "no shoulder heartbeat with axis state 42"
u=$(fl_wait_st "$l0" 10 "f[\"drv_unknown_states\"] > ${u0:-0}")
[ -n "$u" ] && hil_ok "counted: drv_unknown_states $u0 -> $(fl_stf drv_unknown_states)" \
  || hil_fail "drv_unknown_states did not grow ($u0 -> $(fl_stf drv_unknown_states))"

# 2
arm=$(fl_wait_frame "$c0" 007 08000000 10 "${hb:-$t_i}")
[ -n "$arm" ] && hil_ok "Set_Axis_State(CLOSED_LOOP_CONTROL) to the shoulder $(( (arm - ${hb:-$t_i}) / 1000 )) ms after the unknown state" \
  || hil_fail "devreach-fw did not ask for closed loop again"
cl=$(fl_wait_frame "$c0" 001 0000000008 10 "${arm:-$t_i}")
[ -n "$cl" ] && hil_ok "shoulder heartbeat: CLOSED_LOOP_CONTROL again" \
  || hil_fail "the shoulder did not get back to closed loop"

# 3
sleep 5
bad=$(fl_scan_st "$l0" 'bit(fl, 8) || bit(fl, 32) || f["drv_latched"] == 1')
[ -z "$bad" ] && hil_ok "tolerated: no DR_FAULT_DRIVER_ERROR, no FEEDBACK_IMPLAUSIBLE, not latched" \
  || hil_fail "a fault from the unknown state at $bad us: $(grep "^$bad DEVREACH_STATUS" "$FL_LCM" | cut -c1-120)"
n=$(tail -c +$((l0 + 1)) "$FL_LCM" | awk '$2 == "DEVREACH_STATUS" && / phase=4 / { n++ } END { print n + 0 }')
[ "$n" -gt 0 ] && hil_note "$n status messages in a safe state after the injection (late heartbeats on the VM: DR_FAULT_DRIVER_HEARTBEAT only)"

# 4
hil_stop "$FL_FW"
hil_stop "$FL_SIM"
sleep 0.3
hil_stop "$HIL_DUMP_PID"
fl_torque_ok
fl_dbc_ok
hil_tail "$HIL_OUT/fw.log" 4
hil_end drv_unknown_state
