#!/bin/sh
# lie_freeze: a bus that lies (issue 20): the shoulder's encoder estimate freezes while its
# heartbeat goes on. devreach-sim --inject freeze:10@15:0: from 15 s (simulated) on, for 10 s,
# the shoulder's (node 0) Get_Encoder_Estimates repeat one payload; devreach-fw runs with the
# core's freeze check on (--freeze-ms 100, DR_SAFETY_FREEZE_US_ARM). The documented outcome
# (firmware/safety.h, README "A bus that lies"): an estimate bit-identical for 100 ms while the
# joint is under torque (>= 0.05 N m) is caught (DR_FAULT_FEEDBACK_IMPLAUSIBLE); at rest below
# that torque it is tolerated until the next reach raises the torque. So: caught before the
# freeze ends (10 s simulated; 60 s of wall clock allowed), then what fl_lie_caught (faults.inc)
# lists with FL_LEARN_FROM=caught: latched, no Clear_Errors, nothing learned after the catch,
# the saved map as it was at the catch, every torque within the limits and zero from the safe
# state on, every frame decodes with the DBC. Learning in the tolerated window is allowed and
# reported: a frozen estimate at rest cannot be told from a settled arm (a real encoder at rest
# repeats its estimate too), and a map update uses the issued C and the camera's fixation of the
# hand, not the estimate; when the freeze starts as a reach settles, that trial's update comes
# before the return to rest raises the torque and reveals it.
. "$HIL_SRC/tests/hil/lib.sh"
. "$HIL_SRC/tests/hil/cases/faults.inc"
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
FL_FW_ARGS="--freeze-ms 100"
FL_LEARN_FROM=caught
fl_start --inject freeze:10@15:0
fl_wait_fw_t 12 80
c0=$(fl_off "$FL_DUMP"); l0=$(fl_off "$FL_LCM")
if ! t_i=$(fl_injected freeze 200); then
  hil_tail "$HIL_OUT/sim.log"
  hil_fail "devreach-sim did not inject the freeze"
  hil_end lie_freeze
fi
fl_before "$t_i"   # judged at the injection: the check may come after it
hil_note "devreach-sim: the shoulder's estimate frozen for 10 s from $t_i us"
c0=$(fl_off_at "$FL_DUMP" 0 $((t_i - 1000000))); l0=$(fl_off_at "$FL_LCM" 0 $((t_i - 1000000)))
fl_lie_caught lie_freeze "$c0" "$l0" "$t_i" 60
