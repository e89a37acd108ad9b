#!/bin/sh
# bad_iface: an interface that does not exist, or is down, gives a clear error: devreach-fw and
# devreach-sim exit non-zero within seconds, naming the interface and what is wrong with it
# (and neither crashes).
. "$HIL_SRC/tests/hil/lib.sh"
hil_need "$HIL_FW" "$HIL_SIM"

down=vcandown0
ip link del dev "$down" 2>/dev/null
ip link add dev "$down" type vcan || { echo "FAIL: cannot create $down"; exit 1; }   # left down
missing=nosuchcan7

check() { # <who> <iface> <regex of the reason> <cmd...>
  who=$1; ifc=$2; why=$3
  shift 3
  log="$HIL_OUT/$who-$ifc.log"
  hil_bg "$log" "$@"
  hil_wait_exit "$HIL_LAST_PID" 10
  hil_tail "$log" 5
  if [ "$HIL_RC" -eq 124 ]; then
    hil_fail "$who --can $ifc still ran after 10 s (it should refuse the interface)"
  elif [ "$HIL_RC" -eq 0 ]; then
    hil_fail "$who --can $ifc exited 0"
  elif [ "$HIL_RC" -ge 128 ]; then
    hil_fail "$who --can $ifc died of signal $((HIL_RC - 128))"
  elif ! grep -q "$ifc" "$log"; then
    hil_fail "$who --can $ifc: the error does not name the interface"
  elif ! grep -Eiq "$why" "$log"; then
    hil_fail "$who --can $ifc: the error does not say why (want /$why/)"
  else
    hil_ok "$who --can $ifc: exit $HIL_RC, '$(grep -m1 "$ifc" "$log")'"
  fi
}

lcm="$HIL_LCM"
check fw "$missing" 'no such|not exist|does not exist|not found|unknown' \
  "$HIL_FW" --can "$missing" --lcm "$lcm" --map "$HIL_OUT/map.bin" --mode train
check fw "$down" 'down|not up' \
  "$HIL_FW" --can "$down" --lcm "$lcm" --map "$HIL_OUT/map.bin" --mode train
check sim "$missing" 'no such|not exist|does not exist|not found|unknown' \
  "$HIL_SIM" --can "$missing" --lcm "$lcm" --scenario train --realtime
check sim "$down" 'down|not up' \
  "$HIL_SIM" --can "$down" --lcm "$lcm" --scenario train --realtime
ip link del dev "$down" 2>/dev/null
hil_end bad_iface
