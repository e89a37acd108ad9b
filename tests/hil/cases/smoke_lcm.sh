#!/bin/sh
# smoke_lcm: LCM udpm between two processes on this machine (in the VM: multicast over lo).
set -eu
probe="$HIL_BUILD/tests/hil/hil_lcm"
[ -x "$probe" ] || { echo "smoke_lcm: $probe not built (cmake --build ... --target hil_lcm)"; exit 1; }
"$probe" sub "$HIL_LCM" HIL_PING 3 5000 > "$HIL_OUT/sub.log" &
sub=$!
sleep 0.3
"$probe" pub "$HIL_LCM" HIL_PING 20 50
rc=0
wait $sub || rc=$?
cat "$HIL_OUT/sub.log"
[ $rc -eq 0 ] || { echo "smoke_lcm: the subscriber did not get 3 messages (exit $rc)"; exit 1; }
grep -q ' HIL_PING hil ' "$HIL_OUT/sub.log" || { echo "smoke_lcm: no HIL_PING payload"; exit 1; }
echo "smoke_lcm: ok"
