#!/usr/bin/env bash
# Admin RPC benchmark (issue 5): the latency of the operator's calls against a real daemon on
# loopback, measured with curl's own timer (connect + request + reply, one connection per
# call, as hoi-ctl does), and the time a background job takes from RegisterPair to a served
# pair. Prints median and p99 per call. Not a test: numbers depend on the machine.
#
#   bench/admin.sh            N=200 ListPairs/GetPair, 40 RegisterPair+RemovePair, 3 jobs
#   N=1000 JOBS=5 bench/admin.sh
# Binaries: BUILD_DIR (build/release), or HOI_SERVERD / HOI_PREPROCESS.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
N="${N:-200}"
REG="${REG:-40}"
JOBS="${JOBS:-3}"
BUILD_DIR="${BUILD_DIR:-$repo/build/release}"
HOI_SERVERD="${HOI_SERVERD:-$BUILD_DIR/server/hoi-serverd}"
HOI_PREPROCESS="${HOI_PREPROCESS:-$BUILD_DIR/preprocess/hoi-preprocess}"
for b in "$HOI_SERVERD" "$HOI_PREPROCESS"; do [ -x "$b" ] || { echo "admin.sh: $b is not built" >&2; exit 1; }; done
command -v curl >/dev/null || { echo "admin.sh: curl missing" >&2; exit 1; }

tmp="$(mktemp -d "${TMPDIR:-/tmp}/hoi-admin-bench.XXXXXX")"
. "$repo/scripts/lib/test_room.sh"
trap 'hoi_stop_daemon || true; rm -rf "$tmp"' EXIT
hoi_test_room "$tmp" "$HOI_PREPROCESS" bench
hoi_quick_pair_spec "$tmp/spec" "$HOI_PREPROCESS"
hoi_start_daemon "$HOI_SERVERD" "$tmp/room.yaml" "$tmp"
http=$(awk '$1 == "http" {print $2}' "$tmp/ready")
auth="Authorization: Bearer $(cat "$tmp/store/admin.token")"

# call METHOD JSON -> prints curl's time_total (s); fails on a non-200 reply.
call() {
  curl -s -o "$tmp/reply" -w '%{http_code} %{time_total}\n' -X POST -H "$auth" -H 'Content-Type: application/json' \
    -d "$2" "http://$http/twirp/hoi.v1.Admin/$1" | {
    read -r code t
    [ "$code" = 200 ] || { echo "admin.sh: $1 answered $code: $(cat "$tmp/reply")" >&2; exit 1; }
    echo "$t"
  }
}
# stats NAME < seconds-per-line -> "NAME: n, median, p99 (ms)"
stats() {
  sort -g | awk -v name="$1" '{v[NR] = $1 * 1000} END {
    if (NR == 0) { print name ": no samples"; exit }
    m = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
    p = v[int(NR * 0.99 + 0.999)]; if (p == "") p = v[NR]
    printf "%-28s n=%-5d median %8.2f ms   p99 %8.2f ms   max %8.2f ms\n", name, NR, m, p, v[NR] }'
}

for _ in $(seq "$N"); do call ListPairs '{}'; done | stats "ListPairs"
for _ in $(seq "$N"); do call GetPair '{"pair_id":"chairs"}'; done | stats "GetPair"
for _ in $(seq "$N"); do call ListSessions '{}'; done | stats "ListSessions"
: >"$tmp/reg"; : >"$tmp/rem"
for i in $(seq "$REG"); do
  call RegisterPair "{\"pair_id\":\"b$i\",\"map_path\":\"$tmp/chairs.hoimap\",\"target_object\":\"local_chair\"}" >>"$tmp/reg"
  call RemovePair "{\"pair_id\":\"b$i\"}" >>"$tmp/rem"
done
stats "RegisterPair (map_path)" <"$tmp/reg"
stats "RemovePair" <"$tmp/rem"
map_bytes=$(stat -c %s "$tmp/chairs.hoimap")
echo "  (the map: $map_bytes bytes, read, validated, hashed and stored per registration)"

# Jobs: RegisterPair from the spec until the pair is served (polling GetJob every 20 ms).
: >"$tmp/jobs"
for i in $(seq "$JOBS"); do
  start=$(date +%s.%N)
  call RegisterPair "{\"pair_id\":\"job$i\",\"spec_path\":\"$tmp/spec/pair.yaml\"}" >/dev/null
  id=$(sed 's/.*"job_id":"\([^"]*\)".*/\1/' "$tmp/reply")
  while :; do
    call GetJob "{\"job_id\":\"$id\"}" >/dev/null
    state=$(sed 's/.*"state":"\([A-Z]*\)".*/\1/' "$tmp/reply")
    case "$state" in SUCCEEDED) break ;; FAILED|CANCELLED) echo "admin.sh: $id $state: $(cat "$tmp/reply")" >&2; exit 1 ;; esac
    sleep 0.02
  done
  echo "$(date +%s.%N) $start" | awk '{print $1 - $2}' >>"$tmp/jobs"
done
stats "job: spec -> served pair" <"$tmp/jobs"
echo "  (two template chairs at resolution 24 / 400 vertices; hoi-preprocess pair at nice 10)"
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
