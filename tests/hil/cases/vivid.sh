#!/bin/sh
# vivid: devreach-head's real V4L2 path (issue 15). The kernel's vivid test driver (loaded by the
# VM: tests/hil/hil-run's module list) emulates an HDMI output and an HDMI capture; with both at
# 640x480 YUYV and the capture's loop_video control on, what is written to the output comes
# back out of the capture (Documentation/admin-guide/media/vivid.rst). sim_camera renders the
# simulator's scene (sim/render.c) from devreach-head's head pose (DEVREACH_HEAD_STATE on LCM)
# and writes it to vivid's output; devreach-head captures it from vivid's capture device with
# OpenCV's V4L2 backend (--camera), servoes its simulated head onto the green target and prints
# its fixation. For two targets the fixation must be within TOL_DEG of the ground truth: the
# head angles towards the target's top (sim_camera --print-truth).
set -u
TOL_DEG=1.0
fail() { echo "vivid: $*"; exit 1; }
head="$HIL_BUILD/tools/head/devreach-head"
cam="$HIL_BUILD/tools/head/sim_camera"
[ -x "$head" ] && [ -x "$cam" ] || fail "devreach-head or sim_camera not built (OpenCV?)"
command -v v4l2-ctl >/dev/null || { echo "vivid: v4l2-ctl missing (apt-get install v4l-utils)"; exit 77; }
cap=""
out=""
for d in /sys/class/video4linux/video*; do
  [ -e "$d/name" ] || continue
  case "$(cat "$d/name")" in
    vivid-*-vid-cap) [ -n "$cap" ] || cap="/dev/${d##*/}" ;;
    vivid-*-vid-out) [ -n "$out" ] || out="/dev/${d##*/}" ;;
  esac
done
if [ -z "$cap" ] || [ -z "$out" ]; then
  ls /sys/class/video4linux 2>&1
  [ "$HIL_MODE" = vm ] && fail "no vivid capture and output devices (vivid.ko not loaded?)"
  echo "vivid: this host has no vivid devices (modprobe vivid); skipped"
  exit 77
fi
echo "vivid: capture $cap, output $out"
# HDMI on both sides (vivid's defaults: input 3 and output 1 are HDMI), 640x480p59.94 (the
# first DV timing), YUYV, progressive; the loop on and the OSD text off on the capture side.
v4l2-ctl -d "$out" --set-output=1 >/dev/null || fail "cannot select the HDMI output"
v4l2-ctl -d "$cap" --set-input=3 >/dev/null || fail "cannot select the HDMI input"
for d in "$out" "$cap"; do
  v4l2-ctl -d "$d" --set-dv-bt-timings index=0 >/dev/null || fail "cannot set DV timings on $d"
done
v4l2-ctl -d "$out" --set-fmt-video-out=width=640,height=480,pixelformat=YUYV,field=none >/dev/null \
  || fail "cannot set the output format"
v4l2-ctl -d "$cap" --set-fmt-video=width=640,height=480,pixelformat=YUYV,field=none >/dev/null \
  || fail "cannot set the capture format"
v4l2-ctl -d "$cap" --set-ctrl=loop_video=1 || { v4l2-ctl -d "$cap" -l; fail "no loop_video control"; }
v4l2-ctl -d "$cap" --set-ctrl=osd_text_mode=2 2>/dev/null || true
v4l2-ctl -d "$cap" --get-fmt-video | grep -E "Width/Height|Pixel Format"
v4l2-ctl -d "$cap" --get-ctrl=loop_video
v4l2-ctl -d "$cap" --all > "$HIL_OUT/capture-all.txt" 2>&1
v4l2-ctl -d "$out" --all > "$HIL_OUT/output-all.txt" 2>&1
# In the TCG VM sim_camera renders (at half size, enlarged) a few frames a second at best, and
# the capture repeats the last one at 60 Hz: the servo sees each view many times. A twentieth
# of the error per frame (not half) keeps that from overshooting (and the frozen-stream guard
# stops it after 10 repeats); the seek may take a minute.
printf '[head]\nseek_timeout_s = 100\ngaze_gain = 0.05\n' > "$HIL_OUT/plant.ini"
worst=0
n=0
for target in 350,100 260,210; do
  n=$((n + 1))
  truth=$("$cam" --print-truth --target "$target") || fail "sim_camera --print-truth failed"
  "$cam" --v4l2-out "$out" --lcm "$HIL_LCM" --target "$target" --rate 10 --noise 0.02 --render-scale 2 \
      > "$HIL_OUT/cam$n.out" 2>&1 &
  campid=$!
  sleep 2 # the output streams before the capture looks at it
  # what the capture side sees, for the logs (HIL_OUT/capture<n>.png)
  timeout 60 "$head" --camera "$cap" --fourcc YUYV --size 640x480 --snapshot "$HIL_OUT/capture$n.png" \
      --stats-every 0 2>&1 | grep -v '^devreach-head: done' || true
  timeout 200 "$head" --camera "$cap" --fourcc YUYV --size 640x480 --hfov 60 \
      --plant "$HIL_OUT/plant.ini" --gaze target --lcm "$HIL_LCM" --max-frames 1500 \
      --stats-every 10 > "$HIL_OUT/head$n.out" 2> "$HIL_OUT/head$n.err" &
  headpid=$!
  i=0
  while ! grep -q '^fixation ' "$HIL_OUT/head$n.out" 2>/dev/null && kill -0 $headpid 2>/dev/null \
        && [ $i -lt 1900 ]; do
    sleep 0.1
    i=$((i + 1))
  done
  kill -TERM $headpid 2>/dev/null
  wait $headpid 2>/dev/null
  kill -TERM $campid 2>/dev/null
  wait $campid 2>/dev/null
  cat "$HIL_OUT/cam$n.out" "$HIL_OUT/head$n.err"
  fix=$(grep -m1 '^fixation ' "$HIL_OUT/head$n.out")
  [ -n "$fix" ] || fail "target $target: no fixation from devreach-head"
  echo "vivid: target $target: $fix"
  echo "vivid: target $target: $truth"
  # the error in degrees, per axis
  err=$(echo "$fix $truth" | awk '{
      for (i = 1; i <= NF; i++) {
        if ($i ~ /^pan=/ && !fp) { fp = 1; fpan = substr($i, 5) } else if ($i ~ /^pan=/) tpan = substr($i, 5)
        if ($i ~ /^tilt=/ && !ft) { ft = 1; ftilt = substr($i, 6) } else if ($i ~ /^tilt=/) ttilt = substr($i, 6)
      }
      dp = (fpan - tpan) * 57.29578; dt = (ftilt - ttilt) * 57.29578
      if (dp < 0) dp = -dp; if (dt < 0) dt = -dt
      printf "%.3f %.3f\n", dp, dt }')
  echo "vivid: target $target: error pan $(echo $err | cut -d' ' -f1) deg, tilt $(echo $err | cut -d' ' -f2) deg (tolerance $TOL_DEG)"
  echo "$err" | awk -v t=$TOL_DEG '{ exit !($1 <= t && $2 <= t) }' \
    || fail "target $target: the fixation is more than $TOL_DEG degrees off the truth"
  grep -q "frames=" "$HIL_OUT/head$n.err" || fail "devreach-head printed no counters"
done
echo "vivid: ok ($n targets fixated through vivid's HDMI loop within $TOL_DEG degrees)"
