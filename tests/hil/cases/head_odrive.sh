#!/bin/sh
# head_odrive: the head's motors as two ODrive axes on the CAN bus (issue 15). devreach-sim
# --head odrive puts its head's joints on two virtual ODrive axes in position control (nodes 2
# pan and 3 tilt, sim/head_drv.h) on the vcan bus, beside the arm's drivers (nodes 0, 1).
# devreach-head --can arms them (Clear_Errors, Set_Controller_Mode POSITION_CONTROL +
# POS_FILTER, Set_Axis_State CLOSED_LOOP_CONTROL), reads their heartbeats and encoder
# estimates, and sends its gaze servo's equilibrium point as Set_Input_Pos (turns). sim_camera
# renders the scene (sim/render.c) from the simulated head's true joint angles (--pose-from-truth:
# DEVREACH_SIM_TRUTH's pan and tilt) and sends MJPEG images on LCM. For two targets devreach-head
# must fixate, and both its fixation and the simulated head's true joint angles (devreach-sim's
# exit line) must be within TOL_DEG of the ground truth (sim_camera --print-truth: the head
# angles towards the target's top). No frame may be rejected on either side.
#
# Speed: the verdict waits for a fixation, which needs the image error under head.fix_error_deg
# with the head still (its estimated speed under head.fix_speed_degps). sim_camera's frames
# follow the simulator's clock (--pose-from-truth: one per 100 ms of simulated time, stamped
# with it), so the head moves as far between two frames however fast the VM runs devreach-sim
# (no firmware here: the arm stays IDLE, its estimates at 100 Hz to spare the VM). A seek that times out (head.seek_timeout_s,
# 100 s of image time) is started again, up to 5 times, from where the head stopped (entering
# closed loop, an axis holds where it is), so a slow VM (a frame a second) only takes longer.
set -u
TOL_DEG=1.0
sim="$HIL_BUILD/sim/devreach-sim"
head="$HIL_BUILD/tools/head/devreach-head"
cam="$HIL_BUILD/tools/head/sim_camera"
pids=""
stop_all() {
  for p in $pids; do kill -TERM "$p" 2>/dev/null; done
  for p in $pids; do wait "$p" 2>/dev/null; done
  pids=""
}
fail() { echo "head_odrive: $*"; stop_all; exit 1; }
[ -x "$sim" ] || fail "$sim not built"
[ -x "$head" ] && [ -x "$cam" ] || fail "devreach-head or sim_camera not built (OpenCV?)"
case "$HIL_LCM" in
  *\?*) lcm="$HIL_LCM&recv_buf_size=4194304" ;;
  *) lcm="$HIL_LCM?recv_buf_size=4194304" ;;
esac
printf '[head]\nseek_timeout_s = 100\n' > "$HIL_OUT/plant.ini"
printf '[drivers]\nencoder_rate_hz = 100\n' > "$HIL_OUT/sim_plant.ini"
deg() { # deg "pan=A tilt=B" "pan=C tilt=D": |A-C| |B-D| in degrees
  echo "$1 $2" | awk '{
      for (i = 1; i <= NF; i++) {
        if ($i ~ /^pan=/ && !fp) { fp = 1; a = substr($i, 5) } else if ($i ~ /^pan=/) c = substr($i, 5)
        if ($i ~ /^tilt=/ && !ft) { ft = 1; b = substr($i, 6) } else if ($i ~ /^tilt=/) d = substr($i, 6)
      }
      x = (a - c) * 57.29578; y = (b - d) * 57.29578
      if (x < 0) x = -x; if (y < 0) y = -y
      printf "%.3f %.3f\n", x, y }'
}
within() { echo "$1" | awk -v t=$TOL_DEG '{ exit !($1 <= t && $2 <= t) }'; }
n=0
for target in 260,210 350,100; do
  n=$((n + 1))
  truth=$("$cam" --print-truth --target "$target") || fail "sim_camera --print-truth failed"
  candump -L "$HIL_CAN,040:7C0" > "$HIL_OUT/candump$n.log" & # nodes 2 and 3 only
  pids="$pids $!"
  "$sim" --can "$HIL_CAN" --lcm "$lcm" --plant "$HIL_OUT/sim_plant.ini" --head odrive \
      --scenario evaluate:1 --duration 100000 --truth-hz 20 > "$HIL_OUT/sim$n.out" 2>&1 &
  simpid=$!
  # both head axes' heartbeats (ids 0x041, 0x061) before devreach-head arms them
  i=0
  while ! { grep -q " 041#" "$HIL_OUT/candump$n.log" && grep -q " 061#" "$HIL_OUT/candump$n.log"; } \
        2>/dev/null && [ $i -lt 600 ]; do
    sleep 0.1
    i=$((i + 1))
  done
  grep -q " 041#" "$HIL_OUT/candump$n.log" || { kill -TERM $simpid; cat "$HIL_OUT/sim$n.out"; \
      fail "no heartbeat from the head's node 2"; }
  "$cam" --lcm "$lcm" --pose-from-truth --target "$target" --format mjpeg --size 320x240 \
      --rate 10 --noise 0.02 > "$HIL_OUT/cam$n.out" 2>&1 &
  pids="$pids $!"
  attempt=0
  fix=""
  while [ -z "$fix" ] && [ $attempt -lt 5 ]; do
    attempt=$((attempt + 1))
    hout="$HIL_OUT/head$n.$attempt.out"
    herr="$HIL_OUT/head$n.$attempt.err"
    "$head" --lcm-image --lcm "$lcm" --can "$HIL_CAN" --nodes 2,3 --plant "$HIL_OUT/plant.ini" \
        --gaze target --stats-every 5 > "$hout" 2> "$herr" &
    headpid=$!
    while kill -0 $headpid 2>/dev/null && ! grep -q '^fixation ' "$hout" 2>/dev/null \
          && ! grep -q 'timeouts=[1-9]' "$herr" 2>/dev/null; do
      sleep 0.2
    done
    grep -q '^fixation ' "$hout" && sleep 1 # the head holds still where it fixated
    kill -TERM $headpid 2>/dev/null
    wait $headpid 2>/dev/null
    fix=$(grep -m1 '^fixation ' "$hout")
    [ -n "$fix" ] || echo "head_odrive: target $target: attempt $attempt: no fixation (seek timed out)"
  done
  sleep 0.5 # devreach-head's IDLE frames reach the axes; the joints stay where they are
  kill -TERM $simpid 2>/dev/null
  wait $simpid 2>/dev/null
  stop_all
  grep -v 'LCM UDP\|is smaller than\|multicast_setup\|^$\|^\*\*' "$herr"
  cat "$HIL_OUT/sim$n.out"
  [ -n "$fix" ] || fail "target $target: no fixation from devreach-head"
  echo "head_odrive: target $target: $fix"
  echo "head_odrive: target $target: $truth"
  err=$(deg "$fix" "$truth")
  echo "head_odrive: target $target: fixation error pan $(echo $err | cut -d' ' -f1) deg, tilt $(echo $err | cut -d' ' -f2) deg (tolerance $TOL_DEG)"
  within "$err" || fail "target $target: the fixation is more than $TOL_DEG degrees off the truth"
  # the simulated head's true joints at the end (devreach-sim's exit lines)
  jp=$(sed -n 's/.*head axis pan (node 2): joint \([-0-9.]*\) rad.*/\1/p' "$HIL_OUT/sim$n.out")
  jt=$(sed -n 's/.*head axis tilt (node 3): joint \([-0-9.]*\) rad.*/\1/p' "$HIL_OUT/sim$n.out")
  [ -n "$jp" ] && [ -n "$jt" ] || fail "target $target: devreach-sim printed no head axis lines"
  err=$(deg "pan=$jp tilt=$jt" "$truth")
  echo "head_odrive: target $target: simulated joints pan=$jp tilt=$jt: error pan $(echo $err | cut -d' ' -f1) deg, tilt $(echo $err | cut -d' ' -f2) deg"
  within "$err" || fail "target $target: the simulated head does not point at the target"
  for ax in pan tilt; do
    line=$(grep "head axis $ax " "$HIL_OUT/sim$n.out")
    echo "$line" | grep -q " 0 rejected, 0 unknown, 0 modes refused" \
      || fail "target $target: the $ax axis rejected frames: $line"
    echo "$line" | grep -q " 0 position commands" \
      && fail "target $target: the $ax axis got no position command"
  done
  grep -q "odrive: .* rx_rejected=0 " "$herr" \
    || fail "target $target: devreach-head rejected frames from the axes (or printed no counters)"
done
echo "head_odrive: ok ($n targets fixated by devreach-head through the simulator's ODrive head axes within $TOL_DEG degrees)"
