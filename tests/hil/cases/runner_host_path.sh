#!/bin/sh
# runner_host_path: hil-run's direct path (a host whose kernel has vcan) runs two cases and
# reports their results. In the VM this is the path a host with SocketCAN takes; the interface it
# makes for the run is removed again afterwards.
set -u
. "$HIL_SRC/tests/hil/lib.sh"
ip link del dev vcan0 2>/dev/null || true
# runner_no_path skips (77) where the unprivileged user cannot reach the checkout
if hil_nobody_reaches "$HIL_SRC/tests/hil/hil-run" "$HIL_BUILD"; then
  want_np=0 summary='2 passed, 0 failed, 0 skipped'
else
  want_np=77 summary='1 passed, 0 failed, 1 skipped'
fi
inner="$HIL_OUT/inner"
rc=0
"$HIL_SRC/tests/hil/hil-run" --build-dir "$HIL_BUILD" --out "$inner" --mode host smoke runner_no_path \
  > "$HIL_OUT/inner.log" 2>&1 || rc=$?
cat "$HIL_OUT/inner.log"
fail=0
[ $rc -eq 0 ] || { echo "runner_host_path: hil-run --mode host exited $rc"; fail=1; }
grep -Eq '^=== hil case smoke \(host[;)]' "$HIL_OUT/inner.log" || { echo "runner_host_path: smoke did not run on the host path"; fail=1; }
grep -q "^$summary\$" "$HIL_OUT/inner.log" || { echo "runner_host_path: no '$summary' summary"; fail=1; }
[ "$(cat "$inner/smoke/rc" 2>/dev/null)" = 0 ] || { echo "runner_host_path: smoke left no rc 0"; fail=1; }
[ "$(cat "$inner/runner_no_path/rc" 2>/dev/null)" = $want_np ] \
  || { echo "runner_host_path: runner_no_path left no rc $want_np"; fail=1; }
if ip link show dev vcan0 >/dev/null 2>&1; then
  echo "runner_host_path: hil-run left the vcan0 it created"; fail=1
fi
# A failing case is reported as a failure (exit code of the case), not as a pass.
mkdir -p "$HIL_OUT/fake/tests/hil/cases"
rc=0
"$HIL_SRC/tests/hil/hil-run" --build-dir "$HIL_BUILD" --out "$inner" --mode host nosuchcase \
  > "$HIL_OUT/nosuch.log" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "no case 'nosuchcase'" "$HIL_OUT/nosuch.log" \
  || { echo "runner_host_path: an unknown case gave exit $rc: $(cat "$HIL_OUT/nosuch.log")"; fail=1; }
ip link add dev vcan0 type vcan && ip link set vcan0 up
[ $fail -eq 0 ] && echo "runner_host_path: ok"
exit $fail
