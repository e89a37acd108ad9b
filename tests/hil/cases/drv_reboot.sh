#!/bin/sh
# drv_reboot: a driver reboots in mid-reach (issue 13), made the way a user makes it:
# `cansend IFACE 036#00` (ODrive Reboot, action 0, to node 1, the elbow) while devreach-fw
# trains and a reach is under way. The virtual ODrive does what a board does: silent for its
# boot time (1 s), then IDLE with no error. The documented outcome (docs/odrive.md): a lost
# driver heartbeat is a fault the recovery policy clears by itself. Asserts:
#   1. the elbow's heartbeats stop (a gap of >= 700 ms starting within 5 s of the Reboot, the
#      first one after it saying IDLE without error); devreach-fw reports its safe state with
#      DR_FAULT_DRIVER_HEARTBEAT (DEVREACH_STATUS phase 4);
#   2. the policy recovers: Clear_Errors to the elbow (0x038) and Set_Axis_State(
#      CLOSED_LOOP_CONTROL) (0x027 08000000) after the elbow is heard again, its heartbeat says
#      CLOSED_LOOP_CONTROL without error, drv_rec_attempts grows, drv_latched stays 0, the
#      training goes on (phase != 4);
#   3. no torque but zero between the safe state and the re-arm; every Set_Input_Torque within
#      the limits; the whole log decodes with tools/devreach.dbc.
. "$HIL_SRC/tests/hil/lib.sh"
. "$HIL_SRC/tests/hil/cases/faults.inc"
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
FL_CAN_FILTER=009~7DF          # everything but the encoder estimates
fl_start
sleep 4
if ! fl_wait_reach 60; then
  hil_tail "$HIL_OUT/fw.log"
  hil_fail "no reach without faults in 60 s"
  hil_end drv_reboot
fi
fl_before
rec0=$(fl_stf drv_rec_attempts)
c0=$(fl_off "$FL_DUMP"); l0=$(fl_off "$FL_LCM")
t_rb=$(hil_now_us)
cansend "$HIL_CAN" 036#00
# the Reboot's own time on the bus (cansend itself takes up to a second to start on the VM)
t_rb=$(fl_wait_frame "$c0" 036 00 10) || t_rb=$(hil_now_us)
hil_note "cansend $HIL_CAN 036#00 (Reboot the elbow) in mid-reach: on the bus at $t_rb us"

# 1 (the heartbeats: checked at the end, on the whole candump log)
t_safe=$(fl_wait_st "$l0" 10 'ph == 4 && bit(fl, 2)')
[ -n "$t_safe" ] && hil_ok "safe state with DR_FAULT_DRIVER_HEARTBEAT $(( (t_safe - t_rb) / 1000 )) ms after the Reboot (heartbeat timeout 500 ms)" \
  || hil_fail "no DEVREACH_STATUS with phase 4 and DR_FAULT_DRIVER_HEARTBEAT after the Reboot"

# 2
ce=$(fl_wait_frame "$c0" 038 "" 30 "$t_rb")
[ -n "$ce" ] && hil_ok "Clear_Errors to the elbow $(( (ce - t_rb) / 1000 )) ms after the Reboot" \
  || hil_fail "no Clear_Errors to the elbow after its reboot"
arm=$(fl_wait_frame "$c0" 027 08000000 10 "${ce:-$t_rb}")
[ -n "$arm" ] && hil_ok "Set_Axis_State(CLOSED_LOOP_CONTROL) to the elbow after the Clear_Errors" \
  || hil_fail "no Set_Axis_State(CLOSED_LOOP_CONTROL) to the elbow after its reboot"
hb=$(fl_wait_frame "$c0" 021 0000000008 10 "${arm:-$t_rb}")
[ -n "$hb" ] && hil_ok "elbow heartbeat: CLOSED_LOOP_CONTROL without error" \
  || hil_fail "the elbow was not re-armed"
rec1=$(fl_stf drv_rec_attempts)
[ "${rec1:-0}" -gt "${rec0:-0}" ] && hil_ok "drv_rec_attempts $rec0 -> $rec1" \
  || hil_fail "drv_rec_attempts did not grow ($rec0 -> $rec1)"
[ -n "$(fl_wait_st "$l0" 15 'ph != 4' "${hb:-$t_rb}")" ] && hil_ok "training goes on after the recovery" \
  || hil_fail "still in the safe state after the recovery"
[ -z "$(fl_scan_st "$l0" 'f["drv_latched"] == 1')" ] && hil_ok "never latched" \
  || hil_fail "latched, but a rebooted driver is one the policy recovers"
grep -q 'recovery: Clear_Errors and re-arm' "$HIL_OUT/fw.log" && hil_ok "logged: recovery: Clear_Errors and re-arm" \
  || hil_fail "devreach-fw logged no recovery step"

# 3
hil_stop "$FL_FW"
hil_stop "$FL_SIM"
sleep 0.3
hil_stop "$HIL_DUMP_PID"
# 1: the largest gap in the elbow's heartbeats that starts within 5 s of the Reboot (however long
# it lasts: a loaded VM's simulator may take seconds of wall time to bring the driver back), and
# the first heartbeat after it
g=$(tail -c +$((c0 + 1)) "$FL_DUMP" | grep -E '^\([0-9.]+\) [^ ]+ 021#' |
    sed -n 's/^(\([0-9]*\)\.\([0-9]*\)) [^ ]* 021#\(..........\).*/\1\2 \3/p' |
    awk -v t="$t_rb" '{ if (p > t - 200000 && p < t + 5000000 && $1 - p > bg) { bg = $1 - p; bd = $2 }
      p = $1 }
      END { printf "%d %s\n", bg / 1000, bd }')
gap=${g%% *}; first=${g#* }
[ "${gap:-0}" -ge 700 ] && hil_ok "the elbow was silent for its reboot: no heartbeat for $gap ms" \
  || hil_fail "no gap of >= 700 ms in the elbow's heartbeats after the Reboot (largest $gap ms): it did not reboot"
[ "$first" = 0000000001 ] && hil_ok "its first heartbeat after the reboot: IDLE without error" \
  || hil_fail "its first heartbeat after the reboot says ${first:-nothing}, not IDLE without error"
fl_torque_ok "$(( ${t_safe:-$t_rb} + 5000 ))" "${ce:-$t_rb}"
fl_dbc_ok
hil_tail "$HIL_OUT/fw.log" 4
hil_end drv_reboot
