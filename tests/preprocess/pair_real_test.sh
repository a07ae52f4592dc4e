#!/usr/bin/env bash
# Real data: `hoi-preprocess pair` on the third-party objects of ../shared/data/objects (units
# and up axes from its SOURCES.md), every chair with every other chair, and the two glasses.
# Records the figures (timings, offsets, residuals, inverted tets) in the test log. Exits 77
# (ctest SKIP_RETURN_CODE) when the data is absent.
#   pair_real_test.sh HOI_PREPROCESS DATA_DIR GROUP      GROUP: chairs_a | chairs_b | chairs_c
#
# Each pair must end one of three ways, and the test checks which is true:
#   - exit 0: the map is written, fold-free (0 inverted tets, no flipped triangle in the final
#     I2) and faithful (every contact part within max_contact_p95_m of the raw objects), with
#     a complete report;
#   - exit 3: the map is not fold-free, the message and the report say how, nothing at --out;
#   - exit 4: the map is fold-free but a contact part (seat top, rim) of I1 or I2 misses the raw
#     object by more than the bound; the message names the part and its figures, the report
#     says unfaithful, nothing at --out.
# Pairs listed in WORKS must end the first way. Pairs in KNOWN_BROKEN end some other way today
# (docs/preprocess.md lists them and why); the test prints what happened and goes on, and says
# when one of them starts working. So that the outcome does not hang on the machine's load, a
# WORKS pair gets a generous fold-free budget (map.untangle_time_limit_s: 150), the others a
# short one (10 s: they only show that the refusal is clean).
set -uo pipefail
bin="$1"
data="$2/objects"
group="$3"
[ -d "$data" ] || { echo "no shared data at $data: skipped"; exit 77; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# name | mesh (relative to objects/) | units | up | yaw (degrees, front to +Z) | floor
# The AWS models face along X (ChairA's back is at +X, ChairD's and SofaB's at -X), so each is
# turned to face +Z, the object-frame convention; the stool and the glasses are symmetric enough.
object() {
  case "$1" in
    chairA) echo "chairs/aws_ChairA_01/aws_ChairA_01_visual.dae|auto|file|90|true" ;;   # COLLADA: cm, Z up, in the file
    chairD) echo "chairs/aws_ChairD_01/aws_ChairD_01_visual.dae|auto|file|-90|true" ;;
    sofaB) echo "chairs/aws_SofaB_01/aws_SofaB_01_visual.dae|auto|file|-90|true" ;;     # the one-seat armchair
    stool) echo "chairs/polyhaven_painted_wooden_stool/painted_wooden_stool_1k.gltf|auto|file|0|true" ;;  # glTF: m, Y up
    mug) echo "glasses/ycb_025_mug/textured.obj|0.01|z|0|false" ;;                      # YCB OBJ: cm, Z up
    wine) echo "glasses/rpt_wine_glass/wine_glass.obj|0.1|y|0|false" ;;                  # decimetres, Y up
  esac
}
case "$group" in
  chairs_a) pairs="chairA:chairD chairA:sofaB chairA:stool" ;;
  chairs_b) pairs="chairD:sofaB chairD:stool" ;;
  chairs_c) pairs="sofaB:stool mug:wine wine:mug" ;;
  *) echo "unknown group $group"; exit 1 ;;
esac
# Pairs that produce a fold-free, faithful map today (measured; docs/preprocess.md): the chair
# pairs whose seat is matched onto the seat (correspond.h CorrespondPart) and the fold-free
# stage finishes, and the two glasses (the revolution alignment). ChairA -> SofaB and SofaB ->
# stool keep inverted tets in the short budget below (exit 3).
WORKS="chairA:chairD chairA:stool chairD:sofaB chairD:stool mug:wine wine:mug"
KNOWN_BROKEN=""

status=0
for p in $pairs; do
  s="${p%%:*}"; t="${p##*:}"
  IFS='|' read -r s_mesh s_units s_up s_yaw floor <<< "$(object "$s")"
  IFS='|' read -r t_mesh t_units t_up t_yaw _ <<< "$(object "$t")"
  if [ ! -f "$data/$s_mesh" ] || [ ! -f "$data/$t_mesh" ]; then
    echo "$s -> $t: data missing, skipped"
    continue
  fi
  spec="$dir/$s-$t.yaml"
  # The glasses are solids of revolution: the revolution alignment, without the non-rigid
  # stage (README "Pair spec": bbox alignment + NICP leaves the mug -> wine glass folded).
  correspond=""
  [ "$floor" = false ] && correspond="correspond: {alignment: revolution, nonrigid: false}"
  budget=10
  case " $WORKS " in *" $s:$t "*) budget=150 ;; esac
  cat > "$spec" <<EOF
source:
  mesh: $data/$s_mesh
  units: $s_units
  up: $s_up
  placement: {center: true, yaw_deg: $s_yaw}
target:
  mesh: $data/$t_mesh
  units: $t_units
  up: $t_up
  placement: {center: true, yaw_deg: $t_yaw}
floor: $floor
$correspond
map: {untangle_time_limit_s: $budget}
EOF
  out="$dir/$s-$t.hoimap"
  report="$dir/$s-$t.json"
  "$bin" pair --spec "$spec" --out "$out" --report "$report" --progress=none > "$dir/out.txt" 2> "$dir/err.txt"
  rc=$?
  python3 - "$report" "$s -> $t" "$rc" <<'PY' || status=1
import json, sys
r = json.load(open(sys.argv[1]))
name, rc = sys.argv[2], int(sys.argv[3])
t = r["timings"]
line = "%-16s exit %d, %6.1f s (import %.1f, clean %.1f + %.1f, correspond %.1f, build-map %.1f)" % (
    name, rc, t["total_s"], t["import_s"], t["clean_source_s"], t["clean_target_s"], t["correspond_s"], t["build_map_s"])
for o in ("source", "target"):
    if "clean" in r[o]:
        c = r[o]["clean"]
        line += "\n    %s clean: %d vertices, raw->clean p95 %.4f m, shrink mean %.4f / max %.4f m" % (
            o, c["vertices"], c["raw_to_clean_p95_m"], c["mean_offset_m"], c["max_offset_m"])
if "correspond" in r:
    c = r["correspond"]
    line += "\n    residuals O1''->O2' %.4f / %.4f m, O2'->O1'' %.4f / %.4f m, %d flipped, %d frozen vertices" % (
        c["mean_residual_m"], c["max_residual_m"], c["mean_back_residual_m"], c["max_back_residual_m"],
        c["flipped_triangles"], c["frozen_vertices"])
if "map" in r:
    m = r["map"]
    line += "\n    map: %d tets, inverted %d -> %d, min det J %.3g, %d turned / %d crossing triangles in the final I2" % (
        m["tets"], m["inverted_tets_before"], m["inverted_tets_after"], m["min_jacobian_det"], r["final_flipped_triangles"],
        r["final_self_intersections"])
    f = r.get("fold_free_stage")
    if f:
        line += "\n    fold-free stage: %.1f s, %d edge splits, I2 gave way at %d of %d vertices (mean %.4f / max %.4f m)" % (
            f["seconds"], f["steiner_splits"], f["slack_vertices_moved"], f["slack_candidates"], f["slack_mean_m"], f["slack_max_m"])
if not r["ok"]:
    line += "\n    error (%s): %s" % (r.get("failed_stage"), r["error"])
print(line)
PY
  case $rc in
    0)
      [ -s "$out" ] || { echo "FAIL $s -> $t: exit 0 but no map"; status=1; }
      python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['ok'] and r['fold_free'] and r['map']['inverted_tets_after']==0 and r['final_self_intersections']==0 and r['faithful'] is True, r" "$report" \
        || { echo "FAIL $s -> $t: exit 0 without a fold-free map"; status=1; }
      case " $WORKS " in *" $s:$t "*) ;; *) echo "NOTE $s -> $t now works: add it to WORKS and docs/preprocess.md" ;; esac
      ;;
    3)
      [ ! -e "$out" ] || { echo "FAIL $s -> $t: a map with folds was written"; status=1; }
      n=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['map']['inverted_tets_after'])" "$report")
      want="still has $n inverted tets"
      [ "$n" = 0 ] && want="I2 intersects itself"
      grep -q "$want" "$dir/err.txt" || { echo "FAIL $s -> $t: message lacks '$want': $(cat "$dir/err.txt")"; status=1; }
      case " $WORKS " in *" $s:$t "*) echo "FAIL $s -> $t: listed as working but is not fold-free"; status=1 ;; esac
      ;;
    4)
      [ ! -e "$out" ] || { echo "FAIL $s -> $t: an unfaithful map was written"; status=1; }
      grep -q "(p95) from the raw" "$dir/err.txt" || { echo "FAIL $s -> $t: message lacks the part's figures: $(cat "$dir/err.txt")"; status=1; }
      python3 -c "import json,sys; r=json.load(open(sys.argv[1])); assert r['fold_free'] and r['faithful'] is False and r['failed_stage']=='fidelity', r" "$report" \
        || { echo "FAIL $s -> $t: exit 4 but the report does not say unfaithful"; status=1; }
      case " $WORKS " in *" $s:$t "*) echo "FAIL $s -> $t: listed as working but is unfaithful"; status=1 ;; esac
      ;;
    *)
      case " $KNOWN_BROKEN " in
        *" $s:$t "*) echo "KNOWN $s -> $t: exit $rc (KNOWN_BROKEN): $(cat "$dir/err.txt")" ;;
        *) echo "FAIL $s -> $t: exit $rc: $(cat "$dir/err.txt")"; status=1 ;;
      esac
      ;;
  esac
done
exit $status
