#!/usr/bin/env bash
# The main job on the embedded default (README, "The two commands"): builds hoi, starts
# hoi-serverd without a config (the demo room: two template chairs — the remote person's and a
# lower, wider, more reclined local one — whose map the daemon builds into ./store on first
# start), streams a scripted sit-down motion into it with hoi-rig as a capture rig would, and
# receives the retargeted avatar with hoi-sub (as an AR client would), over TCP and WebSocket.
# Prints what arrived, the latency and the viewer's URL (the browser viewer, served by the
# daemon at http://127.0.0.1:7480/). Installs missing Debian and npm packages first.
#
# Then, run from a terminal (stdin and stdout both a TTY, CI unset) or with HOI_DEMO_KEEP=1, the
# daemon stays up with `hoi-rig --loop` replaying the sit-down, so the viewer has something to
# show, until Ctrl-C (or SIGTERM) stops both. Otherwise (CI, a pipe, HOI_DEMO_KEEP=0) it stops
# the daemon and says so. HOI_STORE overrides the store directory.
#
# scripts/demo.sh --bike: the same with a bike pair instead of the chairs: two template bikes
# (the remote person's, and a local one with a 3 cm higher saddle, 4 cm longer reach and 5 cm
# wider bars) mapped by hoi-preprocess build-map into STORE/demo_bike/, a room config written
# there (preset bike), and a scripted ride streamed in.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=chairs
case "${1:-}" in
  "") ;;
  --bike) mode=bike ;;
  *) echo "usage: scripts/demo.sh [--bike]" >&2; exit 2 ;;
esac
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target hoi-serverd hoi-preprocess hoi-rig hoi-sub hoi-retarget hoi-web
bin=build/release
store="$(realpath -m "${HOI_STORE:-store}")"
mkdir -p "$store"
run="$(mktemp -d)"
daemon_pid=""
rig_pid=""
cleanup() {
  for pid in $rig_pid $daemon_pid; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in $rig_pid $daemon_pid; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$run"
}
trap cleanup EXIT
# Background jobs of a script ignore SIGINT, so Ctrl-C reaches only this shell: exit, and the
# EXIT trap stops the daemon and the rig.
trap 'exit 130' INT TERM
# Keep the daemon up? HOI_DEMO_KEEP=1 yes, HOI_DEMO_KEEP=0 no; unset: yes when a person is
# watching (stdin and stdout are a terminal and CI is not set), so CI and pipes never wait.
case "${HOI_DEMO_KEEP:-}" in
  1) keep=1 ;;
  0) keep=0 ;;
  "") if [[ -t 0 && -t 1 && -z "${CI:-}" ]]; then keep=1; else keep=0; fi ;;
  *) echo "HOI_DEMO_KEEP must be 1 or 0 (got '${HOI_DEMO_KEEP}')" >&2; exit 2 ;;
esac

daemon_args=(--store "$store")
pre="$bin/preprocess/hoi-preprocess"
if [[ "$mode" == bike ]]; then
  # The bike room: two template bikes (one triangulation, so build-map maps them directly), a
  # config naming the pair, the ride as the remote person's motion.
  d="$store/demo_bike"
  mkdir -p "$d"
  local_bike=(--saddle-height 0.89 --reach 0.49 --handlebar-width 0.63)
  if [[ ! -s "$d/demo_bikes.hoimap" ]]; then
    echo "== hoi-preprocess: two template bikes and their map (first run only)"
    "$pre" template bike --out "$d/remote_bike.obj" >/dev/null
    "$pre" template bike --out "$d/local_bike.obj" "${local_bike[@]}" >/dev/null
    "$pre" build-map --source "$d/remote_bike.obj" --target "$d/local_bike.obj" --floor \
      --out "$d/demo_bikes.hoimap" --report "$d/demo_bikes_report.json" >/dev/null
  fi
  "$pre" template ride-motion --out "$d/ride_remote.bvh" --seconds 5 >/dev/null
  cat > "$d/room.yaml" <<YAML
# Written by scripts/demo.sh --bike.
room: demo_bike
listen: {ingest_tcp: 127.0.0.1:0, ingest_udp: 127.0.0.1:0, subscribe_tcp: 127.0.0.1:0, http: 127.0.0.1:${HOI_DEMO_HTTP_PORT:-7480}}
store: $store
objects:
  - id: local_bike
    mesh: local_bike.obj
    room_from_object: {position: [0.0, 0.0, 0.0], yaw_deg: 0.0}
pairs:
  - id: demo_bikes
    map: demo_bikes.hoimap
    target_object: local_bike
    source_object: template bike
    preset: bike
YAML
  daemon_args=(--config "$d/room.yaml")
  motion="$d/ride_remote.bvh"
  frames=150
  object=local_bike
  what="the remote person rides (150 frames at 30 Hz)"
  avatar="$d/ride_local_avatar"
  map_line="map: $d/demo_bikes.hoimap  (build report $d/demo_bikes_report.json; room $d/room.yaml)"
else
  motion="$store/demo/sit_remote.bvh"
  frames=150
  object=local_chair
  what="the remote person sits down (150 frames at 30 Hz)"
  avatar="$store/demo/sit_local_avatar"
  map_line="map: $store/demo/demo_chairs.hoimap  (build report $store/demo/demo_chairs_report.json)"
fi

echo "== hoi-serverd (${mode/chairs/embedded demo room}, store $store)"
"$bin/server/hoi-serverd" "${daemon_args[@]}" --ready-file "$run/ready" 2> >(tee "$run/daemon.log" >&2) &
daemon_pid=$!
for _ in $(seq 1 600); do [[ -s "$run/ready" ]] && break; kill -0 "$daemon_pid" 2>/dev/null || { echo "hoi-serverd failed to start" >&2; exit 1; }; sleep 0.1; done
[[ -s "$run/ready" ]] || { echo "hoi-serverd did not become ready" >&2; exit 1; }
ingest=$(awk '$1=="ingest_tcp"{print $2}' "$run/ready")
subscribe=$(awk '$1=="subscribe_tcp"{print $2}' "$run/ready")
http=$(awk '$1=="http"{print $2}' "$run/ready")

if [[ "$mode" == chairs ]]; then
  "$pre" template sit-motion --out "$store/demo/sit_remote.bvh" --seat-height 0.45 >/dev/null
fi
# Latest frame wins: a frame that arrives while the previous one is still being solved replaces
# it, so a loaded machine may deliver a few poses fewer than frames; --idle-exit ends the wait.
"$bin/clients/hoi_sub/hoi-sub" --server "$subscribe" --count "$frames" --idle-exit 3 --stats --quiet \
  --bvh "$avatar.bvh" --record "$avatar.hoirec" > "$run/sub_tcp.json" &
sub_tcp=$!
"$bin/clients/hoi_sub/hoi-sub" --server "ws://$http/v1/stream" --count "$frames" --idle-exit 3 --stats --quiet > "$run/sub_ws.json" &
sub_ws=$!
# Wait until both subscribers are in (the metrics endpoint counts them).
for _ in $(seq 1 100); do
  n=$(curl -s "http://$http/metrics" | awk '$1=="hoi_subscribers"{print $2}')
  [[ "${n:-0}" -ge 2 ]] && break
  sleep 0.05
done
echo "== hoi-rig: $what"
"$bin/clients/hoi_rig/hoi-rig" --server "$ingest" --motion "$motion" --performer remote_person
wait "$sub_tcp" "$sub_ws"
python3 - "$run/sub_tcp.json" "$run/sub_ws.json" "$avatar.hoirec" <<'PY'
import json, sys
for name, path in (("TCP", sys.argv[1]), ("WebSocket", sys.argv[2])):
    m = json.load(open(path))
    print(f"{name:9s} subscriber: {m['poses']} poses at {m['rate_hz']:.1f} Hz, {m['sequence_gaps']} lost; "
          f"end-to-end latency p50 {m['latency_ms']['p50']:.2f} ms, p99 {m['latency_ms']['p99']:.2f} ms "
          f"(daemon p50 {m['server_ms']['p50']:.2f} ms)")
PY
echo "== daemon metrics"
curl -s "http://$http/metrics" | grep -E '^hoi_(frames_in_total|frames_solved_total|poses_out_total|drops_total)' | sed 's/^/  /'
echo "avatar on the $object: $avatar.bvh (BVH), $avatar.hoirec"
echo "$map_line"
viewer_built=0
[[ -f "$bin/server/web/index.html" ]] && viewer_built=1
if [[ "$keep" == 1 ]]; then
  # The viewer keeps showing the avatar: the sit-down replays in a loop until Ctrl-C.
  "$bin/clients/hoi_rig/hoi-rig" --server "$ingest" --motion "$motion" \
    --performer remote_person --loop >"$run/rig_loop.log" 2>&1 &
  rig_pid=$!
  echo "== hoi-serverd keeps running (pid $daemon_pid): $(tr '\n' ' ' < "$run/ready")"
  echo "   hoi-rig --loop replays the motion (pid $rig_pid)"
  if [[ "$viewer_built" == 1 ]]; then
    echo "viewer: http://$http/  (the $object and the avatar; GET /v1/room, /v1/objects/$object/mesh)"
  else
    echo "viewer: not built (scripts/setup.sh runs npm ci; then cmake --build --preset release --target hoi-web)"
  fi
  echo "Press Ctrl-C to stop the daemon and the rig."
  # Returns when the daemon exits on its own, or is interrupted by Ctrl-C (the INT trap exits).
  wait "$daemon_pid" || true
  daemon_pid=""
  echo "hoi-serverd exited; see its log above" >&2
  exit 1
fi
# Not kept: stop the daemon now, and say so, so nobody opens a URL that no longer answers.
kill -TERM "$daemon_pid" 2>/dev/null || true
wait "$daemon_pid" 2>/dev/null || true
daemon_pid=""
echo "== hoi-serverd stopped (no terminal, CI, or HOI_DEMO_KEEP=0): http://$http/ no longer answers."
if [[ "$viewer_built" == 1 ]]; then
  echo "To watch the avatar in the viewer, run HOI_DEMO_KEEP=1 scripts/demo.sh${1:+ $1} (the daemon stays"
  echo "up with the motion replaying until Ctrl-C) and open http://$http/"
else
  echo "viewer: not built (scripts/setup.sh runs npm ci; then cmake --build --preset release --target hoi-web)"
fi
