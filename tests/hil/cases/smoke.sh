#!/bin/sh
# smoke: the bus and LCM themselves. A frame sent with cansend on $HIL_CAN is seen by candump -L,
# and LCM udpm carries messages between two processes (in the VM: multicast over lo).
set -u
fail=0
log="$HIL_OUT/candump.log"
candump -L "$HIL_CAN" > "$log" &
dump=$!
# candump may take a while to open its socket on a slow VM: send until it has seen the frame
# (at most 40 tries, 0.5 s apart).
i=0
while [ $i -lt 40 ]; do
  sleep 0.5
  cansend "$HIL_CAN" 123#DEADBEEF
  sleep 0.2
  grep -q " $HIL_CAN 123#DEADBEEF\$" "$log" 2>/dev/null && break
  i=$((i + 1))
done
kill $dump 2>/dev/null
wait $dump 2>/dev/null
cat "$log"
if grep -q " $HIL_CAN 123#DEADBEEF\$" "$log"; then echo "ok: candump -L saw 123#DEADBEEF"
else echo "FAIL: 123#DEADBEEF not seen by candump -L on $HIL_CAN"; fail=1; fi

probe="$HIL_BUILD/tests/hil/hil_lcm"
if [ ! -x "$probe" ]; then
  echo "FAIL: $probe not built (cmake --build ... --target hil_lcm)"
  exit 1
fi
"$probe" sub "$HIL_LCM" HIL_PING 3 5000 > "$HIL_OUT/sub.log" &
sub=$!
sleep 0.3
"$probe" pub "$HIL_LCM" HIL_PING 20 50
rc=0
wait $sub || rc=$?
cat "$HIL_OUT/sub.log"
if [ $rc -eq 0 ] && grep -q ' HIL_PING hil ' "$HIL_OUT/sub.log"; then
  echo "ok: 3 LCM messages from another process on $HIL_LCM"
else
  echo "FAIL: the LCM subscriber did not get 3 messages (exit $rc)"; fail=1
fi
[ $fail -eq 0 ] && echo "smoke: ok"
exit $fail
