#!/usr/bin/env bash
# ctest eval_groundtruth_real: the ground-truth tool on CMU 75_17 (low seat) -> 143_18's seat and
# back; skipped (77) without ../shared/data. Each direction must meet every ground-truth gate
# (hips above the seat as the real sitter's within 2 cm, torso pitch within 5 degrees and head
# above the hips within 2 cm of the person's, ankles within 1 cm of the person's height while on
# the floor, no joint deeper than 1 cm in the target chair), the hips far better than the
# unretargeted clip; a clip compared with itself at its own seat height gives zero differences
# (the two seat frames agree).
# Usage: BUILD_DIR SOURCE_DIR DATA
set -euo pipefail
build="$1"; src="$2"; data="$3/motions/cmu_sit"
[[ -f "$data/75_17_30fps.bvh" && -f "$data/143_18_30fps.bvh" ]] || { echo "skip: $data absent"; exit 77; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
gates=hips,torso,head,ankles,inside
HOI_BIN="$build" bash "$src/scripts/eval.sh" --out "$out" groundtruth --clip-a "$data/75_17_30fps.bvh" --seat-a auto \
  --clip-b "$data/143_18_30fps.bvh" --seat-b auto --name gt --gate "$gates"
[[ -s "$out/gt/report.md" && -s "$out/gt/pelvis_vs_real.png" ]] || { echo "missing outputs" >&2; exit 1; }
HOI_BIN="$build" bash "$src/scripts/eval.sh" --out "$out" groundtruth --clip-a "$data/143_18_30fps.bvh" --seat-a auto \
  --clip-b "$data/75_17_30fps.bvh" --seat-b auto --name back --gate "$gates"
/usr/bin/python3 - "$out/gt/metrics.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
e = r["error_vs_real_b"]
ours, copy = abs(e["ours"]["hips_above_seat_m"]), abs(e["copy"]["hips_above_seat_m"])
print(f"hips above seat vs real: ours {ours:.3f} m, copy {copy:.3f} m")
ok = ours < 0.03 and ours < 0.25 * copy and r["seated_frames_a"] > 10 and r["seated_frames_b"] > 10
sys.exit(0 if ok else 1)
PY
HOI_BIN="$build" bash "$src/scripts/eval.sh" --out "$out" groundtruth --clip-a "$data/75_17_30fps.bvh" --seat-a auto \
  --clip-b "$data/75_17_30fps.bvh" --seat-b auto --name self
/usr/bin/python3 - "$out/self/metrics.json" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))["error_vs_real_b"]
worst = {m: max(abs(v) for k, v in e[m].items() if k.endswith("_m")) for m in e}
worst_deg = {m: max(abs(v) for k, v in e[m].items() if k.endswith("_deg")) for m in e}
# Positions pass through 6-decimal CSVs, hence 1e-5 m for the copy.
print("self-comparison, worst position / angle difference:", worst, worst_deg)
sys.exit(0 if worst["copy"] < 1e-5 and worst["ours"] < 1e-3 and worst_deg["ours"] < 0.1 else 1)
PY
