#!/usr/bin/env bash
# strider slam / eval slam as a user runs them, on a synthetic CARMEN log of a room with
# posts (written here, so the test needs no data set): the last-line formats, a map that
# localization on a prior map finds the robot in from a later start, the relations metric,
# and a malformed line naming its number with exit code 2.
#   slam_cli.sh STRIDER OUT_DIR
set -euo pipefail
strider="$1"; out="$2"
rm -rf "$out"; mkdir -p "$out"
python3 - "$out" <<'PY'
import math, sys
out = sys.argv[1]
segs = [(-6,-4,6,-4),(6,-4,6,4),(6,4,-6,4),(-6,4,-6,-4),(-2,1,-1,1),(-1,1,-1,2),(-1,2,-2,2),
        (-2,2,-2,1),(3,-2,4,-1.5),(2,3,2,4),(-4,-4,-4.5,-2.5),(0,-1,0.4,-1.4)]
def cast(x, y, a):
    dx, dy = math.cos(a), math.sin(a); best = 81.91
    for (x0,y0,x1,y1) in segs:
        ex, ey = x1-x0, y1-y0; den = dx*ey - dy*ex
        if abs(den) < 1e-12: continue
        t = ((x0-x)*ey - (y0-y)*ex)/den; u = ((x0-x)*dy - (y0-y)*dx)/den
        if t > 0 and 0 <= u <= 1: best = min(best, t)
    return best
x, y, th = 0.0, -3.0, 0.0   # a circle of 3 m, 1.5 times; odometry over-turns by 2 %
ox, oy, ot = 0.0, 0.0, 0.0
poses = []
with open(out + "/room.clf", "w") as f:
    f.write("# synthetic\nPARAM robot_front_laser_max 81.9\n")
    for k in range(470):
        t = 1000.0 + 0.2 * k
        r = [cast(x, y, th - math.pi/2 + i*math.pi/360) for i in range(361)]
        f.write("ODOM %.4f %.4f %.5f 0 0 0 %.6f h %.6f\n" % (ox, oy, ot, t, t))
        f.write("FLASER 361 " + " ".join("%.3f" % v for v in r) +
                " %.4f %.4f %.5f %.4f %.4f %.5f %.6f h %.6f\n" % (x, y, th, ox, oy, ot, t, t))
        poses.append((t, x, y, th))
        x += 0.1*math.cos(th + 0.0167); y += 0.1*math.sin(th + 0.0167); th += 0.0333
        ox += 0.1*math.cos(ot + 0.017); oy += 0.1*math.sin(ot + 0.017); ot += 0.034
with open(out + "/room.relations", "w") as f:
    for i in range(0, len(poses) - 5, 3):
        for j in (i + 1, i + 5) + ((i + 100,) if i % 15 == 0 and i + 100 < len(poses) else ()):
            (t1,x1,y1,a1), (t2,x2,y2,a2) = poses[i], poses[j]
            c, s = math.cos(a1), math.sin(a1)
            f.write("%.6f %.6f %.6f %.6f 0 0 0 %.6f\n" % (t1, t2, c*(x2-x1)+s*(y2-y1), -s*(x2-x1)+c*(y2-y1), a2-a1))
PY
"$strider" slam --carmen "$out/room.clf" --out "$out/slam" > "$out/slam.txt"
tail -1 "$out/slam.txt" | grep -Eq '^slam scans=470 ms_per_scan=[0-9.]+ loop_closures=[0-9]+$' ||
  { echo "slam: unexpected last line: $(tail -1 "$out/slam.txt")"; exit 1; }
for f in trajectory.txt map.pgm map.yaml map.png; do [ -s "$out/slam/$f" ] || { echo "missing $f"; exit 1; }; done
[ "$(wc -l < "$out/slam/trajectory.txt")" -eq 470 ] || { echo "trajectory: not one line per scan"; exit 1; }
"$strider" eval slam --relations "$out/room.relations" --trajectory "$out/slam/trajectory.txt" | tee "$out/eval.txt"
python3 - "$out/eval.txt" <<'PY'
import sys
f = dict(kv.split("=") for kv in open(sys.argv[1]).read().split()[1:])
assert f["unmatched"] == "0", f
assert float(f["long_trans_m"]) < 0.05 and float(f["rot_deg"]) < 0.1, f  # odometry: 0.25 m, 0.41 deg
PY
# Localization on that map from the log's 200th scan: found within one search interval
# (global_every, 10 scans: the first scan may see a view the room repeats, which is left
# untaken), and on the same trajectory.
"$strider" slam --carmen "$out/room.clf" --out "$out/loc" --map "$out/slam/map.yaml" --from-scan 200 > "$out/loc.txt"
python3 - "$out/loc.txt" <<'PY' || { echo "localize: $(cat "$out/loc.txt")"; exit 1; }
import sys
f = dict(kv.split("=") for kv in open(sys.argv[1]).readline().split()[1:])
assert int(f["localized"]) >= 260 and int(f["relocalisations"]) >= 1, f
PY
python3 - "$out/slam/trajectory.txt" "$out/loc/trajectory.txt" <<'PY'
import sys, math
a = [list(map(float, l.split())) for l in open(sys.argv[1])][200:]
b = [list(map(float, l.split())) for l in open(sys.argv[2])]
# From the search that found it on (before it, the pose is the odometry's from nowhere).
worst = max(math.hypot(p[1]-q[1], p[2]-q[2]) for p, q in list(zip(a, b))[10:])
assert worst < 0.1, worst
PY
# A malformed line: its number, exit 2.
printf 'FLASER 3 1 2 3 0 0 0 0 0 0 1 h 1\nFLASER 3 1 2\n' > "$out/bad.clf"
set +e
"$strider" slam --carmen "$out/bad.clf" --out "$out/bad" 2> "$out/bad.err"; rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "bad.clf: line 2: FLASER" "$out/bad.err" || { echo "bad log: rc=$rc $(cat "$out/bad.err")"; exit 1; }
echo "slam cli: ok"
