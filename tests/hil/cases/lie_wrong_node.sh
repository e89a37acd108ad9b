#!/bin/sh
# lie_wrong_node: a bus that lies (issue 20): encoder estimates from the wrong node id, sent the
# way a second, misconfigured device would, with cansend:
#   A. a device with a node id that is none of the joints' (9): five Get_Encoder_Estimates
#      (id 0x129). The documented outcome (README "A bus that lies"): counted as ignored
#      (devreach-fw's status line: ign=) and tolerated: no fault, not latched.
#   B. in mid-reach, a device that claims the elbow's node id (1): twenty Get_Encoder_Estimates
#      (id 0x029) 0.6 rad from the elbow's angle (still within its limits). The documented
#      outcome: a step further than the joint can move is caught (DR_FAULT_FEEDBACK_IMPLAUSIBLE),
#      then what fl_lie_caught (tests/hil/cases/faults.inc) lists: latched, no Clear_Errors,
#      nothing learned after the lie, the saved map as it was before it, every torque within the
#      limits and zero from the safe state on, every frame but A's decodes with
#      tools/devreach.dbc.
. "$HIL_SRC/tests/hil/lib.sh"
. "$HIL_SRC/tests/hil/cases/faults.inc"
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
fl_start
fl_wait_fw_t 10 60
fl_before

# A
ign0=$(grep '^t=' "$HIL_OUT/fw.log" | tail -n 1 | sed -n 's/.* ign=\([0-9]*\) .*/\1/p')
l0=$(fl_off "$FL_LCM")
t_a=$(hil_now_us)
for k in 1 2 3 4 5; do cansend "$HIL_CAN" 129#0000803F00000000; sleep 0.1; done
hil_note "cansend $HIL_CAN 129#0000803F00000000 x5 (estimates from node 9) at $t_a us"
sleep 3
ign1=$(grep '^t=' "$HIL_OUT/fw.log" | tail -n 1 | sed -n 's/.* ign=\([0-9]*\) .*/\1/p')
[ $((${ign1:-0} - ${ign0:-0})) -ge 5 ] && hil_ok "A: counted as ignored: ign $ign0 -> $ign1" \
  || hil_fail "A: the frames from node 9 were not counted as ignored (ign $ign0 -> $ign1)"
bad=$(fl_scan_st "$l0" 'bit(fl, 32) || f["drv_latched"] == 1')
[ -z "$bad" ] && hil_ok "A: tolerated: no DR_FAULT_FEEDBACK_IMPLAUSIBLE, not latched" \
  || hil_fail "A: a fault from the frames of node 9 at $bad us"

# B
if ! fl_wait_reach 60; then
  hil_tail "$HIL_OUT/fw.log"
  hil_fail "B: no reach without faults in 60 s"
  hil_end lie_wrong_node
fi
q1=$(fl_stf q1)
data=$("$HIL_PY" -c 'import struct, sys; print(struct.pack("<ff", (float(sys.argv[1]) - 0.6) / 6.283185307179586, 0.0).hex().upper())' "$q1")
c0=$(fl_off "$FL_DUMP"); l0=$(fl_off "$FL_LCM")
t_b=$(hil_now_us)
# a forger that keeps sending (20 frames, one cansend each): the firmware drains its whole
# backlog before a tick and uses the newest estimate, so a single forged frame followed by the
# drive's own within the same tick is never used at all; one that keeps sending is used
for k in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20; do cansend "$HIL_CAN" "029#$data"; done
t_b=$(fl_wait_frame "$c0" 029 "$data" 10) || t_b=$(hil_now_us)   # its time on the bus
hil_note "cansend $HIL_CAN 029#$data x20 (node 1's estimates: $q1 - 0.6 rad) in mid-reach from $t_b us"
FL_DBC_EXCLUDE=' 129#'           # node 9 is in no DBC: the forged frames of A
fl_lie_caught lie_wrong_node "$c0" "$l0" "$t_b" 3
