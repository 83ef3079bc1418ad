#!/usr/bin/env bash
# The shipped RGB-D stair test set (seed 2, 400 frames from the worlds no model was trained
# on, and nothing was tuned on: the margin comes from the validation set) scored with the
# shipped geometric model; fails when a viewpoint falls below the targets (sensitivity 0.98,
# specificity 0.93; docs/perception.md, "RGB-D stairs").
#   stairs_eval.sh STRIDER SOURCE_DIR WORK_DIR
set -euo pipefail
strider=$1 src=$2 work=$3
rm -rf "$work"
"$strider" dataset stairs --out "$work" --frames 400 --seed 2 \
  --robot "$src/config/robot/p3at_sim.yaml" \
  --world "$src/config/worlds/skew.yaml" --world "$src/config/worlds/junction.yaml" \
  --world "$src/config/worlds/hall.yaml" --world "$src/config/worlds/atrium.yaml" >/dev/null
out=$("$strider" eval stairs --data "$work" --model "$src/config/models/stairs_geometric.yml")
echo "$out"
# view  min-sensitivity  min-specificity
check() {
  echo "$out" | awk -v view="$1" -v sens="$2" -v spec="$3" '
    $2 == "view=" view {
      split($3, a, "="); split($4, b, "=");
      found = 1
      if (a[2] + 0 < sens || b[2] + 0 < spec) {
        printf "stairs_eval: %s view: sensitivity %s (floor %s), specificity %s (floor %s)\n",
               view, a[2], sens, b[2], spec; exit 1
      }
    }
    END { if (!found) { print "stairs_eval: no " view " line"; exit 1 } }'
}
check human 0.98 0.93
check robot 0.98 0.93
rm -rf "$work"
