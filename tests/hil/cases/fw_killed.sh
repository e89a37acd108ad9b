#!/bin/sh
# fw_killed: the firmware is killed in mid-training -> the drivers' command watchdog disarms the
# axes; the firmware restarts -> it loads the map it saved.
#   A. devreach-fw trains 2 trials and is stopped (SIGTERM): it saves its map (generation G).
#   B. devreach-fw restarts: it loads generation G; it trains on and is killed (SIGKILL) while
#      the axes are armed (heartbeat Axis_State 8) and a reach is under way. Within the drivers'
#      watchdog (the hil plant's drivers.watchdog_ms) + one heartbeat period + 150 ms, both
#      drivers' heartbeats say Axis_State 1 (IDLE) with WATCHDOG_TIMER_EXPIRED (0x01000000).
#   C. devreach-fw restarts again: it loads the map it saved, generation G, with the cells it
#      had (the kill lost only what B learnt since, and left the files intact), and re-arms the
#      drivers: its recovery policy sends Clear_Errors (the watchdog error is latched in the
#      drivers) and Set_Axis_State(CLOSED_LOOP): within the recovery backoff + 5 s both
#      heartbeats say Axis_State 8 with Axis_Error 0, and its status line says a try was made.
# Allowances scale with HIL_SLOW, the rates follow hil_slow_rates (tests/hil/lib.sh).
. "$HIL_SRC/tests/hil/lib.sh"
hil_realtime_ok
hil_need "$HIL_FW" "$HIL_SIM"
hil_warm
hil_slow_rates

map="$HIL_OUT/map.bin"
rm -f "$map".*
dump="$HIL_OUT/candump.log"
hil_candump "$dump" 001:7FF,021:7FF     # the drivers' heartbeats only
hil_sim "$HIL_OUT/sim.log" --scenario train:1000 --seed 3
sim=$HIL_LAST_PID
sleep 0.3

# trials_in LOG: the trials count of the last status line.
trials_in() { sed -n 's/.* trials=\([0-9]*\) .*/\1/p' "$1" | tail -1; }
# wait_trials LOG N SECONDS: until the status line says trials >= N. A safe state the firmware
# recovered from by itself (its recovery policy: a driver heartbeat late on a loaded VM) is
# reported, not fatal; one it did not recover from ends the wait when the time is up.
wait_trials() {
  k=0
  while [ $k -lt $(hil_scale $(($3 * 2))) ]; do
    t=$(trials_in "$1")
    [ -n "$t" ] && [ "$t" -ge "$2" ] && break
    sleep 0.5
    k=$((k + 1))
  done
  grep -q 'phase=safe' "$1" &&
    echo "note: $1: safe state entered $(grep -c 'recovery: Clear_Errors' "$1") time(s) recovered"
  t=$(trials_in "$1")
  [ -n "$t" ] && [ "$t" -ge "$2" ]
}

# A
hil_fw "$HIL_OUT/fw-a.log" --map "$map" --mode train --duration 120
fw=$HIL_LAST_PID
if ! wait_trials "$HIL_OUT/fw-a.log" 2 60; then
  hil_tail "$HIL_OUT/fw-a.log"
  hil_fail "run A: no 2 trials in 60 s"
  hil_end fw_killed
fi
hil_stop "$fw" TERM
gen=$(sed -n 's/.*map saved to .* (generation \([0-9]*\)).*/\1/p' "$HIL_OUT/fw-a.log" | tail -1)
[ -n "$gen" ] || { hil_tail "$HIL_OUT/fw-a.log"; hil_fail "run A saved no map"; hil_end fw_killed; }
hil_ok "run A: $(trials_in "$HIL_OUT/fw-a.log") trials, map saved (generation $gen)"

# B. On a loaded VM the firmware may go to its safe state (a late heartbeat or estimate: it
# recovers by itself) just before the kill, and the drivers are then already disarmed: that
# kill proves nothing, so run B is made again (at most 3 times, each said) when the drivers
# were not armed at the kill and the firmware's log shows a safe state after its last reach.
attempt=1
while :; do
  logb="$HIL_OUT/fw-b.log"
  [ $attempt -gt 1 ] && logb="$HIL_OUT/fw-b$attempt.log"
  sleep 0.5
  hil_fw "$logb" --map "$map" --mode train --duration 120
  fw=$HIL_LAST_PID
  hil_wait_grep "$logb" 'map loaded from' 10
  loaded_b=$(grep -m1 'map loaded from' "$logb")
  echo "run B ($attempt): $loaded_b"
  cells=$(echo "$loaded_b" | sed -n "s/.*(generation $gen, \([0-9]*\) cells visited).*/\1/p")
  [ -n "$cells" ] || hil_fail "run B did not load generation $gen: '${loaded_b:-nothing}'"
  if ! wait_trials "$logb" 1 60; then
    hil_tail "$logb"
    hil_fail "run B: no trial in 60 s"
    hil_end fw_killed
  fi
  # Kill it during a reach (the status line says phase=reach), while the axes are armed.
  hil_wait_grep "$logb" "phase=reach faults=0x0000 trials=$(trials_in "$logb") " 20
  t_kill=$(hil_now_us)
  kill -KILL "$fw"
  wait "$fw" 2>/dev/null
  hil_note "devreach-fw killed (SIGKILL) at $t_kill us, $(trials_in "$logb") trials into run B"
  hb_ms=$(awk -v hz="$HIL_DRV_HB_HZ" 'BEGIN { printf "%d", 1000 / hz + 0.5 }')
  lim_ms=$((HIL_DRV_WATCHDOG_MS + hb_ms + $(hil_scale 150)))
  sleep $(awk -v ms="$lim_ms" 'BEGIN { printf "%.1f", ms / 1000 + 0.7 }')
  hil_dump_until "$dump" $((t_kill + lim_ms * 1000 + 200000))
  # Heartbeats (id 0x001 shoulder, 0x021 elbow): byte 0-3 Axis_Error LE, byte 4 Axis_State.
  armed_all=1
  for id in 001 021; do
    st=$(tr -d '()' < "$dump" | awk -v ts="$t_kill" -v id="$id" '
      $3 ~ "^" id "#" { t = $1 * 1e6; split($3, p, "#"); if (t <= ts) st = substr(p[2], 9, 2) }
      END { print st }')
    [ "$st" = 08 ] || armed_all=0
  done
  safe_after_reach=$(awk '/phase=reach faults=0x0000/ { s = 0 } /fault, safe state/ { s = 1 }
    END { print s + 0 }' "$logb")
  if [ $armed_all -eq 0 ] && [ "$safe_after_reach" = 1 ] && [ $attempt -lt 3 ]; then
    hil_note "run B ($attempt): the firmware went to its safe state just before the kill (the drivers already disarmed; a stalled VM): run B again"
    attempt=$((attempt + 1))
    continue
  fi
  break
done
[ $attempt -gt 1 ] && hil_note "run B took $attempt attempts"

for node in 001:shoulder 021:elbow; do
  id=${node%%:*}
  nm=${node#*:}
  armed=$(tr -d '()' < "$dump" | awk -v ts="$t_kill" -v id="$id" '
    $3 ~ "^" id "#" { t = $1 * 1e6; split($3, p, "#"); if (t <= ts) st = substr(p[2], 9, 2) }
    END { print st }')
  [ "$armed" = 08 ] || hil_fail "$nm: not armed when the firmware was killed (Axis_State 0x${armed:-none})"
  t_dis=$(tr -d '()' < "$dump" | awk -v ts="$t_kill" -v id="$id" '
    $3 ~ "^" id "#" { t = $1 * 1e6; split($3, p, "#")
      if (t > ts && substr(p[2], 9, 2) == "01" && substr(p[2], 7, 2) == "01") { printf "%.0f\n", t; exit } }')
  if [ -z "$t_dis" ]; then
    hil_fail "$nm: no heartbeat with Axis_State IDLE and WATCHDOG_TIMER_EXPIRED after the kill"
  else
    ms=$(( (t_dis - t_kill) / 1000 ))
    if [ "$ms" -le "$lim_ms" ]; then
      hil_ok "$nm: disarmed by its watchdog, reported $ms ms after the kill (watchdog $HIL_DRV_WATCHDOG_MS ms, allowed $lim_ms ms)"
    else
      hil_fail "$nm: disarmed $ms ms after the kill (allowed $lim_ms ms)"
    fi
  fi
done

# C
t_c=$(hil_now_us)
hil_fw "$HIL_OUT/fw-c.log" --map "$map" --mode train --duration 120
fw=$HIL_LAST_PID
hil_wait_grep "$HIL_OUT/fw-c.log" 'map (loaded from|in .* unusable)|no map in' 10
loaded_c=$(grep -m1 -E 'map (loaded from|in .* unusable)|no map in' "$HIL_OUT/fw-c.log")
echo "run C: $loaded_c"
case "$loaded_c" in
  *"map loaded from $map (generation $gen, $cells cells visited)"*)
    hil_ok "run C loaded the map it saved: generation $gen, $cells cells" ;;
  *) hil_fail "run C did not load generation $gen with $cells cells: '${loaded_c:-nothing}'" ;;
esac
# The restarted firmware must clear the drivers' latched watchdog error and arm them again.
if hil_wait_grep "$HIL_OUT/fw-c.log" 'drv=\(2,2\).* rec=[1-9]' 15; then
  hil_ok "run C re-armed the drivers: $(grep -m1 -E 'drv=\(2,2\).* rec=[1-9]' "$HIL_OUT/fw-c.log" | sed 's/.*\(faults=[^ ]*\).*\(rec=[^ ]*\).*/\1 \2/')"
else
  hil_tail "$HIL_OUT/fw-c.log"
  hil_fail "run C did not re-arm the drivers: $(grep '^t=' "$HIL_OUT/fw-c.log" | tail -1 | cut -c1-120)"
fi
sleep 0.5
hil_dump_until "$dump" $(hil_now_us)
for node in 001:shoulder 021:elbow; do
  id=${node%%:*}
  nm=${node#*:}
  t_arm=$(tr -d '()' < "$dump" | awk -v ts="$t_c" -v id="$id" '
    $3 ~ "^" id "#" { t = $1 * 1e6; split($3, p, "#")
      if (t > ts && substr(p[2], 1, 8) == "00000000" && substr(p[2], 9, 2) == "08") { printf "%.0f\n", t; exit } }')
  if [ -n "$t_arm" ]; then
    hil_ok "$nm: heartbeat says CLOSED_LOOP_CONTROL without error $(( (t_arm - t_c) / 1000 )) ms after run C started"
  else
    hil_fail "$nm: no heartbeat with Axis_State 8 and Axis_Error 0 after run C started"
  fi
done
grep -q 'recovery: Clear_Errors and re-arm' "$HIL_OUT/fw-c.log" \
  && hil_ok "run C logged its recovery step" || hil_fail "run C logged no recovery step"
hil_stop "$fw"
hil_stop "$sim"
hil_end fw_killed
