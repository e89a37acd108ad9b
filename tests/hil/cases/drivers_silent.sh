#!/bin/sh
# drivers_silent: the simulated drivers stop answering (devreach-sim is frozen with SIGSTOP in
# mid-training) -> the firmware enters its safe state within its feedback watchdog time and says
# so on LCM (DEVREACH_STATUS: phase 4 "safe", DR_FAULT_FEEDBACK_WATCHDOG and/or
# DR_FAULT_DRIVER_HEARTBEAT), and commands no torque while they are silent. When they answer
# again (SIGCONT), the recovery policy (firmware/app, docs/odrive.md) may clear and re-arm them:
# that is reported, and torque after it is allowed.
# Measured from the last frame the drivers sent (candump -L, kernel time) to the first status
# message that reports the safe state (received by tests/hil/hil_lcm, same clock). Allowed:
# the watchdog + one status period (20 ms) + 150 ms x HIL_SLOW for the VM's scheduling.
# A safe state before the drivers go silent that the firmware recovered from by itself (a driver
# heartbeat late on a loaded VM; its recovery policy re-arms) is reported, not fatal: the case
# waits for a fault-free reach after it. Allowances scale with HIL_SLOW; the rates follow
# hil_slow_rates.
. "$HIL_SRC/tests/hil/lib.sh"
hil_realtime_ok
hil_need "$HIL_FW" "$HIL_SIM" "$HIL_PROBE"
hil_warm
hil_slow_rates

dump="$HIL_OUT/candump.log"
lcm="$HIL_OUT/lcm.log"
hil_candump "$dump"
hil_lcmdump "$lcm" 120
sleep 0.5
hil_sim "$HIL_OUT/sim.log" --scenario train:1000 --seed 2
sim=$HIL_LAST_PID
sleep 0.3
hil_fw "$HIL_OUT/fw.log" --mode train --duration 100
fw=$HIL_LAST_PID

# Mid-training: a reach under way without a fault (the status line), and the last status on LCM
# (20 ms period) says so too, right before the freeze. Until then, up to 20 tries a second apart.
ready=0
k=0
if hil_wait_grep "$HIL_OUT/fw.log" 'phase=(reach|look-hand|return) faults=0x0000' 40; then
  while [ $k -lt 20 ] && [ $ready -eq 0 ]; do
    k=$((k + 1))
    sleep 1
    last=$(grep '^t=' "$HIL_OUT/fw.log" | tail -1)
    lst=$(grep ' DEVREACH_STATUS ' "$lcm" | tail -1)
    case "$last" in
      *phase=reach\ faults=0x0000*|*phase=look-hand\ faults=0x0000*|*phase=return\ faults=0x0000*)
        case "$lst" in
          *" phase=4 "*) ;;
          *" faults=0x0000 "*) ready=1 ;;
        esac ;;
    esac
    [ $ready -eq 1 ] || [ $k -gt 1 ] || hil_note "the firmware is not in a fault-free reach (a late heartbeat on a loaded VM?): waiting: $(echo "$last" | cut -c1-90)"
  done
fi
if [ $ready -eq 0 ]; then
  hil_tail "$HIL_OUT/fw.log"
  hil_fail "the firmware never got to a fault-free reach before the drivers went silent"
  hil_end drivers_silent
fi
n_safe=$(grep -c 'phase=safe' "$HIL_OUT/fw.log")
[ "$n_safe" -eq 0 ] || hil_note "note: $n_safe status line(s) in the safe state before the drivers went silent, recovered"
t_stop=$(hil_now_us)
kill -STOP "$sim"
hil_note "devreach-sim frozen (SIGSTOP) at $t_stop us"
sleep 2
hil_alive "$fw" || hil_fail "devreach-fw exited when the drivers went silent (it should stay, safe)"
t_cont=$(hil_now_us)
kill -CONT "$sim"
sleep 0.3
hil_stop "$fw"
hil_stop "$sim"
sleep 0.3
hil_stop "$HIL_LCM_PID"
hil_drain "$dump"
hil_stop "$HIL_DUMP_PID"

# The last frame from the drivers (nodes 0 and 1: ids 0x001, 0x009, 0x021, 0x029) before the stop.
t_last=$(tr -d '()' < "$dump" | awk -v ts="$t_stop" '
  $3 ~ /^(001|009|021|029)#/ { t = $1 * 1e6; if (t <= ts + 5000) last = t }
  END { if (last) printf "%.0f\n", last }')
# The first status after that which reports the safe state with a feedback/heartbeat fault.
t_safe=$(awk -v tl="${t_last:-0}" '
  function hex(s,   i, v) { s = tolower(s); sub(/^0x/, "", s); v = 0
    for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
    return v }
  $2 == "DEVREACH_STATUS" && $1 > tl {
    ph = ""; f = "0"
    for (i = 3; i <= NF; i++) { split($i, kv, "="); if (kv[1] == "phase") ph = kv[2]; if (kv[1] == "faults") f = kv[2] }
    if (ph == 4 && hex(f) % 4 != 0) { print $1; exit }   # DR_FAULT_FEEDBACK_WATCHDOG | DRIVER_HEARTBEAT
  }' "$lcm")
safe_line=$(awk -v t="${t_safe:-x}" '$1 == t' "$lcm" | cut -c1-140)
before=$(awk -v tl="${t_last:-0}" '$2 == "DEVREACH_STATUS" && $1 <= tl' "$lcm" | tail -1 | cut -c1-140)
wd=$HIL_FW_WATCHDOG_MS
lim_ms=$((wd + 20 + $(hil_scale 150)))
echo "last status before: $before"
echo "first safe status:  $safe_line"
if [ -z "$t_last" ]; then
  hil_fail "no frame from the drivers in $dump"
elif [ -z "$t_safe" ]; then
  hil_fail "no DEVREACH_STATUS with phase=4 (safe) and a feedback/heartbeat fault after the drivers went silent"
else
  lat_ms=$(( (t_safe - t_last) / 1000 ))
  echo "drivers silent -> safe state on LCM: $lat_ms ms (watchdog $wd ms, allowed $lim_ms ms)"
  if [ "$lat_ms" -le "$lim_ms" ]; then
    hil_ok "safe state reported on LCM $lat_ms ms after the last driver frame"
  else
    hil_fail "safe state reported $lat_ms ms after the last driver frame (allowed $lim_ms ms)"
  fi
  # No torque after the safe state while the drivers are silent: every Set_Input_Torque
  # (0x00E, 0x02E) from then until SIGCONT is 0.
  bad=$(tr -d '()' < "$dump" | awk -v ts="$t_safe" -v tc="$t_cont" '
    $3 ~ /^(00E|02E)#/ { t = $1 * 1e6; split($3, p, "#"); q = substr(p[2], 1, 8); if (t > ts + 5000 && t < tc && q != "00000000" && q != "00000080") n++ }
    END { print n + 0 }')
  [ "$bad" -eq 0 ] && hil_ok "no torque commanded after the safe state while the drivers were silent" \
    || hil_fail "$bad non-zero torque commands after the safe state while the drivers were silent"
  # After SIGCONT: Clear_Errors (0x018, 0x038) is the recovery policy's first step (reported).
  ce=$(tr -d '()' < "$dump" | awk -v tc="$t_cont" '$3 ~ /^(018|038)#/ && $1 * 1e6 > tc { n++ } END { print n + 0 }')
  hil_note "after the drivers answered again: $ce Clear_Errors frame(s) (recovery policy)"
fi
hil_tail "$HIL_OUT/fw.log" 4
hil_end drivers_silent
