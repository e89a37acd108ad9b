#!/bin/sh
# experiment_can: the experiment with the firmware as its own process gives the in-process
# results, reach for reach. devreach-experiment runs a short protocol twice: in process (dr_app on
# hal/inproc + the simulator) and with --can $HIL_CAN (devreach-fw on SocketCAN + LCM udpm, the
# simulator in the experiment's process, in lockstep: tools/fw/fw_lockstep.h). Same seed, same
# learner (devreach-fw gets it through --map-config/--seed/--plant). Pass: both runs succeed and
# tests/hil/compare_results.py finds results.json equal field by field (wall-clock fields and the
# mode aside), the reaches CSV equal row by row and the firmware's maps (before and after
# training, the oracle's) equal cell by cell.
# The protocol: EXPCAN_TRIALS training trials (default 20), evaluations after 0 and after them,
# EXPCAN_REACHES reaches per target (default 2), the oracle floor, one seed, one learner
# (devreach's), no tracking, the ideal head (--direct; EXPCAN_HEAD=camera for the log-polar
# camera: the same comparison, slower). Lockstep: nothing depends on the VM's speed; the
# --can-watchdog only ends a run in which a process made no progress at all. It takes ~6 min in
# the VM on this 2-core host (~300 lockstep steps/s two-process: tools/bench/bench_twoproc).
# EXPCAN_FULL=1 runs the default protocol instead (Table 1: 134 trials, checkpoints 0,51,134, 10
# reaches per target, both learners, the oracle floor, tracking, the camera; plots off): the case
# table1_can, hours in the VM, not in the default run.
. "$HIL_SRC/tests/hil/lib.sh"
exp="$HIL_BUILD/tools/experiment/devreach-experiment"
hil_need "$exp" "$HIL_FW"
trials=${EXPCAN_TRIALS:-20}
reaches=${EXPCAN_REACHES:-2}
head=--direct
[ "${EXPCAN_HEAD:-ideal}" = camera ] && head=
hil_warm
common="--trials $trials --checkpoints 0,$trials --reaches $reaches --seeds 1 --no-compare \
  --no-track --no-plots --no-progress $head"
[ "${EXPCAN_FULL:-0}" = 1 ] && common="--no-plots --no-progress"
rm -rf "$HIL_OUT/inproc" "$HIL_OUT/can"
hil_note "in process: devreach-experiment $common"
t0=$(date +%s)
# shellcheck disable=SC2086
if "$exp" $common --out "$HIL_OUT/inproc" > "$HIL_OUT/inproc.log" 2>&1; then
  hil_ok "in process ($(( $(date +%s) - t0 )) s)"
else
  hil_fail "the in-process run failed"
  hil_tail "$HIL_OUT/inproc.log"
fi
hil_note "two processes: devreach-experiment $common --can $HIL_CAN --lcm $HIL_LCM"
t0=$(date +%s)
# shellcheck disable=SC2086
if "$exp" $common --can "$HIL_CAN" --lcm "$HIL_LCM" --can-watchdog "${EXPCAN_WATCHDOG_S:-300}" \
    --out "$HIL_OUT/can" > "$HIL_OUT/can.log" 2>&1; then
  hil_ok "two processes ($(( $(date +%s) - t0 )) s)"
else
  hil_fail "the two-process run failed"
  hil_tail "$HIL_OUT/can.log"
fi
if [ -f "$HIL_OUT/inproc/results.json" ] && [ -f "$HIL_OUT/can/results.json" ]; then
  if "$HIL_PY" "$HIL_SRC/tests/hil/compare_results.py" "$HIL_OUT/inproc" "$HIL_OUT/can"; then
    hil_ok "results.json, reaches and maps equal"
  else
    hil_fail "the two runs differ"
  fi
  hil_note "in process:"; cat "$HIL_OUT/inproc/table.md" 2>/dev/null
  hil_note "two processes:"; cat "$HIL_OUT/can/table.md" 2>/dev/null
fi
hil_end "${EXPCAN_NAME:-experiment_can}"
