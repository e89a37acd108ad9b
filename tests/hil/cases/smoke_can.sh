#!/bin/sh
# smoke_can: the bus itself. A frame sent with cansend on $HIL_CAN is seen by candump -L.
set -eu
log="$HIL_OUT/candump.log"
rm -f "$log"
candump -L "$HIL_CAN" > "$log" &
dump=$!
sleep 0.3
cansend "$HIL_CAN" 123#DEADBEEF
sleep 0.3
kill $dump 2>/dev/null || true
wait $dump 2>/dev/null || true
cat "$log"
grep -q " $HIL_CAN 123#DEADBEEF\$" "$log" || { echo "smoke_can: 123#DEADBEEF not seen by candump -L on $HIL_CAN"; exit 1; }
echo "smoke_can: ok"
