#!/bin/sh
# drv_error: driver errors (issue 13), one the recovery policy clears by itself and one that
# must stay latched, raised by the simulated ODrive boards as a board raises them
# (devreach-sim --inject error:BITS@S:NODE: the bits latch in the axis, which drops to IDLE,
# until Clear_Errors). devreach-fw trains with --recover-stable-s 5 (a try holds after 5 s).
#   A. at 6 s (simulated) the shoulder (node 0) raises DC_BUS_UNDER_VOLTAGE (0x200), which the
#      policy may clear (docs/odrive.md): its heartbeat says IDLE with 0x200; the safe state
#      (DEVREACH_STATUS phase 4, DR_FAULT_DRIVER_ERROR); then Clear_Errors (0x018) on the bus,
#      the heartbeat back to CLOSED_LOOP_CONTROL without error, drv_rec_attempts up by at
#      least 1, drv_recovered up by 1 (the try held), drv_latched 0 all along; zero torque
#      between the safe state and the Clear_Errors.
#   B. at 20 s the elbow (node 1) raises MOTOR_OVER_TEMP (0x2000), which stays latched: its
#      heartbeat says IDLE with 0x2000; the safe state, drv_latched 1; for 6 s no Clear_Errors
#      and no recovery try, zero torque. Then the operator clears with SIGUSR1: Clear_Errors to
#      the elbow (0x038), its heartbeat says CLOSED_LOOP_CONTROL without error, drv_latched 0.
#   Every Set_Input_Torque within the limits; the whole log decodes with tools/devreach.dbc.
. "$HIL_SRC/tests/hil/lib.sh"
. "$HIL_SRC/tests/hil/cases/faults.inc"
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
FL_CAN_FILTER=009~7DF          # everything but the encoder estimates
FL_FW_ARGS="--recover-stable-s 5"
fl_start --inject error:0x200@6:0 --inject error:0x2000@20:1

# A
fl_wait_fw_t 3 60
c0=$(fl_off "$FL_DUMP"); l0=$(fl_off "$FL_LCM")
rec0=$(fl_stf drv_rec_attempts)
# drv_recovered before the fault: read after it, the try may already have held (it holds 5 s
# after the re-arm, and on a slow VM this script's scans of the logs take longer than that:
# fc8, 17 Dec, a recovery 6.1 s after the error missed)
ok0=$(fl_stf drv_recovered)
if ! t_a=$(fl_injected 'error .0, 0x200.' 200); then
  hil_tail "$HIL_OUT/sim.log"
  hil_fail "devreach-sim did not inject the DC-bus under-voltage error"
  hil_end drv_error
fi
fl_before "$t_a"   # judged at the injection: the check may come after it
hil_note "devreach-sim: shoulder DC_BUS_UNDER_VOLTAGE at $t_a us"
c0=$(fl_off_at "$FL_DUMP" 0 $((t_a - 1000000))); l0=$(fl_off_at "$FL_LCM" 0 $((t_a - 1000000)))
hb=$(fl_wait_frame "$c0" 001 0002000001 10)
[ -n "$hb" ] && hil_ok "A: shoulder heartbeat: IDLE with DC_BUS_UNDER_VOLTAGE" \
  || hil_fail "A: no shoulder heartbeat with IDLE and 0x200"
t_safe_a=$(fl_wait_st "$l0" 10 'ph == 4 && bit(fl, 8)' "$t_a")
[ -n "$t_safe_a" ] && hil_ok "A: safe state with DR_FAULT_DRIVER_ERROR $(( (t_safe_a - t_a) / 1000 )) ms after the error" \
  || hil_fail "A: no safe state with DR_FAULT_DRIVER_ERROR"
ce_a=$(fl_wait_frame "$c0" 018 "" 15 "${hb:-$t_a}")
[ -n "$ce_a" ] && hil_ok "A: Clear_Errors to the shoulder $(( (ce_a - t_a) / 1000 )) ms after the error (backoff 1 s)" \
  || hil_fail "A: the policy sent no Clear_Errors"
hb2=$(fl_wait_frame "$c0" 001 0000000008 10 "${ce_a:-$t_a}")
[ -n "$hb2" ] && hil_ok "A: shoulder re-armed: heartbeat CLOSED_LOOP_CONTROL without error" \
  || hil_fail "A: the shoulder was not re-armed"
if r=$(fl_wait_st "$l0" 40 "f[\"drv_recovered\"] > ${ok0:-0}"); then
  hil_ok "A: the try held: drv_rec_attempts $rec0 -> $(fl_stf drv_rec_attempts), drv_recovered $ok0 -> $(fl_stf drv_recovered)"
else
  hil_fail "A: drv_recovered did not grow within 40 s (attempts $rec0 -> $(fl_stf drv_rec_attempts))"
fi

# B
fl_wait_fw_t 17 60
c1=$(fl_off "$FL_DUMP"); l1=$(fl_off "$FL_LCM")
if ! t_b=$(fl_injected 'error .0, 0x2000.' 300); then
  hil_fail "devreach-sim did not inject the over-temperature error"
  hil_end drv_error
fi
hil_note "devreach-sim: elbow MOTOR_OVER_TEMP at $t_b us"
c1=$(fl_off_at "$FL_DUMP" "$c0" $((t_b - 1000000))); l1=$(fl_off_at "$FL_LCM" "$l0" $((t_b - 1000000)))
[ -z "$(fl_scan_st "$l0" "f[\"drv_latched\"] == 1 && \$1 < $t_b")" ] && hil_ok "A: never latched" \
  || hil_fail "A: latched, but DC_BUS_UNDER_VOLTAGE is one the policy clears"
hb=$(fl_wait_frame "$c1" 021 0020000001 10)
[ -n "$hb" ] && hil_ok "B: elbow heartbeat: IDLE with MOTOR_OVER_TEMP" \
  || hil_fail "B: no elbow heartbeat with IDLE and 0x2000"
t_safe_b=$(fl_wait_st "$l1" 10 'ph == 4 && bit(fl, 8)' "$t_b")
[ -n "$t_safe_b" ] && hil_ok "B: safe state with DR_FAULT_DRIVER_ERROR" || hil_fail "B: no safe state"
t_lat=$(fl_wait_st "$l1" 10 'f["drv_latched"] == 1')
[ -n "$t_lat" ] && hil_ok "B: drv_latched 1" || hil_fail "B: drv_latched never 1"
rec1=$(fl_stf drv_rec_attempts)
c2=$(fl_off "$FL_DUMP")
sleep 6
c3=$(fl_off "$FL_DUMP")
rec2=$(fl_stf drv_rec_attempts)
ce=$(head -c "$c3" "$FL_DUMP" | tail -c +$((c2 + 1)) | grep -c -E ' (018|038)#')
[ "$ce" -eq 0 ] && [ "$rec1" = "$rec2" ] && hil_ok "B: 6 s latched: no Clear_Errors, no try (drv_rec_attempts $rec2)" \
  || hil_fail "B: cleared by itself ($ce Clear_Errors, attempts $rec1 -> $rec2)"
c3=$(fl_off "$FL_DUMP")
t_clr=$(hil_now_us)
kill -USR1 "$FL_FW"
hil_note "kill -USR1 devreach-fw (operator clear) at $t_clr us"
ce=$(fl_wait_frame "$c3" 038 "" 10)
[ -n "$ce" ] && hil_ok "B: Clear_Errors to the elbow after the operator clear" \
  || hil_fail "B: no Clear_Errors to the elbow after SIGUSR1"
hb=$(fl_wait_frame "$c3" 021 0000000008 10)
[ -n "$hb" ] && hil_ok "B: elbow heartbeat CLOSED_LOOP_CONTROL without error after the clear" \
  || hil_fail "B: the elbow was not re-armed"
[ -n "$(fl_wait_st "$l1" 10 'f["drv_latched"] == 0' "$t_clr")" ] && hil_ok "B: drv_latched back to 0" \
  || hil_fail "B: drv_latched still 1"
grep -q 'SIGUSR1: operator clear' "$HIL_OUT/fw.log" || hil_fail "devreach-fw did not log SIGUSR1"

hil_stop "$FL_FW"
hil_stop "$FL_SIM"
sleep 0.3
hil_stop "$HIL_DUMP_PID"
[ -n "$ce_a" ] && fl_torque_ok "$(( ${t_safe_a:-$t_a} + 5000 ))" "$ce_a"
fl_torque_ok "$(( ${t_safe_b:-$t_b} + 5000 ))" "$t_clr"
fl_dbc_ok
hil_tail "$HIL_OUT/fw.log" 4
hil_end drv_error
