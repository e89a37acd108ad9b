#!/bin/sh
# lie_jump: a bus that lies (issue 20): the elbow's encoder estimates jump. devreach-sim
# --inject jump:0.1@15:1: from 15 s (simulated) on, the elbow's (node 1) Get_Encoder_Estimates
# report 0.1 turn (0.63 rad) more than the joint's angle; its heartbeat goes on untouched.
# The documented outcome (firmware/safety.h, README "A bus that lies"): a step further than
# the joint can move (20 rad/s x dt + 0.05 rad) is caught (DR_FAULT_FEEDBACK_IMPLAUSIBLE), the
# arm goes to its safe state and stays there until an operator clears it. Asserts what
# fl_lie_caught (tests/hil/cases/faults.inc) lists: caught within 2 s, latched, no Clear_Errors,
# nothing learned after the lie, the saved map as it was before it, every torque within the
# limits and zero from the safe state on, every frame decodes with tools/devreach.dbc.
. "$HIL_SRC/tests/hil/lib.sh"
. "$HIL_SRC/tests/hil/cases/faults.inc"
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
fl_start --inject jump:0.1@15:1
fl_wait_fw_t 12 80
c0=$(fl_off "$FL_DUMP"); l0=$(fl_off "$FL_LCM")
if ! t_i=$(fl_injected jump 200); then
  hil_tail "$HIL_OUT/sim.log"
  hil_fail "devreach-sim did not inject the jump"
  hil_end lie_jump
fi
fl_before "$t_i"   # judged at the injection: the check may come after it
hil_note "devreach-sim: the elbow's estimates jump by 0.1 turn from $t_i us"
c0=$(fl_off_at "$FL_DUMP" 0 $((t_i - 1000000))); l0=$(fl_off_at "$FL_LCM" 0 $((t_i - 1000000)))
fl_lie_caught lie_jump "$c0" "$l0" "$t_i" 2
