#!/usr/bin/env bash
# Real data: `hoi-preprocess clean` on every object mesh of ../shared/data/objects (units and
# up axes from its SOURCES.md). Each must give one closed genus-0 surface with 95% of the raw
# (visible) surface points within 1 cm of it and no axis more than 2 cm larger than the raw
# object's — judged against the raw mesh. The figures and the topology sites (cuts, fills)
# go to the test log. Exits 77 (ctest SKIP_RETURN_CODE) when the data is absent.
#   clean_real_test.sh HOI_PREPROCESS DATA_DIR
# The default set keeps CI short; HOI_REAL_FULL=1 (scripts/eval.sh) adds the three largest
# meshes (the 2.7 m sofa, a bicycle wheel with its spokes, the moped), a few minutes more.
# Meshes in KNOWN_UNFAITHFUL do not meet the criteria yet (docs/preprocess.md says why); their
# figures are printed and a FAIL line names them, but they do not fail the test — any other
# mesh that misses a criterion does, and so does a KNOWN_UNFAITHFUL one that now passes (so
# the list cannot go stale).
set -uo pipefail
bin="$1"
data="$2/objects"
[ -d "$data" ] || { echo "no shared data at $data: skipped"; exit 77; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# mesh (relative to objects/) | units | up
meshes="
chairs/aws_ChairA_01/aws_ChairA_01_visual.dae|0|file
chairs/aws_ChairD_01/aws_ChairD_01_visual.dae|0|file
chairs/aws_SofaB_01/aws_SofaB_01_visual.dae|0|file
chairs/polyhaven_painted_wooden_stool/painted_wooden_stool_1k.gltf|0|file
glasses/ycb_025_mug/textured.obj|0.01|z
glasses/rpt_wine_glass/wine_glass.obj|0.1|y
bikes/pybullet_bicycle/files/frame_scaled_left.stl|1|z
bikes/pybullet_bicycle/files/handlebar_scaled.stl|1|z
"
if [ "${HOI_REAL_FULL:-0}" = 1 ]; then
  meshes="$meshes
sofas/polyhaven_sofa_03/sofa_03_1k.gltf|0|file
bikes/pybullet_bicycle/files/wheel_scaled.stl|1|z
bikes/sketchfab_suzuki_pv50/motorcycle.glb|0|file
"
fi
KNOWN_UNFAITHFUL="sofas/polyhaven_sofa_03/sofa_03_1k.gltf bikes/sketchfab_suzuki_pv50/motorcycle.glb"
status=0
for line in $meshes; do
  IFS='|' read -r mesh units up <<< "$line"
  [ -f "$data/$mesh" ] || { echo "$mesh: missing, skipped"; continue; }
  name=$(basename "$mesh")
  args=(clean --in "$data/$mesh" --out "$dir/$name.obj" --report "$dir/$name.json" --up "$up")
  [ "$units" != 0 ] && args+=(--units "$units")
  start=$EPOCHREALTIME
  if ! "$bin" "${args[@]}" > "$dir/out.txt" 2> "$dir/err.txt"; then
    echo "FAIL $mesh: clean failed: $(cat "$dir/err.txt")"
    status=1
    continue
  fi
  end=$EPOCHREALTIME
  known=0
  case " $KNOWN_UNFAITHFUL " in *" $mesh "*) known=1 ;; esac
  python3 - "$dir/$name.json" "$mesh" "$start" "$end" "$known" <<'PY' || status=1
import json, sys
r = json.load(open(sys.argv[1]))
mesh, secs = sys.argv[2], float(sys.argv[4]) - float(sys.argv[3])
g = r["extent_growth_m"]
line = "%-70s %5.1f s  voxel %.4f m  raw->clean p95 %.4f m  clean->raw p95 %.4f m  growth %+.3f %+.3f %+.3f m  cut %.4f m2  filled %.4f m2  dropped %d" % (
    mesh, secs, r["voxel_m"], r["raw_to_clean_m"]["p95"], r["clean_to_raw_m"]["p95"], g[0], g[1], g[2],
    r["cut_area_m2"], r["filled_area_m2"], r["dropped_parts"])
print(line)
for s in r["sites"][:6]:
    print("      %-7s at [%.3f, %.3f, %.3f] m, %.4f m2" % (s["kind"], s["center_m"][0], s["center_m"][1], s["center_m"][2], s["area_m2"]))
bad = []
if r["euler_characteristic"] != 2: bad.append("Euler characteristic %d" % r["euler_characteristic"])
if r["raw_to_clean_m"]["p95"] > 0.01: bad.append("raw points p95 %.4f m > 1 cm" % r["raw_to_clean_m"]["p95"])
if max(g) > 0.02: bad.append("extent %.3f m larger than the raw object" % max(g))
known = sys.argv[5] == "1"
if bad:
    print("FAIL %s: %s%s" % (mesh, "; ".join(bad), " (known: KNOWN_UNFAITHFUL)" if known else ""))
    sys.exit(0 if known else 1)
if known:
    print("PASS %s, listed in KNOWN_UNFAITHFUL: take it off the list" % mesh)
    sys.exit(1)
PY
done
exit $status
