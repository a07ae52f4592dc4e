#!/usr/bin/env bash
# ctest eval_real_clips: the two quick real-clip scenarios (HDM05 squat from AMC + ASF, CMU
# 001_08's seated phase with a seat window and the clip's own floor) end to end; skipped (77)
# without ../shared/data. The checks compare measured figures between methods and with the
# person, not with numbers from a previous run. The raw-mesh scenarios (SofaB -> stool, SofaB ->
# sofa 03, mug -> wine glass) take 40-80 s of preprocessing each and run only in eval.sh --all.
# Usage: BUILD_DIR SOURCE_DIR DATA
set -euo pipefail
build="$1"; src="$2"; data="$3"
for f in motions/hdm05/HDM_bd_squat1Reps_001_120.amc motions/hdm05/HDM_bd.asf motions/cmu_iclone_cc/001_08.bvh; do
  [[ -f "$data/$f" ]] || { echo "skip: $data/$f absent"; exit 77; }
done
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
HOI_DATA="$data" HOI_BIN="$build" bash "$src/scripts/eval.sh" --out "$out" \
  "$src/eval/scenarios/real_squat_hdm05_bd.yaml" "$src/eval/scenarios/real_sit_cmu_001_08.yaml"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
fails = []
def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        fails.append(what)
for name, frames in (("real_squat_hdm05_bd", 140), ("real_sit_cmu_001_08", 1305)):
    s = json.load(open(f"{out}/{name}/metrics.json"))
    M, D = s["methods"], s["derived"]
    check(all(M[m]["frames"] == frames for m in M), f"{name}: {frames} frames per method")
    check(M["ours"]["failed_solves"] == 0, f"{name}: no failed solve")
    check(M["ours"]["bone_length_error_m"] < 1e-9 < M["no-ik"]["bone_length_error_m"],
          f"{name}: ours keeps bone lengths, no IK does not")
    ce = {m: D[m]["contact_error_seated_cm"] for m in M}
    check(ce["ours"] < 0.5 * ce["copy"], f"{name}: seated contact error ours {ce['ours']:.2f} < half of copy {ce['copy']:.2f} cm")
    # The derived seat is under the hips by construction: the surface of I1 below them is the
    # derived seat height, and the person's hips are HIP_ABOVE_SEAT_M above it.
    check(abs(D["i1_below_person_hips_m"] - s["derived_placement"]["seat_height_m"]) < 0.005,
          f"{name}: I1 below the seated hips {D['i1_below_person_hips_m']:.3f} m = derived seat")
    person = D["person_hips_above_source_seat_m"]
    err = {m: abs(D[m]["hips_above_target_seat_m"] - person) for m in M}
    check(err["ours"] < err["copy"], f"{name}: ours' seated hips closer to the person's height above the seat "
          f"({err['ours']:.3f} m off) than the copy's ({err['copy']:.3f} m off)")
s = json.load(open(f"{out}/real_sit_cmu_001_08/metrics.json"))
check(s["derived_placement"]["floor_height_m"] < -0.5, f"001_08: the clip's floor found below y = 0 "
      f"({s['derived_placement']['floor_height_m']:.3f} m)")
check(s["derived"]["seated_first_frame"] >= 700, "001_08: the seated phase lies in the seat window")
sys.exit(1 if fails else 0)
PY
