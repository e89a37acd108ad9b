#!/bin/sh
# runner_no_path: where neither path works (here: an unprivileged user, who can neither make a
# vcan interface nor write the kernel cache), hil-run skips a case (77) and says why, but under
# CI=true it fails (1) instead of skipping.
set -u
[ "$(id -u)" -eq 0 ] || { echo "runner_no_path: needs root (to run hil-run as another user): skipped"; exit 77; }
nobody=65534
. "$HIL_SRC/tests/hil/lib.sh"
hil_nobody_reaches "$HIL_SRC/tests/hil/hil-run" "$HIL_BUILD" || {
  echo "runner_no_path: the checkout or the build is not readable by an unprivileged user" \
    "(a private directory above it): skipped"; exit 77; }
work=$(mktemp -d /tmp/nopath.XXXXXX)
chmod 777 "$work"
run() { # CI value -> exit code of hil-run as nobody
  setpriv --reuid=$nobody --regid=$nobody --clear-groups env CI="$1" \
    "$HIL_SRC/tests/hil/hil-run" --build-dir "$HIL_BUILD" --out "$work/out" \
    --cache /nonexistent/hil-cache smoke > "$work/ci-$1.log" 2>&1
}
fail=0
rc=0; run false || rc=$?
cat "$work/ci-false.log"
[ $rc -eq 77 ] || { echo "runner_no_path: without CI, exit $rc (want 77, skip)"; fail=1; }
grep -q 'SKIP: this host cannot create vcan interfaces and the VM cannot run' "$work/ci-false.log" \
  || { echo "runner_no_path: no clear SKIP message"; fail=1; }
rc=0; run true || rc=$?
cat "$work/ci-true.log"
[ $rc -eq 1 ] || { echo "runner_no_path: with CI=true, exit $rc (want 1, fail)"; fail=1; }
grep -q 'FAIL: this host cannot create vcan interfaces' "$work/ci-true.log" \
  || { echo "runner_no_path: no clear FAIL message under CI=true"; fail=1; }
rm -rf "$work"
[ $fail -eq 0 ] && echo "runner_no_path: ok"
exit $fail
