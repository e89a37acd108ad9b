#!/bin/sh
# lie_burst: a bus that lies (issue 20): the encoder estimates arrive in a burst after a gap.
# devreach-sim --inject burst:0.02@12: at 12 s (simulated) both drivers hold their
# Get_Encoder_Estimates back for 20 ms, then send them all at once (heartbeats untouched). In
# lockstep the firmware, getting no estimates, ticks every two periods (its fallback) and the
# simulator steps on those ticks: the gap lasts 10 fallback ticks of wall clock (measured on
# the loaded VM: 5 to 90 ms each). The documented outcome (firmware/safety.h, README "A bus
# that lies"): a burst after a gap shorter than the feedback watchdog (--watchdog-ms 450) is
# tolerated (the latest estimate is used; the gap widens the jump allowance); a longer gap
# trips the watchdog, a fault the recovery policy clears. Asserts (the bus on the whole
# candump log, at the end):
#   1. the bus shows it: a gap of >= 15 ms in the shoulder's estimates, then >= 8 of them
#      within 30 ms, in a candump log that covers the burst +-1 s and dropped nothing;
#   2. never DR_FAULT_FEEDBACK_IMPLAUSIBLE, never latched; a feedback-watchdog safe state right
#      after the burst only when the gap on the bus was longer than the watchdog; training goes
#      on (a status with phase != 4 after the burst);
#   3. every Set_Input_Torque within the limits; every frame decodes with tools/devreach.dbc.
. "$HIL_SRC/tests/hil/lib.sh"
. "$HIL_SRC/tests/hil/cases/faults.inc"
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
fl_start --inject burst:0.02@12
fl_wait_fw_t 9 80
c0=$(fl_off "$FL_DUMP"); l0=$(fl_off "$FL_LCM")
if ! t_i=$(fl_injected burst 200); then
  hil_tail "$HIL_OUT/sim.log"
  hil_fail "devreach-sim did not inject the burst"
  hil_end lie_burst
fi
fl_before "$t_i"   # judged at the injection: the check may come after it
hil_note "devreach-sim: estimates held back for 20 ms (simulated) from $t_i us"
c0=$(fl_off_at "$FL_DUMP" 0 $((t_i - 1000000))); l0=$(fl_off_at "$FL_LCM" 0 $((t_i - 1000000)))
sleep 5

# 2
bad=$(fl_scan_st "$l0" 'bit(fl, 32) || f["drv_latched"] == 1')
[ -z "$bad" ] && hil_ok "tolerated: no DR_FAULT_FEEDBACK_IMPLAUSIBLE, not latched" \
  || hil_fail "a fault from the burst at $bad us: $(grep "^$bad DEVREACH_STATUS" "$FL_LCM" | cut -c1-120)"
[ -n "$(fl_wait_st "$l0" 30 'ph != 4' $((t_i + 1000000)))" ] && hil_ok "training goes on after the burst" \
  || hil_fail "in the safe state after the burst"

# 3
hil_stop "$FL_FW"
hil_stop "$FL_SIM"
fl_dump_stop
# 1 (the log must cover the burst: candump on a local file keeps up, fl_dump_stop lets it write
# its backlog; a log that ends early, or with frames candump dropped, is a failure, not a skip)
first=$(grep -m1 -E '^\([0-9.]+\) ' "$FL_DUMP" | sed -n 's/^(\([0-9]*\)\.\([0-9]*\)).*/\1\2/p')
last=$(grep -E '^\([0-9.]+\) ' "$FL_DUMP" | tail -n 1 | sed -n 's/^(\([0-9]*\)\.\([0-9]*\)).*/\1\2/p')
drops=$(grep -c '^DROPCOUNT' "$FL_DUMP")
g=$(tail -c +$((c0 + 1)) "$FL_DUMP" | grep -E '^\([0-9.]+\) [^ ]+ 009#' |
    sed -n 's/^(\([0-9]*\)\.\([0-9]*\)).*/\1\2/p' | awk -v t="$t_i" '
  $1 > t - 1000000 && $1 < t + 4000000 { ts[++n] = $1 }
  END { bc = 0; bg = 0
        for (i = 2; i <= n; i++) if (ts[i] - ts[i - 1] > 15000) {
          c = 0; for (k = i; k <= n && ts[k] < ts[i] + 30000; k++) c++
          if (c > bc) { bc = c; bg = ts[i] - ts[i - 1] } }
        printf "%d %d\n", bg / 1000, bc }')
gap_ms=${g%% *}; burst=${g#* }
echo "in the shoulder's estimates: a gap of $gap_ms ms, then $burst estimates within 30 ms"
if [ -z "$last" ] || [ "${first:-0}" -gt $((t_i - 1000000)) ] || [ "$last" -lt $((t_i + 1000000)) ]; then
  hil_fail "candump's log does not cover the burst ($t_i us) +-1 s: it holds ${first:-nothing} .. ${last:-nothing} us"
elif [ "$drops" -gt 0 ]; then
  hil_fail "candump dropped frames ($drops DROPCOUNT lines): the log is not the bus"
elif [ "${gap_ms:-0}" -ge 15 ] && [ "${burst:-0}" -ge 8 ]; then
  hil_ok "the bus shows the gap ($gap_ms ms) and the burst ($burst frames)"
else
  hil_fail "no gap of >= 15 ms followed by >= 8 estimates within 30 ms (gap $gap_ms ms, $burst frames)"
fi

wd=$(fl_scan_st "$l0" 'ph == 4 && bit(fl, 1) && !bit(fl, 2)' $((t_i - 100000)))
if [ -n "$wd" ] && [ "$wd" -lt $((t_i + 2000000)) ]; then
  [ "${gap_ms:-0}" -gt "$HIL_FW_WATCHDOG_MS" ] && hil_note "feedback watchdog after a $gap_ms ms gap (longer than its $HIL_FW_WATCHDOG_MS ms: a VM stall)" \
    || hil_fail "feedback-watchdog fault after a gap of $gap_ms ms, shorter than the watchdog ($HIL_FW_WATCHDOG_MS ms)"
fi
fl_torque_ok
fl_dbc_ok
hil_tail "$HIL_OUT/fw.log" 3
hil_end lie_burst
