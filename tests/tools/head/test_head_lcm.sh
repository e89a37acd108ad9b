#!/bin/sh
# test_head_lcm.sh: devreach-head and sim_camera as two processes over LCM (label lcm): the
# simulator's rendered MJPEG frames on DEVREACH_IMAGE, the node's head pose back on
# DEVREACH_HEAD_STATE, one TARGET gaze; the node must publish a TARGET fixation.
#   test_head_lcm.sh DEVREACH_HEAD SIM_CAMERA
set -eu
head_bin=$1
cam_bin=$2
dir=$(mktemp -d /tmp/dr_head_lcm.XXXXXX)
trap 'kill "$cam" 2>/dev/null || true; rm -rf "$dir"' EXIT
port=$((20000 + $$ % 20000))
lcm="udpm://239.255.76.67:$port?ttl=0&recv_buf_size=4194304"
# a slow machine delivers few frames per second: no seek timeout decides the verdict
printf '[head]\nseek_timeout_s = 100\n' > "$dir/plant.ini"
"$cam_bin" --lcm "$lcm" --format mjpeg --size 320x240 --rate 20 --target 260,210 --frames 2000 &
cam=$!
"$head_bin" --lcm-image --lcm "$lcm" --plant "$dir/plant.ini" --gaze target --max-frames 400 \
    --stats-every 0 > "$dir/out.txt" 2> "$dir/err.txt" &
node=$!
# stop at the first fixation (or when the node gives up after --max-frames)
i=0
while kill -0 "$node" 2>/dev/null && ! grep -q '^fixation seq=1 kind=target' "$dir/out.txt"; do
    sleep 0.2
    i=$((i + 1))
    [ "$i" -lt 1500 ] || break
done
kill "$node" 2>/dev/null || true
wait "$node" 2>/dev/null || true
cat "$dir/out.txt"
grep -v '^$' "$dir/err.txt" | grep -v 'LCM\|kernel\|buffer\|multicast\|insufficient\|http' || true
grep -q '^fixation seq=1 kind=target' "$dir/out.txt"
