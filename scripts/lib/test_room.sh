# Sourced by bench/load.sh, bench/admin.sh and the tests/pyclient scripts: the demo room's assets
# (the template chair and a lower, wider, reclined one, and their map) and a room.yaml with
# every listener on a kernel-chosen port. Callers append their own `threads:`/`limits:`.
#   hoi_test_room DIR PREPROCESS ROOM_ID   -> DIR/{remote_chair,local_chair}.obj, chairs.hoimap, room.yaml
hoi_test_room() {
  local dir="$1" preprocess="$2" room="$3"
  "$preprocess" template chair --out "$dir/remote_chair.obj" >/dev/null
  "$preprocess" template chair --out "$dir/local_chair.obj" --seat-height 0.38 --seat-width 0.56 \
    --back-angle 0.3 >/dev/null
  "$preprocess" build-map --source "$dir/remote_chair.obj" --target "$dir/local_chair.obj" --floor \
    --out "$dir/chairs.hoimap" >/dev/null
  cat >"$dir/room.yaml" <<YAML
room: $room
listen:
  ingest_tcp: 127.0.0.1:0
  ingest_udp: 127.0.0.1:0
  subscribe_tcp: 127.0.0.1:0
  http: 127.0.0.1:0
store: store
objects:
  - id: local_chair
    mesh: local_chair.obj
pairs:
  - id: chairs
    map: chairs.hoimap
    target_object: local_chair
    source_object: template chair (seat 0.45 m)
    preset: chair
YAML
}

# A pair spec of two copies of the template chair at coarse settings (a job of a few seconds):
# DIR/a.obj, DIR/b.obj and DIR/pair.yaml with absolute mesh paths.
#   hoi_quick_pair_spec DIR PREPROCESS
hoi_quick_pair_spec() {
  local dir="$1" preprocess="$2"
  mkdir -p "$dir"
  "$preprocess" template chair --out "$dir/a.obj" --resolution 1 >/dev/null
  cp "$dir/a.obj" "$dir/b.obj"
  # 4 cm voxels (fast) leave the seats about 2 cm from the raw chairs: the fidelity bound
  # follows the coarse voxels.
  cat >"$dir/pair.yaml" <<YAML
version: 1
source: {mesh: $dir/a.obj, units: 1, up: y}
target: {mesh: $dir/b.obj, units: 1, up: y}
floor: true
clean: {resolution: 24, target_vertices: 400}
max_contact_p95_m: 0.04
map: {quality: 1.6, untangle_time_limit_s: 20}
YAML
}

# Starts hoi-serverd on CONFIG in the background and waits (30 s at most) for its ready file
# DIR/ready; sets HOI_DAEMON_PID. Its output goes to DIR/daemon.log.
#   hoi_start_daemon SERVERD CONFIG DIR
hoi_start_daemon() {
  local serverd="$1" config="$2" dir="$3"
  rm -f "$dir/ready"
  "$serverd" --config "$config" --ready-file "$dir/ready" >"$dir/daemon.log" 2>&1 &
  HOI_DAEMON_PID=$!
  local deadline=$((SECONDS + 30))
  until [ -s "$dir/ready" ]; do
    if ! kill -0 "$HOI_DAEMON_PID" 2>/dev/null; then
      echo "hoi-serverd exited before it was ready:" >&2
      tail -n 20 "$dir/daemon.log" >&2
      HOI_DAEMON_PID=""
      return 1
    fi
    if [ "$SECONDS" -ge "$deadline" ]; then echo "hoi-serverd not ready after 30 s" >&2; return 1; fi
    sleep 0.05
  done
}

# SIGTERM, then SIGKILL after 5 s; returns the daemon's exit code (0 for a clean stop).
hoi_stop_daemon() {
  [ -n "${HOI_DAEMON_PID:-}" ] || return 0
  local pid="$HOI_DAEMON_PID" rc=0
  HOI_DAEMON_PID=""
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" || rc=$?
  return "$rc"
}
