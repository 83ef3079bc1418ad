#!/usr/bin/env bash
# A kidnapped robot on a prior map, as a user runs it: the shipped office_kidnap mission
# carries the simulated body 8 m on at 20 s, into the north leg, facing north; the wheels and
# the gyro see nothing. The robot must find itself again from its scans alone (the check's
# whole-map search), within two seconds, and still reach its goal without touching anything;
# the simulator's truth only scores it (the search slices' time is a benchmark's figure,
# strider_bench_slam, not this test's: it runs under the sanitizers too). Then office_lookalike: kidnapped into a place one scan
# cannot tell from two others, the robot must stay lost and stopped until the operator's pose
# (the schedule's set_pose, as `strider ctl pose` gives it) settles it, then reach its goal.
set -euo pipefail
strider="$1"; src="$2"; out="$3"
rm -rf "$out"; mkdir -p "$out"
"$strider" run --config "$src/config/missions/office_kidnap.yaml" --out "$out/run" --quiet \
  > "$out/run.log"
python3 - "$out/run/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
f = r["faults"][0]
assert f["kind"] == "kidnap" and f["injected"] is True, f
assert f["detected"] is True and f["relocalised"] is True, f
assert f["relocalised_s"] - f["at_s"] <= 2.0, f
assert f["relocalised_m"] > 5.0, f  # it moved to where the robot is, not a step nearby
loc = r["localization"]
assert loc["localized"] is True and loc["check_corrections"] >= 1, loc
assert loc["queue_full"] == 0, loc
# The whole run's error holds the seconds before the search ended (metres off): bounded, and
# the run's end where the robot really is.
assert loc["error"]["ate_mean_m"] <= 0.3, loc["error"]
assert r["mission"]["completed"] is True and r["mission"]["collisions"] == 0, r["mission"]
assert all(g["outcome"] == "reached" for g in r["navigation"]["goals"]), r["navigation"]["goals"]
assert r["navigation"]["backpressure"]["pose_checks"] >= 1, r["navigation"]["backpressure"]
print("kidnap ok: relocalised %.1f s after, by %s, %.1f m; ATE mean %.3f m" %
      (f["relocalised_s"] - f["at_s"], f["relocalised_by"], f["relocalised_m"],
       loc["error"]["ate_mean_m"]))
PY
"$strider" run --config "$src/config/missions/office_lookalike.yaml" --out "$out/lookalike" \
  --quiet > "$out/lookalike.log"
python3 - "$out/lookalike/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
kidnap, hint = r["faults"]
assert kidnap["kind"] == "kidnap" and kidnap["detected"] is True, kidnap
assert kidnap["stop_cause"] == "localization" and kidnap["soft_stop_s"] < hint["at_s"], kidnap
assert kidnap["relocalised_by"] == "operator", kidnap  # never a guess between look-alikes
assert hint["kind"] == "set_pose" and hint["detected"] is True, hint
assert hint["detected_s"] - hint["at_s"] <= 1.0, hint
loc = r["localization"]
assert loc["ambiguous_searches"] >= 1 and loc["operator_poses"] == 1, loc
assert loc["localized"] is True, loc
assert r["mission"]["completed"] is True and r["mission"]["collisions"] == 0, r["mission"]
assert all(g["outcome"] == "reached" for g in r["navigation"]["goals"]), r["navigation"]["goals"]
print("look-alike ok: stopped at %.1f s, the operator's pose taken %.1f s after it was set" %
      (kidnap["soft_stop_s"], hint["detected_s"] - hint["at_s"]))
PY
