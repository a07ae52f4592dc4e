#!/usr/bin/env bash
# ctest eval_seats_subset: the seat matrix (eval/seats.py) on ChairA -> ChairD, the representative
# subset CI runs (scripts/eval.sh seats runs all 20 ordered pairs): CMU 143_18 placed on the raw
# ChairA, retargeted onto the raw ChairD through `pair` and `hoi-retarget`, judged on the raw
# ChairD. The gate here is what the map answers for — written (fold-free and faithful) and the
# hips as high above ChairD's seat as the person's above ChairA's, within 2 cm; penetration and
# feet are measured and printed (they are the retargeter's: issue 17's contacts and penetration
# term). Skipped (77) without ../shared/data.
# Usage: BUILD_DIR SOURCE_DIR DATA
set -euo pipefail
build="$1"; src="$2"; data="$3"
for f in motions/cmu_sit/143_18_30fps.bvh objects/chairs/aws_ChairA_01/aws_ChairA_01_visual.dae \
         objects/chairs/aws_ChairD_01/aws_ChairD_01_visual.dae; do
  [[ -f "$data/$f" ]] || { echo "skip: $data/$f absent"; exit 77; }
done
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cd "$src"
HOI_DATA="$data" HOI_BIN="$build" /usr/bin/python3 -m eval --out "$out" seats --seats chairA,chairD --gate map,hips
cat "$out/seats/report.md"
/usr/bin/python3 - "$out/seats/seats.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
pairs = {(p["source"], p["target"]): p for p in r["pairs"]}
assert set(pairs) == {("chairA", "chairD"), ("chairD", "chairA")}, pairs.keys()
a = pairs[("chairA", "chairD")]
# The report's own figures agree with each other: the copy's hip error is the seat height change.
copy = a["copy"]["hips_error_m"]
assert abs(copy - (a["source_seat_m"] - a["target_seat_m"])) < 0.005, (copy, a["source_seat_m"], a["target_seat_m"])
assert a["ours"]["seated_frames"] > 30, a["ours"]
print("eval_seats_subset: ChairA -> ChairD hips %+.1f cm (copy %+.1f), inside %.1f cm, feet %.1f cm" % (
    100 * a["ours"]["hips_error_m"], 100 * copy, 100 * a["ours"]["inside_max_m"], 100 * a["ours"]["feet_error_p95_m"]))
PY
