#!/usr/bin/env bash
# ctest server.hoi_ctl: the operator's tools against the real daemon — hoi-ctl for every
# command (pairs, jobs with --wait, sessions, reload, objects, its exit codes) and plain curl with JSON
# bodies, as the README shows them.
#   ctl_test.sh HOI_SERVERD HOI_PREPROCESS HOI_CTL HOI_RIG
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
serverd="$1" preprocess="$2" ctl="$3" rig="$4"
command -v curl >/dev/null || { echo "ctl_test: curl missing (scripts/setup.sh)" >&2; exit 1; }
tmp="$(mktemp -d "${TMPDIR:-/tmp}/hoi-ctl.XXXXXX")"
. "$repo/scripts/lib/test_room.sh"
cleanup() {
  local rc=$?
  hoi_stop_daemon || true
  if [ "$rc" -ne 0 ] && [ -f "$tmp/daemon.log" ]; then tail -n 40 "$tmp/daemon.log" >&2; fi
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

hoi_test_room "$tmp" "$preprocess" ctl
# A second pair to register: the remote chair onto itself. And a quick pair spec for a job.
"$preprocess" build-map --source "$tmp/remote_chair.obj" --target "$tmp/remote_chair.obj" --floor \
  --out "$tmp/same.hoimap" >/dev/null
"$preprocess" template sit-motion --out "$tmp/sit.bvh" --seat-height 0.45 >/dev/null
hoi_quick_pair_spec "$tmp/spec" "$preprocess"
hoi_start_daemon "$serverd" "$tmp/room.yaml" "$tmp"
http=$(awk '$1 == "http" {print $2}' "$tmp/ready")
ingest=$(awk '$1 == "ingest_tcp" {print $2}' "$tmp/ready")
token_file="$tmp/store/admin.token"
c() { "$ctl" --server "$http" --token-file "$token_file" "$@"; }

# hoi-ctl: list, register from a map, show, register a job and wait for it.
c pairs list | grep -q "^chairs .*config" || fail "pairs list does not show the config pair"
c pairs register same --map "$tmp/same.hoimap" --target-object local_chair | grep -q "^same .*registry" \
  || fail "register from a map"
c --json pairs show same | python3 -c 'import json,sys; p=json.load(sys.stdin); assert p["origin"]=="registry" and len(p["map_sha256"])==64, p'
c pairs register built --spec "$tmp/spec/pair.yaml" --target-object local_chair --wait --timeout 120 \
  > "$tmp/wait.out" 2>"$tmp/wait.err" || fail "jobs wait: $(cat "$tmp/wait.err")"
grep -q "succeeded" "$tmp/wait.out" || fail "the job did not succeed: $(cat "$tmp/wait.out")"
c jobs list | grep -q "^job-1 .*built .*succeeded" || fail "jobs list"
c --json jobs show job-1 | python3 -c 'import json,sys; j=json.load(sys.stdin); assert j["state"]=="SUCCEEDED" and j["pair"]["pair_id"]=="built", j'
[ "$(c pairs list | wc -l)" = 3 ] || fail "three pairs expected"
# A job that fails: exit 3 from --wait, the tool's message shown.
sed 's/a.obj/missing.obj/' "$tmp/spec/pair.yaml" > "$tmp/spec/bad.yaml"
rc=0; c pairs register broken --spec "$tmp/spec/bad.yaml" --wait --timeout 60 >"$tmp/bad.out" 2>&1 || rc=$?
[ "$rc" = 3 ] || fail "a failed job must exit 3, got $rc: $(cat "$tmp/bad.out")"
grep -q "missing.obj" "$tmp/bad.out" || fail "the tool's message is not shown: $(cat "$tmp/bad.out")"

# A performer on the registered pair shows in sessions.
"$rig" --server "$ingest" --motion "$tmp/sit.bvh" --pair same --performer pat --rate 120 >/dev/null
c sessions | grep -q "^pat .*same" || fail "sessions: $(c sessions)"

# RPC errors: exit 1 with the Twirp code; wrong token; unreachable daemon exit 4.
rc=0; c pairs remove chairs 2>"$tmp/err" || rc=$?
[ "$rc" = 1 ] && grep -q "failed_precondition" "$tmp/err" || fail "removing a config pair: rc $rc $(cat "$tmp/err")"
echo "not-the-token-0123456789" > "$tmp/wrong.token"
rc=0; "$ctl" --server "$http" --token-file "$tmp/wrong.token" pairs list 2>"$tmp/err" || rc=$?
[ "$rc" = 1 ] && grep -q "unauthenticated" "$tmp/err" || fail "wrong token: rc $rc $(cat "$tmp/err")"
rc=0; "$ctl" --server 127.0.0.1:1 --token-file "$token_file" pairs list 2>/dev/null || rc=$?
[ "$rc" = 4 ] || fail "unreachable daemon must exit 4, got $rc"
HOI_ADMIN_TOKEN="$(cat "$token_file")" "$ctl" --server "$http" pairs list | grep -q same || fail "HOI_ADMIN_TOKEN"

# Plain curl with JSON, as in the README.
auth="Authorization: Bearer $(cat "$token_file")"
curl -sf -X POST -H "$auth" -H 'Content-Type: application/json' -d '{"pair_id":"same"}' \
  "http://$http/twirp/hoi.v1.Admin/GetPair" | python3 -c 'import json,sys; assert json.load(sys.stdin)["pair_id"]=="same"'
code=$(curl -s -o "$tmp/body" -w '%{http_code}' -X POST -H 'Content-Type: application/json' -d '{}' \
  "http://$http/twirp/hoi.v1.Admin/ListPairs")
[ "$code" = 401 ] && grep -q '"code":"unauthenticated"' "$tmp/body" || fail "curl without a token: $code $(cat "$tmp/body")"
c pairs remove same | grep -q "removed same" || fail "remove"
c pairs remove built >/dev/null
# objects place / clear: the stored placement moves the chair (and its pair), reload keeps it.
c objects place local_chair 0.5 0 -1.25 90 | python3 -c 'import json,sys; r=json.load(sys.stdin); assert r["origin"]=="store" and r["placement"]["x"]==0.5 and r["replaced"]==["chairs"], r'
curl -s "http://$http/v1/room" | python3 -c 'import json,sys; o=json.load(sys.stdin)["objects"][0]; assert o["placement_origin"]=="store" and o["room_from_object"]["position"]==[0.5,0,-1.25], o'
c reload | python3 -c 'import json,sys; r=json.load(sys.stdin); assert r["stored_placements"]==["local_chair"] and not r["errors"], r'
rc=0; c objects place local_chair 0 5 0 0 2>"$tmp/place.err" || rc=$?
[ "$rc" = 1 ] && grep -q "placement.y" "$tmp/place.err" || fail "a placement 5 m up must fail naming placement.y: $rc $(cat "$tmp/place.err")"
c objects clear local_chair | python3 -c 'import json,sys; r=json.load(sys.stdin); assert r["origin"]=="config", r'
rc=0; c objects clear local_chair 2>"$tmp/clear.err" || rc=$?
[ "$rc" = 1 ] && grep -q "not_found" "$tmp/clear.err" || fail "clearing twice must be not_found: $rc $(cat "$tmp/clear.err")"
# reload: nothing changed in room.yaml.
c reload | python3 -c 'import json,sys; r=json.load(sys.stdin); assert not r["added"] and not r["removed"] and not r["errors"], r'
[ "$(c pairs list | wc -l)" = 1 ] || fail "one pair expected after the removals"
hoi_stop_daemon || fail "hoi-serverd did not stop cleanly"
echo "ctl_test: passed"
