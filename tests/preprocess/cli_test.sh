#!/usr/bin/env bash
# End-to-end test of the hoi-preprocess CLI: real binary, real files, bad input.
set -euo pipefail
bin="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" template chair --out a.obj --resolution 1 >/dev/null
"$bin" template chair --out b.obj --resolution 1 --seat-height 0.38 --back-angle 0.3 >/dev/null
"$bin" build-map --source a.obj --target b.obj --floor --out ab.hoimap --report ab.json > build.txt
grep -q "inverted tets" build.txt || fail "build-map printed no summary"
for key in vertices tets inverted_tets_before inverted_tets_after min_jacobian_det tetgen_s solve_s untangle_s total_s; do
  grep -q "\"$key\"" ab.json || fail "report lacks $key"
done
python3 - ab.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["inverted_tets_after"] == 0, r
assert r["min_jacobian_det"] > 0, r
assert r["tets"] > 1000 and r["vertices"] > 100, r
assert r["timings"]["total_s"] > 0, r
PY

# query: points in, points + region out; far points map to themselves.
printf '# comment\n0,0.5,0\n0.1,0.2,0.05\n10,10,10\n0,0,0.8\n' > pts.csv
"$bin" query --map ab.hoimap --points pts.csv --out out.csv
[ "$(wc -l < out.csv)" -eq 4 ] || fail "query wrote $(wc -l < out.csv) lines, want 4"
grep -q '^10,10,10,outside$' out.csv || fail "far point not identity/outside: $(sed -n 3p out.csv)"
awk -F, 'NR==4 && $2 != 0 { exit 1 }' out.csv || fail "floor point left the floor: $(sed -n 4p out.csv)"
"$bin" query --map ab.hoimap --points pts.csv | diff - out.csv >/dev/null || fail "stdout differs from --out"

"$bin" inspect --map ab.hoimap > inspect.json
python3 - inspect.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["format_version"] == 1, r
assert r["parameters"]["floor_mode"] is True, r
assert len(r["source_mesh_sha256"]) == 64, r
assert r["stats"]["inverted_tets_after"] == 0, r
PY

# Bad input: clear errors, non-zero exit codes, never a crash (exit code >= 128).
expect_error() {
  local want="$1"; shift
  set +e
  "$@" > err.out 2>&1
  local rc=$?
  set -e
  [ $rc -ne 0 ] || fail "expected failure: $*"
  [ $rc -lt 128 ] || fail "crashed (rc $rc): $*"
  grep -qi -- "$want" err.out || fail "message lacks '$want': $(cat err.out)"
}
expect_error "does not exist" "$bin" build-map --source missing.obj --target b.obj --out x.hoimap
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > open.obj
expect_error "hole" "$bin" build-map --source open.obj --target open.obj --out x.hoimap
"$bin" template chair --out c.obj --resolution 2 >/dev/null
expect_error "connectivity" "$bin" build-map --source a.obj --target c.obj --floor --out x.hoimap
head -c 1000 ab.hoimap > truncated.hoimap
expect_error "truncated" "$bin" inspect --map truncated.hoimap
cp ab.hoimap flipped.hoimap
printf '\xff' | dd of=flipped.hoimap bs=1 seek=5000 conv=notrunc 2>/dev/null
expect_error "checksum" "$bin" query --map flipped.hoimap --points pts.csv
cp ab.hoimap version.hoimap
printf '\x09' | dd of=version.hoimap bs=1 seek=8 conv=notrunc 2>/dev/null
expect_error "version 9" "$bin" inspect --map version.hoimap
printf '1,2\n' > bad.csv
expect_error "bad.csv:1" "$bin" query --map ab.hoimap --points bad.csv
expect_error "seat_thickness" "$bin" template chair --out z.obj --seat-height 0.01
[ ! -e x.hoimap ] || fail "a failed build left an output file"
# clean: a raw mesh with holes -> a closed genus-0 surface, with a report.
head -n -12 a.obj > holey.obj
"$bin" clean --in holey.obj --out cleaned.obj --resolution 40 --target-vertices 800 --report clean.json > clean.txt
python3 - clean.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["euler_characteristic"] == 2, r
assert r["vertices"] <= 850, r
assert r["shrink"]["mean_offset_m"] < r["shrink"]["initial_mean_offset_m"], r
for k in ("grid_s", "extract_s", "decimate_s", "shrink_s"):
    assert k in r["timings"], r
PY
"$bin" import --in cleaned.obj --out reimported.off > /dev/null
expect_error "does not exist" "$bin" clean --in nothing.obj --out x.obj

# correspond: two template chairs with different connectivity -> O1'' -> a fold-free map.
"$bin" template chair --out s2.obj --resolution 2 > /dev/null
"$bin" template chair --out t3.obj --resolution 3 --seat-height 0.40 --seat-width 0.54 > /dev/null
"$bin" correspond --source s2.obj --target t3.obj --out s2t3.obj --report co.json > /dev/null
python3 - co.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["flipped_triangles"] == 0, r
assert r["mean_residual_m"] < 0.005 and r["mean_back_residual_m"] < 0.005, r
PY
"$bin" build-map --source s2.obj --target s2t3.obj --floor --out st.hoimap --report st.json > /dev/null
python3 -c "import json,sys; r=json.load(open('st.json')); assert r['inverted_tets_after']==0, r"
printf 'seat,0,0.45,0\n' > bad_landmarks.csv
expect_error "bad_landmarks.csv:1" "$bin" correspond --source s2.obj --target t3.obj --out x.obj --landmarks bad_landmarks.csv
# The issue's form: YAML landmarks (the pair spec's list), --out-source and --out-target.
printf 'landmarks:\n  - {name: seat_front, source: [0, 0.45, 0.21], target: [0, 0.40, 0.23]}\n  - {name: back_top, source: [0, 0.9, -0.25], target: [0, 0.85, -0.3]}\n' > marks.yaml
"$bin" correspond --source s2.obj --target t3.obj --landmarks marks.yaml --out-source I1.obj --out-target I2.obj --report col.json > /dev/null
python3 - col.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["landmarks"] == 2 and r["flipped_triangles"] == 0, r
PY
[ "$(grep -c '^v ' I1.obj)" = "$(grep -c '^v ' I2.obj)" ] || fail "I1 and I2 differ in vertex count"
printf 'landmarks:\n  - {name: a, source: [0, 1], target: [0, 0, 0]}\n' > bad_marks.yaml
expect_error "bad_marks.yaml:2" "$bin" correspond --source s2.obj --target t3.obj --out x.obj --landmarks bad_marks.yaml
expect_error "bbox or revolution" "$bin" correspond --source s2.obj --target t3.obj --out x.obj --alignment pca
# import --regions: the contact parts of a placed mesh (a template chair: seat top at its
# known height, its backrest); --center puts it on the floor.
"$bin" template chair --out seat45.obj --seat-height 0.45 > /dev/null
"$bin" import --in seat45.obj --center --kind seat --regions regions.json
python3 - regions.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["kind"] == "seat", r
names = [g["name"] for g in r["regions"]]
assert names == ["seat", "back"], names
pts = {p["name"]: p["position_m"] for p in r["regions"][0]["points"]}
assert abs(pts["seat_center"][1] - 0.45) < 0.005, pts
back = r["regions"][1]["points"][0]["position_m"]
assert back[2] < pts["seat_center"][2], (back, pts)  # behind the seat: the front is +z
PY
# Turned to face -z, the chair's back is in front of its seat: not a backrest (the object frame's
# front is +z; pair specs turn models with placement.yaw_deg).
"$bin" import --in seat45.obj --center --yaw-deg 180 --kind seat --regions turned.json
python3 -c "import json,sys; r=json.load(open('turned.json')); assert [g['name'] for g in r['regions']] == ['seat'], r"
expect_error "regions needs --kind" "$bin" import --in seat45.obj --regions r.json
expect_error "give .*--out, --regions or both" "$bin" import --in seat45.obj

# distance: signed distances to a mesh, negative inside (a 1 m cube).
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 4 7 3\nf 4 8 7\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n' > cube.obj
# A 10 cm cube for kind seat: nothing to sit on, a clear error.
expect_error "faces up between 0.2 and 1.0 m" "$bin" import --in cube.obj --units 0.1 --kind seat --regions r.json
printf '0.5,0.5,0.5\n# a comment\n0.5,0.5,1.25\n0.9,0.5,0.5\n' > probe.csv
"$bin" distance --mesh cube.obj --points probe.csv --out dist.csv
python3 - dist.csv <<'PY'
import sys
d = [float(x) for x in open(sys.argv[1]).read().split()[1:]]
assert len(d) == 3, d
assert abs(d[0] + 0.5) < 1e-9 and abs(d[1] - 0.25) < 1e-9 and abs(d[2] + 0.1) < 1e-9, d
PY
printf '0.5,0.5\n' > bad_probe.csv
expect_error "bad_probe.csv:1: expected x,y,z" "$bin" distance --mesh cube.obj --points bad_probe.csv --out d.csv
expect_error "cannot read" "$bin" distance --mesh cube.obj --points none.csv --out d.csv

echo "cli_test: all passed"
