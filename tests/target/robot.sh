#!/bin/sh
# The robot scenario, inside a machine with a real kernel (the arm64 / amd64 QEMU guests, or
# user-mode Linux on the host): `strider run` with a linux robot file and no world, the whole
# task table on real kernel interfaces:
#   drives  strider sim-drives (four CiA 402 controllers, a separate process) on vcan0
#   sensors strider sim-sensor: a Hokuyo (SCIP 2.0) and a flight controller (MAVLink) on ptys
#   e-stop  the PL061 line QEMU's power button drives (ESTOP=gpio), else `strider ctl stop`
# candump records the wire in four parts: before the enable, while driving, around the stop,
# and around SIGTERM; `strider ctl` asks for status, enable, a goal and (without GPIO) a stop.
# Everything lands in $OUT; tests/target/analyse.py checks it (check_robot).
#
#   BIN=strider-robot CANDUMP=candump OUT=/tmp/robot ESTOP=gpio|ctl PARAMS=default.yaml \
#     HERE=tests/target sh robot.sh
set -u
say() { echo "target-robot: $*"; }
mkdir -p "$OUT"
sock="$OUT/control.sock"
ctl() { "$BIN" ctl "$sock" "$@"; }
wait_for() {  # wait_for FILE TEXT SECONDS
  n=0
  while ! grep -q "$2" "$1" 2>/dev/null; do
    n=$((n + 1))
    [ "$n" -gt $(($3 * 10)) ] && return 1
    sleep 0.1
  done
  return 0
}

"$BIN" sim-sensor scip --rt-priority 90 > "$OUT/scip.log" 2>&1 &
scip=$!
"$BIN" sim-sensor mavlink --rt-priority 90 > "$OUT/mavlink.log" 2>&1 &
mav=$!
wait_for "$OUT/scip.log" "pty=" 10 || say "sim-sensor scip printed no pty"
wait_for "$OUT/mavlink.log" "pty=" 10 || say "sim-sensor mavlink printed no pty"
scip_tty="$(sed -n 's/.*pty=\([^ ]*\).*/\1/p' "$OUT/scip.log" | head -1)"
imu_tty="$(sed -n 's/.*pty=\([^ ]*\).*/\1/p' "$OUT/mavlink.log" | head -1)"
estop_backend=gpiod
[ "$ESTOP" = gpio ] || estop_backend=sim
sed -e "s#@SCIP_TTY@#$scip_tty#" -e "s#@IMU_TTY@#$imu_tty#" -e "s#@SOCKET@#$sock#" \
  -e "s#@ESTOP_BACKEND@#$estop_backend#" "$HERE/robot_linux.yaml" > "$OUT/robot.yaml"
sed -e "s#@PARAMS@#$PARAMS#" "$HERE/mission_robot.yaml" > "$OUT/mission.yaml"
say "scip $scip_tty imu $imu_tty estop $estop_backend"

"$CANDUMP" -L vcan0 > "$OUT/wire-before.log" 2>/dev/null &
dump=$!
"$BIN" sim-drives --robot "$OUT/robot.yaml" --rt-priority 95 > "$OUT/sim-drives.log" 2>&1 &
drives=$!
"$BIN" run --config "$OUT/mission.yaml" --out "$OUT/run" > "$OUT/run.log" 2>&1 &
run=$!
wait_for "$OUT/run.log" "every device up" 60 || say "the robot did not come up"
sleep 2
ctl status > "$OUT/status-before.txt" 2>&1

# Enable and a goal: the drives are driven.
"$CANDUMP" -L vcan0 > "$OUT/wire-drive.log" 2>/dev/null &
dump2=$!
sleep 0.3
kill $dump
ctl enable > "$OUT/enable.txt" 2>&1
sleep 1
ctl goal 3.0 0.0 0.0 > "$OUT/goal.txt" 2>&1
ctl goal bogus > "$OUT/goal-bad.txt" 2>&1
sleep 4
ctl status > "$OUT/status-moving.txt" 2>&1

# A stop while driving: the e-stop pressed (the host presses QEMU's power button when it reads
# the marker), or the operator's stop.
"$CANDUMP" -L vcan0 > "$OUT/wire-stop.log" 2>/dev/null &
dump3=$!
sleep 0.3
kill $dump2
if [ "$ESTOP" = gpio ]; then
  echo "===ROBOT-ESTOP==="
  sleep 3
else
  ctl stop > "$OUT/stop.txt" 2>&1
  sleep 2
fi
ctl status > "$OUT/status-stopped.txt" 2>&1
ctl enable > "$OUT/reenable.txt" 2>&1
sleep 3

# SIGTERM while driving: decelerate, disable every drive, report, exit 0.
"$CANDUMP" -L vcan0 > "$OUT/wire-term.log" 2>/dev/null &
dump4=$!
sleep 0.3
kill $dump3
kill -TERM $run
wait $run
echo "exit $?" >> "$OUT/run.log"
sleep 0.5
kill $dump4 $drives $scip $mav 2>/dev/null
wait $drives $scip $mav 2>/dev/null
say "done"
