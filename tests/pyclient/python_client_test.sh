#!/usr/bin/env bash
# ctest server.python_client: the real hoi-serverd against an independent Python client
# (python_client.py: Debian's python3-protobuf, modules generated here by protoc from
# proto/hoi/v1/stream.proto, its own varint framing).
#   python_client_test.sh HOI_SERVERD HOI_PREPROCESS
# Everything lives in a temp dir: a two-chair map built with hoi-preprocess, a room.yaml with
# port 0 on every listener; the ports come from the daemon's --ready-file. The client ends
# by sending the daemon SIGTERM; it must exit 0. The daemon is killed on any early exit.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
serverd="${1:?usage: python_client_test.sh HOI_SERVERD HOI_PREPROCESS}"
preprocess="${2:-${HOI_PREPROCESS:-}}"
# The given hoi-preprocess may not be built in this tree; fall back to HOI_PREPROCESS or a
# sibling build.
if [ ! -x "$preprocess" ]; then
  for p in "${HOI_PREPROCESS:-}" "$repo"/build/*/preprocess/hoi-preprocess; do
    if [ -n "$p" ] && [ -x "$p" ]; then preprocess="$p"; break; fi
  done
fi
[ -x "$serverd" ] || { echo "python_client_test: no hoi-serverd at '$serverd'" >&2; exit 1; }
[ -x "$preprocess" ] || { echo "python_client_test: no hoi-preprocess (build it or set HOI_PREPROCESS)" >&2; exit 1; }
command -v protoc >/dev/null || { echo "python_client_test: protoc missing (scripts/setup.sh)" >&2; exit 1; }

# Debian's python3-protobuf lives in /usr/lib/python3/dist-packages: prefer the system python.
python=""
for p in /usr/bin/python3 "$(command -v python3 || true)"; do
  if [ -n "$p" ] && [ -x "$p" ] && "$p" -c 'import google.protobuf' 2>/dev/null; then python="$p"; break; fi
done
[ -n "$python" ] || { echo "python_client_test: no python3 with google.protobuf (apt-get install python3-protobuf; scripts/setup.sh)" >&2; exit 1; }

tmp="$(mktemp -d "${TMPDIR:-/tmp}/hoi-pyclient.XXXXXX")"
daemon_pid=""
cleanup() {
  local rc=$?
  if [ -n "$daemon_pid" ] && kill -0 "$daemon_pid" 2>/dev/null; then
    kill -TERM "$daemon_pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$daemon_pid" 2>/dev/null || true
  fi
  if [ "$rc" -ne 0 ] && [ -f "$tmp/daemon.log" ]; then
    echo "--- daemon log (last 40 lines) ---" >&2
    tail -n 40 "$tmp/daemon.log" >&2
  fi
  rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT

# Generated code goes to the temp dir only.
mkdir -p "$tmp/pb"
protoc --proto_path="$repo/proto" --python_out="$tmp/pb" "$repo/proto/hoi/v1/stream.proto"

# The demo room's chairs and map, every listener on a kernel-chosen port.
. "$repo/scripts/lib/test_room.sh"
hoi_test_room "$tmp" "$preprocess" pyclient
cat >>"$tmp/room.yaml" <<EOF
threads: {io: 1, workers: 2}
limits:
  idle_timeout_s: 30
EOF

"$serverd" --config "$tmp/room.yaml" --ready-file "$tmp/ready" >"$tmp/daemon.log" 2>&1 &
daemon_pid=$!

# Wait for the ready file (written atomically once every listener is up), with a deadline.
deadline=$((SECONDS + 30))
until [ -s "$tmp/ready" ]; do
  if ! kill -0 "$daemon_pid" 2>/dev/null; then
    wait "$daemon_pid" && rc=0 || rc=$?
    echo "python_client_test: hoi-serverd exited ($rc) before it was ready" >&2
    exit 1
  fi
  if [ "$SECONDS" -ge "$deadline" ]; then echo "python_client_test: hoi-serverd not ready after 30 s" >&2; exit 1; fi
  sleep 0.05
done
cat "$tmp/ready"

rc=0
# The client ends by sending the daemon SIGTERM (it checks what connected clients are told).
timeout 45 "$python" "$here/python_client.py" --pb-dir "$tmp/pb" --ready-file "$tmp/ready" \
  --daemon-pid "$daemon_pid" || rc=$?
if [ "$rc" -ne 0 ]; then
  echo "python_client_test: python client failed ($rc)" >&2
  exit 1
fi

# The daemon must have survived everything before that, and now stops cleanly.
deadline=$((SECONDS + 10))
while kill -0 "$daemon_pid" 2>/dev/null && [ "$SECONDS" -lt "$deadline" ]; do sleep 0.05; done
if kill -0 "$daemon_pid" 2>/dev/null; then
  echo "python_client_test: hoi-serverd did not stop within 10 s of SIGTERM" >&2
  exit 1
fi
wait "$daemon_pid" && rc=0 || rc=$?
daemon_pid=""
if [ "$rc" -ne 0 ]; then echo "python_client_test: hoi-serverd exited $rc on SIGTERM" >&2; exit 1; fi
echo "python_client_test: passed"
