#!/usr/bin/env bash
# End-to-end test of `hoi-preprocess pair` on procedural template chairs: the real binary, the
# example spec of config/pairs/, progress as JSON lines, the report, and malformed specs.
#   pair_cli_test.sh HOI_PREPROCESS SOURCE_DIR
set -euo pipefail
bin="$1"
src="$2"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
fail() { echo "FAIL: $*" >&2; exit 1; }

# The example spec of the template chairs names template_source.obj and template_target.obj
# next to itself (relative paths resolve against the spec's directory).
mkdir specs
cp "$src/config/pairs/template_chairs.yaml" specs/
# Sanitizer builds (-O0) run the same checks on coarser cleanups, to stay within the timeout.
if [ "${HOI_PAIR_TEST_QUICK:-0}" = 1 ]; then
  sed -i 's/resolution: 48/resolution: 24/; s/target_vertices: 1500/target_vertices: 400/' specs/template_chairs.yaml
  grep -q "resolution: 24" specs/template_chairs.yaml || fail "the example spec changed; update the quick mode"
  # 4 cm voxels leave the seats about 2 cm from the raw chairs: the bound follows the voxels.
  echo "max_contact_p95_m: 0.03" >> specs/template_chairs.yaml
fi
"$bin" template chair --out specs/template_source.obj --resolution 1 >/dev/null
"$bin" template chair --out specs/template_target.obj --resolution 1 >/dev/null

# 1. Two copies of one chair: the map must come out fold-free (the identity), with every
#    progress line parseable and monotone per stage, a "done" line last, and a full report.
"$bin" pair --spec specs/template_chairs.yaml --out same.hoimap --report same.json --progress=json \
  --keep-intermediate inter > progress.jsonl
[ -s same.hoimap ] || fail "no map written"
python3 - progress.jsonl same.json <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
assert lines, "no progress lines"
stages = ["import", "clean_source", "clean_target", "correspond", "build_map"]
seen, last = [], {}
for e in lines[:-1]:
    s, f = e["stage"], e["fraction"]
    assert s in stages, e
    assert isinstance(e["message"], str), e
    assert 0.0 <= f <= 1.0, e
    assert f >= last.get(s, 0.0), ("fraction went back", e, last.get(s))
    last[s] = f
    if not seen or seen[-1] != s:
        assert s not in seen, ("stage came back", s, seen)
        seen.append(s)
assert seen == stages, seen
assert all(last[s] == 1.0 for s in stages), last
done = lines[-1]
assert done["stage"] == "done" and done["fold_free"] is True and done["inverted_tets"] == 0, done
r = json.load(open(sys.argv[2]))
assert r["ok"] is True and r["fold_free"] is True, r
for k in ("import_s", "clean_source_s", "clean_target_s", "correspond_s", "build_map_s", "total_s"):
    assert r["timings"][k] >= 0, (k, r["timings"])
assert r["timings"]["total_s"] > 0
for o in ("source", "target"):
    c = r[o]["clean"]
    # the shrink stops half a voxel short; the quick mode's 4 cm voxels leave more than the 2 cm ones
    assert 0 <= c["mean_offset_m"] <= c["max_offset_m"] < max(0.05, 1.5 * c["voxel_m"]), c
c = r["correspond"]
for k in ("mean_residual_m", "max_residual_m", "mean_back_residual_m", "max_back_residual_m"):
    assert 0 <= c[k] < 1e-6, (k, c)  # identical cleaned surfaces: nothing to deform
assert c["flipped_triangles"] == 0, c
m = r["map"]
assert m["inverted_tets_after"] == 0 and m["tets"] > 1000 and m["min_jacobian_det"] > 0, m
for f in ("source_imported", "target_imported", "source_clean", "target_clean", "source_deformed", "I1", "I2"):
    assert any(p.endswith(f + ".obj") for p in r["intermediate_files"]), (f, r["intermediate_files"])
c = r["correspond"]
assert [p["name"] for p in c["parts"]][:1] == ["seat"], c["parts"]  # and the back, at fine voxels
assert all(p["source_triangles"] > 0 and p["target_triangles"] > 0 and p["back_residual_m"] < 1e-6 for p in c["parts"]), c["parts"]
PY
for f in source_imported target_imported source_clean target_clean source_deformed I1 I2 source_part_seat target_part_seat source_part_back; do
  [ -s "inter/$f.obj" ] || fail "--keep-intermediate did not write $f.obj"
done
"$bin" inspect --map same.hoimap | python3 -c "import json,sys; r=json.load(sys.stdin); assert r['stats']['inverted_tets_after']==0, r"

# 1b. The same with the seat landmarks found on the raw chairs: still the identity.
{ cat specs/template_chairs.yaml; echo "auto_landmarks: true"; } > specs/auto.yaml
"$bin" pair --spec specs/auto.yaml --out auto.hoimap --report auto.json --progress=none > /dev/null 2>&1 \
  || fail "auto landmarks on the same chair: exit $?"
python3 - auto.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["ok"] and r["fold_free"] and r["faithful"] and r["auto_landmarks"] is True and r["landmarks"] == 5, r
c = r["correspond"]
assert c["max_residual_m"] < 1e-6 and c["max_back_residual_m"] < 1e-6, c
PY

# 2. A lower seat (0.45 m -> 0.41 m): the harmonic map has inverted tets, and the fold-free
#    stage (Steiner splits, then surface slack) removes them all: exit 0, a fold-free map, I2
#    moved by at most a few millimetres from NICP's O1'' (reported). The time limit is raised
#    so that the outcome does not hang on this machine's load (the default-settings timing is
#    bench/bench_pair's job); sanitizer builds run the quick, coarser variant.
"$bin" template chair --out specs/template_target.obj --resolution 1 --seat-height 0.41 >/dev/null
sed 's/untangle_time_limit_s: 40/untangle_time_limit_s: 600/' specs/template_chairs.yaml > specs/lower.yaml
grep -q "untangle_time_limit_s: 600" specs/lower.yaml || fail "the example spec changed; update this test"
"$bin" pair --spec specs/lower.yaml --out lower.hoimap --report lower.json --progress=json > lower.jsonl 2> lower.err \
  || fail "lower seat: exit $?: $(cat lower.err)"
[ -s lower.hoimap ] || fail "lower seat: no map"
python3 - lower.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
m, f = r["map"], r["fold_free_stage"]
assert r["ok"] and r["fold_free"] and m["inverted_tets_after"] == 0 and m["min_jacobian_det"] > 0, r
assert m["inverted_tets_before"] > 0, ("nothing to untangle: the test shows nothing", m)
assert f["steiner_splits"] > 0, f
# I2 gave way by less than 2.5 cm anywhere (the seat, held a thousand times stiffer, by far less:
# BuildMapOptions::on_contact; its fidelity is checked in 2c)
assert 0 <= f["slack_mean_m"] <= f["slack_max_m"] < 0.025, f
print("lower seat: %d -> 0 inverted tets of %d; %d splits; I2 gave way %.2g / %.2g m (mean/max)" % (
    m["inverted_tets_before"], m["tets"], f["steiner_splits"], f["slack_mean_m"], f["slack_max_m"]))
PY
"$bin" inspect --map lower.hoimap | python3 -c "import json,sys; r=json.load(sys.stdin); assert r['stats']['inverted_tets_after']==0, r"

# 2b. The same pair with I2 held exactly (no slack, no splits) and a 1 s budget cannot be
#     untangled: exit 3, the count of inverted tets in the message and the report, no file at
#     --out; --allow-folds writes it and the report says it is not fold-free.
sed 's/untangle_time_limit_s: 40/untangle_time_limit_s: 1\n  surface_slack: false\n  split_fixed_edges: false/' \
  specs/template_chairs.yaml > specs/held.yaml
grep -q "surface_slack: false" specs/held.yaml || fail "could not write specs/held.yaml"
set +e
"$bin" pair --spec specs/held.yaml --out held.hoimap --report held.json --progress=json > held.jsonl 2> held.err
rc=$?
set -e
[ $rc -eq 3 ] || fail "held I2: exit $rc, want 3: $(cat held.err)"
[ ! -e held.hoimap ] || fail "a map with inverted tets was written without --allow-folds"
python3 - held.json held.err held.jsonl <<'PY'
import json, re, sys
r = json.load(open(sys.argv[1]))
n = r["map"]["inverted_tets_after"]
assert r["ok"] is False and r["fold_free"] is False and n > 0, r
assert r["failed_stage"] == "build_map", r
assert r["fold_free_stage"]["slack_used"] is False and r["fold_free_stage"]["steiner_splits"] == 0, r
assert re.search(r"still has %d inverted tets" % n, open(sys.argv[2]).read()), (n, open(sys.argv[2]).read())
last = json.loads(open(sys.argv[3]).read().splitlines()[-1])
assert last["stage"] == "error" and last["exit_code"] == 3 and str(n) in last["message"], last
print("held I2: %d inverted tets of %d reported, exit 3" % (n, r["map"]["tets"]))
PY
"$bin" pair --spec specs/held.yaml --out held.hoimap --report held2.json --progress=none --allow-folds \
  > /dev/null 2>&1 || fail "--allow-folds did not write the map"
[ -s held.hoimap ] || fail "--allow-folds: no map"
python3 -c "import json; r=json.load(open('held2.json')); assert r['ok'] and not r['fold_free'], r"

# 2c. The fidelity gate: the seat tops of I1 and I2 are about a centimetre from the raw chairs
#     at this spec's 2 cm voxels; with a 2 mm bound the map is refused: exit 4, the message
#     names the seat and its figures, the report says unfaithful, nothing at --out;
#     --allow-unfaithful writes it.
{ grep -v '^max_contact_p95_m' specs/template_chairs.yaml; echo "max_contact_p95_m: 0.002"; } > specs/strict.yaml
set +e
"$bin" pair --spec specs/strict.yaml --out strict.hoimap --report strict.json --progress=json > strict.jsonl 2> strict.err
rc=$?
set -e
[ $rc -eq 4 ] || fail "strict bound: exit $rc, want 4: $(cat strict.err)"
[ ! -e strict.hoimap ] || fail "an unfaithful map was written without --allow-unfaithful"
grep -q "seat: I[12] is .* cm (p95) from the raw" strict.err || fail "strict bound: message lacks the seat figures: $(cat strict.err)"
python3 - strict.json strict.jsonl <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["ok"] is False and r["fold_free"] is True and r["faithful"] is False and r["failed_stage"] == "fidelity", r
assert r["kind"] == "seat" and abs(r["max_contact_p95_m"] - 0.002) < 1e-12, r
for o in ("source", "target"):
    names = [g["name"] for g in r[o]["regions"]]
    assert names == ["all", "seat", "back"], names
    seat = r[o]["regions"][1]
    assert seat["gated"] is True and seat["matched"] is True, seat
    back = r[o]["regions"][2]
    assert back["gated"] is False and back["matched"] is True and back["points"][0]["name"] == "back_center", back
    assert {p["name"] for p in seat["points"]} == {"seat_center", "seat_front", "seat_back", "seat_left", "seat_right"}, seat
    assert 0.002 < max(seat["raw_to_inner_m"]["p95"], seat["inner_to_raw_m"]["p95"]) < 0.03, seat
last = json.loads(open(sys.argv[2]).read().splitlines()[-1])
assert last["stage"] == "error" and last["exit_code"] == 4 and "seat" in last["message"], last
print("strict bound: refused with exit 4:", r["unfaithful"])
PY
"$bin" pair --spec specs/strict.yaml --out strict.hoimap --report strict2.json --progress=none --allow-unfaithful \
  > /dev/null 2>&1 || fail "--allow-unfaithful did not write the map"
[ -s strict.hoimap ] || fail "--allow-unfaithful: no map"
python3 -c "import json; r=json.load(open('strict2.json')); assert r['ok'] and r['faithful'] is False, r"

# 3. Malformed specs: exit 2 before any work, message with the key path and line:column, and
#    in JSON mode a final "error" line. Nothing is written at --out.
expect_spec_error() {
  local name="$1" want="$2"
  set +e
  "$bin" pair --spec "$name" --out bad.hoimap --progress=json > bad.jsonl 2> bad.err
  local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$name: exit $rc, want 2: $(cat bad.err)"
  grep -qF -- "$want" bad.err || fail "$name: message lacks '$want': $(cat bad.err)"
  python3 -c "import json,sys; e=json.loads(open('bad.jsonl').read().splitlines()[-1]); assert e['stage']=='error' and e['exit_code']==2, e"
  [ ! -e bad.hoimap ] || fail "$name: wrote a map"
}
printf 'source:\n  mesh: template_source.obj\n  colour: red\ntarget:\n  mesh: template_target.obj\n' > specs/unknown.yaml
expect_spec_error specs/unknown.yaml "unknown.yaml:3:3: source.colour: unknown key"
printf 'source:\n  mesh: template_source.obj\ntarget:\n  mesh: template_target.obj\nclean:\n  resolution: fine\n' > specs/type.yaml
expect_spec_error specs/type.yaml "type.yaml:6:15: clean.resolution: expected an integer"
printf 'source:\n  mesh: template_source.obj\ntarget:\n  mesh: template_target.obj\nkind: sofa\n' > specs/kind.yaml
expect_spec_error specs/kind.yaml "kind.yaml:5:7: kind: expected seat, bike or handheld, got 'sofa'"
printf 'source:\n  mesh: template_source.obj\ntarget:\n  mesh: no_such_chair.obj\n' > specs/missing.yaml
expect_spec_error specs/missing.yaml "missing.yaml:4:9: target.mesh: mesh file"
expect_spec_error specs/nothing_here.yaml "does not exist"
# A landmark named like a found point but far from it contradicts the part found there.
printf 'source:\n  mesh: template_source.obj\ntarget:\n  mesh: template_target.obj\nlandmarks:\n  - {name: seat_center, source: [0, 0.9, 0], target: [0, 0.41, 0]}\n' > specs/contradicting.yaml
expect_spec_error specs/contradicting.yaml "landmark seat_center: its source point [0.000, 0.900, 0.000] is"
# An object of thin wires (2 mm rods: a seat frame with nothing to sit on) for kind seat.
python3 - specs/wires.obj <<'PY'
import sys
out, n = [], 0
def box(lo, hi):
    global n
    x0, y0, z0 = lo; x1, y1, z1 = hi
    for x in (x0, x1):
        for y in (y0, y1):
            for z in (z0, z1):
                out.append(f"v {x} {y} {z}")
    for f in ((1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)):
        a, b, c, d = (n + i for i in f)
        out.append(f"f {a} {b} {c}"); out.append(f"f {a} {c} {d}")
    n += 8
for x in (-0.2, 0.2):
    for z in (-0.2, 0.2):
        box((x, 0, z), (x + 0.002, 0.45, z + 0.002))
for z in (-0.2, 0.0, 0.2):
    box((-0.2, 0.448, z), (0.2, 0.45, z + 0.002))
open(sys.argv[1], "w").write("\n".join(out) + "\n")
PY
printf 'source:\n  mesh: wires.obj\ntarget:\n  mesh: template_target.obj\n' > specs/wires.yaml
expect_spec_error specs/wires.yaml "no seat to sit on"
set +e
"$bin" pair --spec specs/template_chairs.yaml --out no_such_dir/x.hoimap > /dev/null 2> out.err
rc=$?
set -e
[ $rc -eq 2 ] && grep -q "does not exist" out.err || fail "unwritable --out: exit $rc: $(cat out.err)"
echo "pair_cli_test: all passed"
