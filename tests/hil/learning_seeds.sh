#!/bin/sh
# tests/hil/learning_seeds.sh: the learning case (tests/hil/cases/learning.sh) on many seeds, for
# its statistics (issue 14: "show it by running the case on seeds"). The case is in strict
# lockstep, so its errors do not depend on the machine's speed and two pairs can run at once:
# each worker is a pair of processes on its own vCPU, vcan interface and LCM port. Run it in the
# VM through hil-run (it needs the case's environment):
#   tests/hil/hil-run --build-dir build/host --cache build/hil-cache --timeout 3000 \
#     --exec -- sh tests/hil/learning_seeds.sh 1 2 3 4 5 6 7 8 9 10 1
# Arguments: the seeds, in order (a seed given twice runs twice: the determinism check).
# Environment: LS_WORKERS (1 or 2, default 2), and the case's (HIL_TRAIN_TRIALS, ...).
# Prints one line per run (seed, worker, errors, fall, time, verdict) as it ends; each run's
# output in $HIL_OUT/run-K-seed-S/output.log. A file $HIL_OUT/stop makes each worker stop after
# its current run.
set -u
workers=${LS_WORKERS:-2}
base=$HIL_OUT
k=0
for s in "$@"; do
  k=$((k + 1))
  w=$(( (k - 1) % workers ))
  echo "$k $s $w" >> "$base/queue.$w"
done
run_worker() {
  w=$1
  can=vcan$w
  if [ "$w" -gt 0 ]; then
    ip link add dev "$can" type vcan 2>/dev/null || chroot /host ip link add dev "$can" type vcan 2>/dev/null
    ip link set "$can" up 2>/dev/null || chroot /host ip link set "$can" up
  fi
  lcm="udpm://239.255.76.67:$((7667 + 10 * w))?ttl=0"
  while read -r k s _; do
    [ -f "$base/stop" ] && break
    d="$base/run-$k-seed-$s"
    rm -rf "$d"
    mkdir -p "$d"
    t0=$(date +%s)
    HIL_OUT=$d HIL_SEED=$s HIL_CAN=$can HIL_LCM=$lcm HIL_LS_CPU=$w \
      sh "$HIL_SRC/tests/hil/cases/learning.sh" > "$d/output.log" 2>&1
    rc=$?
    e=$(sed -n 's/^evaluation error: reflex-only \([0-9.]*\) mm.* after [0-9]* trials \([0-9.]*\) mm.*/\1 \2/p' "$d/output.log")
    set -- $e
    fall=$( [ $# -eq 2 ] && awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", 100 * (1 - b / a) }' || echo "?")
    each=$(paste -d, "$d/eval0.csv" "$d/eval1.csv" 2>/dev/null | awk -F, 'NR > 1 { printf "%s%s/%s", sep, $8, $19; sep = " " }')
    echo "run $k seed $s worker $w: rc $rc, error ${1:-?} -> ${2:-?} mm, fall $fall %, $(( $(date +%s) - t0 )) s; per reach (reflex-only/trained mm): $each"
  done < "$base/queue.$w"
}
i=0
while [ $i -lt "$workers" ]; do
  [ -f "$base/queue.$i" ] && run_worker $i &
  i=$((i + 1))
done
wait
rm -f "$base"/queue.*
