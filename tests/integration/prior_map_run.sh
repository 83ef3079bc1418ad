#!/usr/bin/env bash
# Localization on a prior map, as a user runs it: the default mission with --map on the
# shipped office map (made by a run with seed 1) and another seed. The robot must localize on
# the map from the start, track every scan and reach the goal; the simulator's truth only
# scores it.
set -euo pipefail
strider="$1"; src="$2"; out="$3"
rm -rf "$out"; mkdir -p "$out"
"$strider" run --config "$src/config/missions/office.yaml" --out "$out/run" --seed 4 \
  --map "$src/config/maps/office.yaml" --quiet > "$out/run.log"
python3 - "$out/run/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
loc = r["localization"]
assert loc["source"] == "slam" and loc["prior_map"].endswith("config/maps/office.yaml"), loc
assert loc["localized"] is True and loc["match_rate"] > 0.95, loc
assert loc["global_searches"] == 0, loc  # tracked from the start, never lost
assert loc["queue_full"] == 0, loc
assert loc["error"]["ate_rmse_m"] <= 0.06, loc["error"]
assert r["mission"]["completed"] is True and r["mission"]["collisions"] == 0, r["mission"]
assert all(g["outcome"] == "reached" for g in r["navigation"]["goals"]), r["navigation"]["goals"]
print("prior map ok: ATE %.3f m, match rate %.3f" % (loc["error"]["ate_rmse_m"], loc["match_rate"]))
PY
