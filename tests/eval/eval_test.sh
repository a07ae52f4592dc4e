#!/usr/bin/env bash
# ctest eval_chair_lower: scripts/eval.sh on the chair -> lower chair scenario, end to end, and
# checks of what it wrote. Usage: eval_test.sh BUILD_DIR SOURCE_DIR
# The checks can fail: they compare measured figures between methods, not against constants
# taken from a previous run.
set -euo pipefail
build="$1"; src="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
HOI_BIN="$build" bash "$src/scripts/eval.sh" --out "$out" "$src/eval/scenarios/chair_lower.yaml"
d="$out/chair_lower"
for f in report.md metrics.json contact_error.png pelvis_height.png solve_time.png bone_error.png key_frames.png \
         ours.bvh copy.bvh commands.log; do
  [[ -s "$d/$f" ]] || { echo "missing or empty: $d/$f" >&2; exit 1; }
done
/usr/bin/python3 - "$d" <<'PY'
import json, sys
d = sys.argv[1]
s = json.load(open(f"{d}/metrics.json"))
M, D = s["methods"], s["derived"]
fails = []
def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        fails.append(what)
ce = {m: M[m]["contact_distance_error_cm"]["mean"] for m in M}
check(M["ours"]["frames"] == M["copy"]["frames"] == M["no-ik"]["frames"] == 150, "150 frames per method")
check(M["ours"]["failed_solves"] == 0, "no failed solve")
check(ce["ours"] < 0.5 * ce["copy"], f"contact error ours {ce['ours']:.3f} cm < half of copy {ce['copy']:.3f} cm")
check(M["ours"]["bone_length_error_m"] < 1e-9, f"ours keeps bone lengths ({M['ours']['bone_length_error_m']:.2e} m)")
check(M["copy"]["bone_length_error_m"] < 1e-9, "copy keeps bone lengths")
check(M["no-ik"]["bone_length_error_m"] > 1e-3, f"no-IK breaks bone lengths ({M['no-ik']['bone_length_error_m']:.4f} m)")
# Seated: the copy's hips stay 5 cm too high above the 5 cm lower seat; ours within 2 cm of
# the person's own hips-above-seat.
person = D["person_hips_above_source_seat_m"]
check(abs(D["copy"]["hips_above_target_seat_m"] - person - 0.05) < 0.005, "copy floats 5 cm above the lower seat")
check(abs(D["ours"]["hips_above_target_seat_m"] - person) < 0.02,
      f"ours seated hips {D['ours']['hips_above_target_seat_m']:.3f} m above the seat vs person {person:.3f} m")
check(M["ours"]["penetration_cm"]["max"] < 1.0, "ours does not sink into the seat")
check(D["seated_frames"] >= 60, f"seated phase detected ({D['seated_frames']} frames)")
report = open(f"{d}/report.md").read()
check("copy (unretargeted)" in report and "mapped joints, no IK" in report and "ours (map + IK)" in report,
      "report shows the three methods side by side")
sys.exit(1 if fails else 0)
PY
