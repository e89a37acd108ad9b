#!/bin/sh
# drv_estop: an emergency stop (issue 13), made the way a user makes it: `cansend IFACE 002#`
# (ODrive Estop, DLC 0, to node 0, the shoulder) while devreach-fw trains, in mid-reach. The
# documented outcome (docs/odrive.md): ESTOP_REQUESTED stays latched until an operator clears
# it; software never undoes a person's decision. Asserts:
#   1. the shoulder's heartbeat says IDLE with ESTOP_REQUESTED (0x02000000); devreach-fw reports
#      its safe state (DEVREACH_STATUS phase 4 with DR_FAULT_DRIVER_ERROR) and drv_latched 1;
#   2. for the next 6 s (6 recovery backoffs) no Clear_Errors on the bus, drv_rec_attempts
#      unchanged, the status line says LATCHED, and every torque command is zero;
#   3. the operator clear frame, `cansend IFACE 206#4452434CFF000000`: Clear_Errors (0x018) and
#      Set_Axis_State(CLOSED_LOOP_CONTROL) (0x007 08000000) on the bus, the shoulder's heartbeat
#      says CLOSED_LOOP_CONTROL without error, drv_latched 0, training goes on (phase != 4);
#   4. every Set_Input_Torque within the limits; the whole log decodes with tools/devreach.dbc.
. "$HIL_SRC/tests/hil/lib.sh"
. "$HIL_SRC/tests/hil/cases/faults.inc"
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
FL_CAN_FILTER=009~7DF          # everything but the encoder estimates
fl_start
sleep 4
if ! fl_wait_reach 60; then
  hil_tail "$HIL_OUT/fw.log"
  hil_fail "no reach without faults in 60 s"
  hil_end drv_estop
fi
fl_before
c0=$(fl_off "$FL_DUMP"); l0=$(fl_off "$FL_LCM")
t_estop=$(hil_now_us)
cansend "$HIL_CAN" 002#
t_estop=$(fl_wait_frame "$c0" 002 "" 10) || t_estop=$(hil_now_us)   # its time on the bus
hil_note "cansend $HIL_CAN 002# (Estop to the shoulder) in mid-reach: on the bus at $t_estop us"

# 1
hb=$(fl_wait_frame "$c0" 001 0000000201 10)
[ -n "$hb" ] && hil_ok "shoulder heartbeat: IDLE with ESTOP_REQUESTED $(( (hb - t_estop) / 1000 )) ms after the Estop" \
  || hil_fail "no shoulder heartbeat with IDLE and ESTOP_REQUESTED after the Estop"
t_safe=$(fl_wait_st "$l0" 10 'ph == 4 && bit(fl, 8)')
[ -n "$t_safe" ] && hil_ok "safe state with DR_FAULT_DRIVER_ERROR on DEVREACH_STATUS $(( (t_safe - t_estop) / 1000 )) ms after the Estop" \
  || hil_fail "no DEVREACH_STATUS with phase 4 and DR_FAULT_DRIVER_ERROR after the Estop"
t_lat=$(fl_wait_st "$l0" 10 'f["drv_latched"] == 1')
[ -n "$t_lat" ] && hil_ok "drv_latched 1 on DEVREACH_STATUS" || hil_fail "drv_latched never 1 after the Estop"
rec0=$(fl_stf drv_rec_attempts)

# 2
sleep 6
c1=$(fl_off "$FL_DUMP"); l1=$(fl_off "$FL_LCM")
rec1=$(fl_stf drv_rec_attempts)
[ "$rec0" = "$rec1" ] && hil_ok "no recovery try while latched (drv_rec_attempts $rec1)" \
  || hil_fail "drv_rec_attempts went from $rec0 to $rec1 while the Estop was latched"
ce=$(head -c "$c1" "$FL_DUMP" | tail -c +$((c0 + 1)) | grep -c -E ' (018|038)#')
[ "$ce" -eq 0 ] && hil_ok "no Clear_Errors on the bus in the 6 s after the Estop" \
  || hil_fail "$ce Clear_Errors frames: the software cleared an Estop by itself"
[ "$(fl_stf drv_latched)" = 1 ] && grep '^t=' "$HIL_OUT/fw.log" | tail -n 1 | grep -q 'LATCHED' \
  && hil_ok "still latched after 6 s: $(grep '^t=' "$HIL_OUT/fw.log" | tail -n 1 | sed 's/.*\(phase=[^ ]* faults=[^ ]*\).*\(rec=.*\)/\1 \2/')" \
  || hil_fail "not latched 6 s after the Estop"

# 3
c1=$(fl_off "$FL_DUMP"); l1=$(fl_off "$FL_LCM")
t_clear=$(hil_now_us)
cansend "$HIL_CAN" 206#4452434CFF000000
hil_note "cansend $HIL_CAN 206#4452434CFF000000 (operator clear) at $t_clear us"
ce=$(fl_wait_frame "$c1" 018 "" 10)
[ -n "$ce" ] && hil_ok "Clear_Errors to the shoulder $(( (ce - t_clear) / 1000 )) ms after the operator clear" \
  || hil_fail "no Clear_Errors after the operator clear"
arm=$(fl_wait_frame "$c1" 007 08000000 10)
[ -n "$arm" ] && hil_ok "Set_Axis_State(CLOSED_LOOP_CONTROL) to the shoulder after the operator clear" \
  || hil_fail "no Set_Axis_State(CLOSED_LOOP_CONTROL) to the shoulder after the operator clear"
hb=$(fl_wait_frame "$c1" 001 0000000008 10)
[ -n "$hb" ] && hil_ok "shoulder heartbeat: CLOSED_LOOP_CONTROL without error $(( (hb - t_clear) / 1000 )) ms after the clear" \
  || hil_fail "the shoulder did not get back to CLOSED_LOOP_CONTROL without error"
[ -n "$(fl_wait_st "$l1" 10 'f["drv_latched"] == 0')" ] && hil_ok "drv_latched back to 0" \
  || hil_fail "drv_latched still 1 after the operator clear"
[ -n "$(fl_wait_st "$l1" 15 'ph != 4')" ] && hil_ok "training goes on after the clear" \
  || hil_fail "still in the safe state 15 s after the operator clear"
grep -q 'operator: clear latched faults' "$HIL_OUT/fw.log" && hil_ok "logged: operator: clear latched faults" \
  || hil_fail "devreach-fw did not log the operator clear"

# 4
hil_stop "$FL_FW"
hil_stop "$FL_SIM"
sleep 0.3
hil_stop "$HIL_DUMP_PID"
fl_torque_ok "$(( ${t_safe:-$t_estop} + 5000 ))" "$t_clear"
fl_dbc_ok
hil_tail "$HIL_OUT/fw.log" 4
hil_end drv_estop
