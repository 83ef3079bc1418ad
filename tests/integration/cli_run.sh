#!/usr/bin/env bash
# Runs the strider binary as a user would: the default mission must exit 0 and write a valid
# report.json and map.png, eval must score it, --world must swap the world; a broken
# configuration must exit 2 with one line naming the file and key.
set -euo pipefail
strider="$1"; src="$2"; out="$3"
rm -rf "$out"; mkdir -p "$out"

"$strider" version | grep -q '^strider '
"$strider" run --config "$src/config/missions/office.yaml" --out "$out/run" --duration 3 --seed 7 \
  > "$out/run.log"
grep -q "report: $out/run/report.json" "$out/run.log"
grep -q "map: $out/run/map.png" "$out/run.log"
head -c 8 "$out/run/map.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" || { echo "map.png is not a PNG"; exit 1; }
# The occupancy map in the map_server format.
head -c 2 "$out/run/occupancy.pgm" | grep -q P5 || { echo "occupancy.pgm is not a PGM"; exit 1; }
grep -q '^image: occupancy.pgm$' "$out/run/occupancy.yaml"
grep -q '^resolution: 0.05$' "$out/run/occupancy.yaml"
[ -s "$out/run/occupancy.png" ]
python3 - "$out/run/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
tasks = r["scheduler"]["tasks"]
assert len(tasks) >= 6, tasks
for t in tasks:
    for k in ("name", "group", "rate_hz", "runs", "avg_us", "max_us", "overruns", "slips"):
        assert k in t, (k, t)
    assert t["runs"] > 0, t
assert r["memory"]["total_bytes"] > 0
m = r["mission"]
assert m["completed"] is False, m  # 3 s is not the way to the goal
assert m["distance_m"] > 0.1, m
n = r["navigation"]
assert n["mode"] == "goals" and n["goals"][0]["outcome"] == "active", n
assert n["map"]["file"] == "occupancy.yaml" and n["map"]["sweeps"] > 0, n["map"]
assert r["world"]["name"] == "office-l"
assert len(r["trajectory"]) >= 2 and all(len(p) == 3 for p in r["trajectory"])
assert r["detections"] == {"doors": [], "stairs": []}, r["detections"]
print("report ok:", len(tasks), "tasks,", r["memory"]["total_bytes"], "bytes")
PY

# The progress line counts the way to the goal in progress, not only the goals reached.
"$strider" run --config "$src/config/missions/office.yaml" --out "$out/progress" --duration 10.5 \
  --seed 7 > "$out/progress.log"
grep -q 'strider: 10.0 / 10.5 s, .* m driven, progress [1-9][0-9]*%' "$out/progress.log" ||
  { echo "no progress towards the goal after 10 s:"; grep progress "$out/progress.log"; exit 1; }

# --map: the run's own map as the static layer's prior of another run.
"$strider" run --config "$src/config/missions/office.yaml" --out "$out/prior" --duration 1 \
  --map "$out/run/occupancy.yaml" --quiet > /dev/null
python3 - "$out/prior/report.json" "$out/run/occupancy.yaml" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))["navigation"]["map"]
assert m["prior"] == sys.argv[2] and m["prior_cells"] > 1000, m
PY

# map: an occupancy map from a keyframe file (two keyframes facing a wall, a loop closure).
cat > "$out/keyframes.txt" <<'KF'
# strider keyframes
keyframe 1 0 0 0.5 1 0 0 0
point 3 -0.5 0.5
point 3 0 0.5
point 3 0.5 0.5
keyframe 2 0 2 0.5 1 0 0 0
point 3 0 0.5
correction 2 0 1 0.5 1 0 0 0
KF
"$strider" map --keyframes "$out/keyframes.txt" --out "$out/kfmap" --without visit_threshold \
  > "$out/kfmap.txt"
grep -Eq '^map keyframes=2 points=4 rebuilds=1 width=[0-9]+ height=[0-9]+ free=[0-9]+ occupied=[1-9][0-9]* unknown=[0-9]+$' "$out/kfmap.txt" \
  || { cat "$out/kfmap.txt"; exit 1; }
grep -q '^image: occupancy.pgm$' "$out/kfmap/occupancy.yaml"
printf 'keyframe 1 0 0 0.5 1 0 0 0\npoint 3 0\n' > "$out/bad_kf.txt"
set +e
"$strider" map --keyframes "$out/bad_kf.txt" --out "$out/kfbad" 2> "$out/kfbad.err"
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "map of a bad keyframe file: expected exit code 2, got $rc"; exit 1; }
grep -q "bad_kf.txt:2: expected point X Y Z" "$out/kfbad.err"
echo "map ok"

# eval: one line per class in the documented format.
"$strider" eval --world "$src/config/worlds/office.yaml" --report "$out/run/report.json" > "$out/eval.txt"
[ "$(wc -l < "$out/eval.txt")" -eq 2 ] || { cat "$out/eval.txt"; exit 1; }
grep -Eq '^doors precision=[0-9.]+ recall=[0-9.]+ tp=[0-9]+ fp=[0-9]+ fn=[0-9]+$' "$out/eval.txt"
grep -Eq '^stairs precision=[0-9.]+ recall=[0-9.]+ tp=[0-9]+ fp=[0-9]+ fn=[0-9]+$' "$out/eval.txt"
set +e
"$strider" eval --world "$src/config/worlds/office.yaml" --report "$out/run.log" 2> /dev/null
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "eval of a non-report: expected exit code 2, got $rc"; exit 1; }

# --world: any world file runs with a shipped mission.
"$strider" run --config "$src/config/missions/office.yaml" --world "$src/config/worlds/hall.yaml" \
  --out "$out/hall" --duration 2 --quiet > /dev/null
python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['world']['name'] == 'open-hall'" \
  "$out/hall/report.json"
echo "eval and --world ok"

# Bad configuration: exit code 2, exactly one line on stderr naming file and key.
cp -r "$src/config" "$out/config"
sed -i 's/^  alpha: 0.75 .*/  alpha: 7/' "$out/config/default.yaml"
set +e
"$strider" run --config "$out/config/missions/office.yaml" --out "$out/bad" 2> "$out/bad.err" > /dev/null
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "expected exit code 2, got $rc"; cat "$out/bad.err"; exit 1; }
[ "$(wc -l < "$out/bad.err")" -eq 1 ] || { echo "expected one line:"; cat "$out/bad.err"; exit 1; }
grep -q "default.yaml: perception.alpha: expected a number in \[0.5, 0.99\], got 7" "$out/bad.err"
echo "cli ok"

# Signals: SIGUSR1 prints the statistics table on stderr, SIGINT stops the run early and the
# report is still written, marked not completed. Real-time mode, so the run lasts long enough.
"$strider" run --config "$src/config/missions/office.yaml" --out "$out/sig" --duration 30 \
  --realtime --quiet > "$out/sig.log" 2> "$out/sig.err" &
pid=$!
sleep 2
kill -USR1 "$pid"
sleep 1
kill -INT "$pid"
wait "$pid"
grep -q "^task .*overruns" "$out/sig.err" || { echo "no statistics on SIGUSR1"; cat "$out/sig.err"; exit 1; }
grep -q "^scan_ingest " "$out/sig.err"
python3 - "$out/sig/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["mission"]["completed"] is False, r["mission"]
assert r["scheduler"]["mode"] == "realtime"
# Stopped early: well short of the 30 s asked for. (How much ran before the signal depends on the
# start-up time under load, e.g. 1.9 s under ASan on 2 busy cores: not asserted.)
assert 0.0 < r["mission"]["duration_s"] < 20.0, r["mission"]
PY
echo "signals ok"

# The wire-level mission: the Linux drivers against simulated devices; its lidar capture is
# decoded back to points with `strider lidar decode`, as a user checks a sensor.
"$strider" run --config "$src/config/missions/office-wire.yaml" --out "$out/wire" --duration 3 \
  --quiet > /dev/null
[ -s "$out/wire/lidar.pcap" ] || { echo "no lidar.pcap from the wire mission"; exit 1; }
"$strider" lidar decode --model c16 --pcap "$out/wire/lidar.pcap" --source 127.0.0.1 \
  > "$out/wire/points.csv" 2> "$out/wire/decode.err"
head -1 "$out/wire/points.csv" | grep -qx "packet,azimuth_deg,elevation_deg,distance_m,intensity,time_s"
grep -q "^lidar decode packets=[1-9][0-9]* points=[1-9]" "$out/wire/decode.err" || {
  echo "decode summary:"; cat "$out/wire/decode.err"; exit 1; }
python3 - "$out/wire/report.json" "$out/wire/points.csv" <<'PY'
import csv, json, sys
r = json.load(open(sys.argv[1]))
w = r["sensors"]["wire"]
assert w["coronal_lidar"]["state"] == "streaming", w["coronal_lidar"]
assert w["spinning_lidar"]["malformed"] == 0 and w["spinning_lidar"]["packets"] > 1000, w
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) > 100000, len(rows)
# Elevations are the C16's 16 angles; times increase packet by packet.
assert {float(x["elevation_deg"]) for x in rows} <= {float(e) for e in range(-15, 16, 2)}
times = [float(x["time_s"]) for x in rows if x["packet"] in ("0", "100")]
assert max(times) > 0.1, max(times)
PY
echo "wire mission and lidar decode ok"

# Bench tools: each simulated sensor on a real link (a pty, loopback UDP), read back by
# sensor-check with the Linux drivers, as a user brings a sensor up.
"$strider" sim-sensor scip --seconds 8 > "$out/sim-scip.out" 2>&1 &
sim=$!
for _ in $(seq 50); do grep -q "pty=" "$out/sim-scip.out" && break; sleep 0.1; done
pty="$(sed -n 's/^sim-sensor scip pty=//p' "$out/sim-scip.out")"
"$strider" sensor-check scip --device "$pty" --seconds 2 > "$out/check-scip.out"
grep -q '^scip state=streaming vendor="Hokuyo' "$out/check-scip.out"
grep -q "^scip .*ares=1440 amin=0 amax=1080 afrt=540 scan_rpm=2400" "$out/check-scip.out"
grep -Eq "^scip scans=[1-9][0-9]+ rate_hz=(39|40|41)\." "$out/check-scip.out" || { cat "$out/check-scip.out"; exit 1; }
# The same sensor named in a robot file (the shipped real robot's, its tty moved to the pty).
sed "s|device: /dev/serial/by-id/usb-Hokuyo_Data_Flex_for_USB_URG-Series_USB_Driver-if00|device: $pty|" \
  "$src/config/robot/p3at_linux.yaml" > "$out/robot_linux.yaml"
"$strider" sensor-check robot --robot "$out/robot_linux.yaml" --sensor coronal_lidar --seconds 2 \
  > "$out/check-robot.out"
grep -Eq "^scip scans=[1-9][0-9]+ rate_hz=(39|40|41)\." "$out/check-robot.out" || { cat "$out/check-robot.out"; exit 1; }
kill "$sim"; wait "$sim" || true
"$strider" sim-sensor mavlink --seconds 8 > "$out/sim-mav.out" 2>&1 &
sim=$!
for _ in $(seq 50); do grep -q "pty=" "$out/sim-mav.out" && break; sleep 0.1; done
pty="$(sed -n 's/^sim-sensor mavlink pty=//p' "$out/sim-mav.out")"
"$strider" sensor-check mavlink --device "$pty" --seconds 2 > "$out/check-mav.out"
grep -q "^mavlink system=1 imu_message=105 .*interval_acks=2" "$out/check-mav.out" || { cat "$out/check-mav.out"; exit 1; }
grep -Eq "^mavlink samples=[1-9][0-9]+ .*mean_accel_norm=9\.8" "$out/check-mav.out"
kill "$sim"; wait "$sim" || true
"$strider" sensor-check lidar --model c16 --port 23681 --source 127.0.0.1 --seconds 2 > "$out/check-lidar.out" &
chk=$!
sleep 0.3
"$strider" sim-sensor lidar --to 127.0.0.1:23681 --seconds 2.5 > /dev/null
wait "$chk"
grep -Eq "^lidar packets=[1-9][0-9]+ .*sweeps=[1-9]" "$out/check-lidar.out" || { cat "$out/check-lidar.out"; exit 1; }
grep -q "rejected_length=0 .*kernel_drops=0 late_points=0" "$out/check-lidar.out"
# Nothing there: exit 1 and the reason.
set +e
"$strider" sensor-check scip --device "$out/no-such-tty" --seconds 0.5 > /dev/null 2> "$out/check-none.err"
rc=$?
set -e
[ "$rc" -eq 1 ] || { echo "sensor-check on a missing device: exit $rc"; exit 1; }
grep -q "no-such-tty: No such file or directory" "$out/check-none.err"
echo "sensor-check and sim-sensor ok"
