#!/bin/sh
# protocol: protocol conformance on the bus. devreach-fw trains against devreach-sim for a few
# seconds while candump -L records every frame; protocol.check (on the host, after the run)
# decodes the whole log with tools/devreach.dbc (cantools): no unknown id, every frame with the
# DBC's length and its signals in range, and the frame rates as configured (the hil plant's
# encoder and heartbeat rates, devreach-fw's --rate and its CAN status rate). On a slow VM the
# encoder and control rates are lowered to what it sustains (lib.sh: hil_slow_rates); the check
# compares with the rates configured.
. "$HIL_SRC/tests/hil/lib.sh"
hil_realtime_ok
hil_need "$HIL_FW" "$HIL_SIM"
hil_warm
hil_slow_rates
dump="$HIL_OUT/candump.log"
secs=10
# One 10 s run; when the firmware went to its safe state in it (a driver heartbeat late by more
# than its 500 ms timeout: a stalled VM, not the protocol), the rates of that run mean nothing:
# it is reported and run again, 3 tries at most.
try=0
while :; do
  try=$((try + 1))
  rm -f "$dump"
  hil_candump "$dump"
  sleep 0.3
  hil_sim "$HIL_OUT/sim.log" --scenario train:1000 --seed 4
  sim=$HIL_LAST_PID
  sleep 0.3
  hil_fw "$HIL_OUT/fw.log" --mode train --duration $secs
  fw=$HIL_LAST_PID
  hil_wait_exit "$fw" $((secs + 10))
  [ "$HIL_RC" -eq 0 ] || hil_fail "devreach-fw --duration $secs exited $HIL_RC"
  sleep 0.3
  hil_stop "$sim"
  hil_drain "$dump"
  hil_stop "$HIL_DUMP_PID"
  hil_tail "$HIL_OUT/fw.log" 3
  grep -q 'phase=safe' "$HIL_OUT/fw.log" || break
  if [ $try -ge 3 ]; then
    hil_fail "the firmware entered its safe state in each of $try runs"
    break
  fi
  hil_note "try $try: the firmware entered its safe state (a stalled VM?): $(grep -m1 'phase=safe' "$HIL_OUT/fw.log" | cut -c1-60); again"
  sleep 1
done
# What the check must find (written for protocol.check).
{
  echo "ENCODER_HZ=$(sed -n 's/^encoder_rate_hz *= *\([0-9.]*\).*/\1/p' "$HIL_PLANT")"
  echo "HEARTBEAT_HZ=$HIL_DRV_HB_HZ"
  echo "TORQUE_HZ=$HIL_RATE"
  echo "DURATION_S=$secs"
} > "$HIL_OUT/rates.env"
lines=$(wc -l < "$dump")
echo "candump -L: $lines frames in $dump"
[ "$lines" -gt 100 ] || hil_fail "candump recorded only $lines frames"
hil_end protocol
