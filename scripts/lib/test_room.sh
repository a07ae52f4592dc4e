# Sourced by bench/load.sh and tests/pyclient/python_client_test.sh: the demo room's assets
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
