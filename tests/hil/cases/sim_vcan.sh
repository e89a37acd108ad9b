#!/bin/sh
# sim_vcan: devreach-sim's virtual ODrive drivers on a real SocketCAN bus, driven with cansend
# like a host would (sim/drivers.h): IDLE heartbeats at start; Set_Controller_Mode(TORQUE) +
# Set_Axis_State(CLOSED_LOOP) + Set_Input_Torque close the loop (heartbeat state 8), one
# lockstep step per command; bad frames (-Inf torque, short DLC) are counted, not applied; when
# the commands stop the command watchdog latches WATCHDOG_TIMER_EXPIRED (0x01000000) and IDLE. Estimates of both nodes flow. On LCM, a
# TARGET gaze request (DEVREACH_GAZE) gets one TARGET fixation (DEVREACH_FIXATION) whose angles
# point at the first calibrated target, and DEVREACH_SIM_TRUTH flows.
set -u
sim="$HIL_BUILD/sim/devreach-sim"
[ -x "$sim" ] || { echo "sim_vcan: $sim not built"; exit 1; }
[ -x "$HIL_BUILD/tests/sim/sim_lcm_probe" ] || { echo "sim_vcan: sim_lcm_probe not built"; exit 1; }
log="$HIL_OUT/sim_candump.log"
rm -f "$log"
candump -L "$HIL_CAN" > "$log" &
dump=$!
# a slow VM can take a while per cansend: a 400 ms watchdog and 20 Hz heartbeats keep the case
# independent of that (the plant file sets them; everything else is the default plant)
printf '[drivers]\nwatchdog_ms = 400\nheartbeat_rate_hz = 20\n' > "$HIL_OUT/sim_plant.ini"
"$sim" --can "$HIL_CAN" --lcm "$HIL_LCM" --plant "$HIL_OUT/sim_plant.ini" --duration 600 \
    --scenario evaluate:1 > "$HIL_OUT/sim.out" 2>&1 &
simpid=$!
sleep 0.5
# LCM: ask for the target, wait for its fixation (in the background, while CAN is exercised)
"$HIL_BUILD/tests/sim/sim_lcm_probe" "$HIL_LCM" 20000 > "$HIL_OUT/sim_lcm.out" 2>&1 &
py=$!
# wait for the drivers' first heartbeat (the process may start slowly in the VM)
i=0
while ! grep -q " 001#" "$log" 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
cansend "$HIL_CAN" 00B#0100000001000000
cansend "$HIL_CAN" 007#08000000
# lockstep: each torque command lets one 1 ms step run; 150 of them span a heartbeat (50 ms)
i=0
while [ $i -lt 150 ]; do cansend "$HIL_CAN" 00E#0000803F; i=$((i + 1)); done
cansend "$HIL_CAN" 00E#000080FF
cansend "$HIL_CAN" 00E#00
# the watchdog trips 400 ms (simulated) after the last command: wait for its heartbeat
i=0
while ! grep -q " 001#0000000101000100\$" "$log" 2>/dev/null && [ $i -lt 600 ]; do
  sleep 0.1
  i=$((i + 1))
done
pyrc=0
wait $py || pyrc=$?
kill -TERM $simpid 2>/dev/null || true
rc=0
wait $simpid || rc=$?
sleep 0.2
kill $dump 2>/dev/null || true
wait $dump 2>/dev/null || true
cat "$HIL_OUT/sim.out" "$HIL_OUT/sim_lcm.out"
fail() { echo "sim_vcan: $*"; exit 1; }
[ $rc -eq 0 ] || fail "devreach-sim exited $rc"
[ $pyrc -eq 0 ] || fail "no TARGET fixation on the first calibrated target over LCM"
grep -q " 001#0000000001000100\$" "$log" || fail "no IDLE heartbeat from node 0"
grep -q " 001#0000000008000100\$" "$log" || fail "node 0 never reported CLOSED_LOOP_CONTROL"
grep -q " 001#0000000101000100\$" "$log" || fail "node 0 never reported WATCHDOG_TIMER_EXPIRED + IDLE"
n0=$(grep -c " 009#" "$log" || true)
n1=$(grep -c " 029#" "$log" || true)
[ "$n0" -gt 100 ] && [ "$n1" -gt 100 ] || fail "too few encoder estimates ($n0, $n1)"
grep -q "watchdog trips 1/0" "$HIL_OUT/sim.out" || fail "watchdog trips not 1/0"
grep -q "torque commands 15[01]/0" "$HIL_OUT/sim.out" || fail "not every torque command was taken"
grep -q "rejected frames 2/0" "$HIL_OUT/sim.out" || fail "bad frames not counted as 2/0"
echo "sim_vcan: ok ($n0 + $n1 estimates)"
