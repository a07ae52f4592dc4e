#!/usr/bin/env bash
# The main job on the embedded default: builds hoi, makes the demo room's two template chairs
# (the remote person's chair and a lower, wider, more reclined local chair), builds their
# spatial map into the local store (./store), and maps a scripted sit-down path of the pelvis
# through it. Installs missing Debian packages first.
#
# Then it retargets the scripted sit-down motion onto the local chair with hoi-retarget. Until
# hoi-serverd lands (issue 4), this is the offline and online stages without the network; the
# daemon will take over this script's last step.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target hoi-preprocess hoi-retarget
bin=build/release/preprocess/hoi-preprocess
store="${HOI_STORE:-store}"
mkdir -p "$store"
"$bin" template chair --out "$store/remote_chair.obj"
"$bin" template chair --out "$store/local_chair.obj" --seat-height 0.38 --seat-width 0.56 \
  --back-angle 0.3
"$bin" build-map --source "$store/remote_chair.obj" --target "$store/local_chair.obj" --floor \
  --out "$store/demo.hoimap" --report "$store/demo_report.json"
# The pelvis walks in front of the chair and sits down on it: 0.9 m high at 0.6 m in front,
# down to the remote seat (0.45 m + 0.1 m pelvis offset).
python3 - "$store/sit_path.csv" <<'PY'
import sys
with open(sys.argv[1], "w") as f:
    for i in range(21):
        s = i / 20
        f.write(f"0,{0.95 - s * (0.95 - 0.55):.4f},{0.6 - s * 0.55:.4f}\n")
PY
"$bin" query --map "$store/demo.hoimap" --points "$store/sit_path.csv" --out "$store/sit_path_mapped.csv"
echo "pelvis path on the remote chair -> on the local chair (x,y,z,region):"
paste -d'|' "$store/sit_path.csv" "$store/sit_path_mapped.csv" | sed -n '1p;6p;11p;16p;21p' |
  awk -F'|' '{printf "  %-22s -> %s\n", $1, $2}'
# The whole scripted sit-down, retargeted onto the local chair (BVH out, metrics JSON).
"$bin" template sit-motion --out "$store/sit_remote.bvh" --seat-height 0.45
build/release/clients/hoi_retarget/hoi-retarget --motion "$store/sit_remote.bvh" --map "$store/demo.hoimap" \
  --out "$store/sit_local.bvh" --metrics "$store/sit_metrics.json"
python3 - "$store/sit_metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
print(f"retargeted {m['frames']} frames: solve median {m['solve_time']['median_ms']:.3f} ms, "
      f"p99 {m['solve_time']['p99_ms']:.3f} ms; contact distance error {m['contact_distance_error_cm']['mean']:.2f} cm; "
      f"penetration max {m['penetration_cm']['max']:.2f} cm; balance agreement {m['balance_agreement']:.2f}")
PY
echo "map: $store/demo.hoimap  report: $store/demo_report.json  motion: $store/sit_local.bvh"
