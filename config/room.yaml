# room.yaml — the reference configuration of hoi-serverd, every field with its default.
# Relative paths resolve against this file's directory. Unknown keys are errors.
# Check a config without starting: hoi-serverd --config room.yaml --check

# The room's id ([A-Za-z0-9_.-], 1-64 characters). Subscribers may name it in Subscribe.room.
room: lab                       # default: room

# Listening endpoints, HOST:PORT (IPv6 as [::1]:PORT). Port 0 lets the kernel pick (see
# --ready-file). An empty string disables the listener. Defaults are loopback-only.
listen:
  ingest_tcp: 127.0.0.1:7400    # rigs: Hello + SkeletonFrames over TCP
  ingest_udp: 127.0.0.1:7401    # rigs: SkeletonFrames over UDP, with the Welcome's token
  subscribe_tcp: 127.0.0.1:7402 # AR clients: Hello + Subscribe, then poses
  http: 127.0.0.1:7480          # /healthz, /readyz, /metrics, WebSocket /v1/stream, the viewer

# The browser viewer (README "Viewer"), served on the `listen.http` endpoint at `/` together
# with GET /v1/room and /v1/objects/{id}/mesh. Files are read once at start.
http:
  web_root: ""                  # the built viewer (clients/web); "" = web/ next to hoi-serverd
                                # (the build puts it there: build/<preset>/server/web)

# The store directory (maps, registry; created if missing).
store: ../store                 # default: store

log:
  level: info                   # trace | debug | info | warn | error | off
  file: ""                      # a rotating log file besides stderr (reopened on SIGHUP)
  max_file_bytes: 10485760      # rotate at this size
  max_files: 5                  # rotated files kept

threads:
  io: 1                         # I/O threads (sockets, framing, fan-out)
  workers: 0                    # retarget solver threads; 0 = one per core

# The room's local objects: what the avatars interact with here.
objects:
  - id: local_chair
    mesh: ../store/demo/local_chair.obj   # optional: the surface, for viewers
    room_from_object:                      # where it stands in the room (on the floor)
      position: [0.0, 0.0, 0.0]            # metres
      yaw_deg: 0.0                         # turn about +Y, degrees

# Object pairs: a source object at the remote site, a local target object, and their map.
pairs:
  - id: demo_chairs
    map: ../store/demo/demo_chairs.hoimap  # required: made by hoi-preprocess build-map or pair
    target_object: local_chair             # an id from objects (its placement is used)
    source_object: template chair          # free text: the object at the remote site
    capture_from_source:                   # where the source object stands in the capture frame
      position: [0.0, 0.0, 0.0]
      yaw_deg: 0.0
    preset: chair                          # energy weights: chair | bike | hand-glass
    follow: 1.0                            # w of Eq. 2 in (0, 1]; 1 = no follower lag
    contact_distance_m: 0.12               # a joint this close to the object is in contact
    smoothness: follow-person              # follow-person | paper (Eq. 6 as published)
    latest_frame_wins: true                # false: solve every frame in order (bounded queue)

# Which pair drives which performer. A rig may also name the pair in Hello.pair_id; with one
# pair in the room, every performer uses it.
performers:
  - name: alice
    pair: demo_chairs

limits:
  max_connections: 256          # per listener; more are refused with an Error
  max_message_bytes: 65536      # TCP and WebSocket messages, HTTP bodies
  idle_timeout_s: 30            # a client silent this long is closed (send Heartbeats)
  subscriber_queue: 64          # poses queued per subscriber before the oldest drops
  performer_linger_s: 60        # a rig that reconnects within this resumes its performer
  frame_queue: 256              # frames queued per performer when latest_frame_wins is false
  max_performers: 64            # performers per room
  send_buffer_bytes: 0          # SO_SNDBUF of subscriber sockets; 0 = kernel autotuning
  max_connections_per_address: 32  # per listener and source address; 0 = no limit
  max_frame_rate_hz: 240        # frames/s per performer (1 s burst); more are dropped; 0 = off

# Access control. Tokens live in files (one line each), are compared in constant time and
# never logged. Without admin_token_file the daemon makes STORE/admin.token (mode 0600) on
# first start and logs its path; the admin RPC never runs open.
auth:
  admin_token_file: ""          # admin RPC (POST /twirp/hoi.v1.Admin/*)
  rig_token_file: ""            # Hello as rig (TCP, WebSocket); UDP needs the Welcome's token
  subscriber_token_file: ""     # Hello as subscriber (TCP, WebSocket)
  allow_open: false             # empty rig/subscriber tokens are refused unless every listener
                                # is on loopback; true allows open access on any address

# Background jobs of the admin RPC (RegisterPair from a pair spec): hoi-preprocess pair runs
# as a child process, one job at a time.
jobs:
  preprocess: ""                # the hoi-preprocess binary; empty: next to hoi-serverd
  time_limit_s: 900             # a job running longer is killed and fails
  nice: 10                      # the child's niceness: serving poses comes first
  max_queued: 8                 # jobs waiting behind the running one

# TLS (Asio + OpenSSL, TLS 1.2 and newer) on the TCP stream listeners and the HTTP port
# (HTTPS, wss://). Off without cert_file. Clients: hoi-rig/hoi-sub --server tls://HOST:PORT
# [--tls-ca ca.pem], curl --cacert ca.pem https://HOST:PORT/...
tls:
  cert_file: ""                 # PEM certificate chain
  key_file: ""                  # PEM private key (keep it 0600)
  listeners: [ingest_tcp, subscribe_tcp, http]   # which listeners speak TLS

# VMC (the avatar apps' protocol: OSC over UDP, Unity's bone names and frame). Both are off
# unless given. README "Connect VSeeFace / Warudo / a VMC capture app" walks through a setup.
#
# inputs.vmc: a listener for VMC senders (capture apps). VMC has no authentication, so only the
# listed sources are accepted (by IP address, and by source port when given); the rest are
# dropped and counted (hoi_drops_total{reason="vmc_unknown_source"}). Each sender is a
# performer, assigned to a pair as a rig is (`performers` above, else the room's only pair).
# A restart applies changes.
# inputs:
#   vmc:
#     host: 127.0.0.1           # an IP address; 0.0.0.0 for every interface
#     port: 39540               # VMC's customary performer port (0: the kernel picks)
#     performers:
#       - name: phone           # the performer it drives
#         address: 192.168.1.20 # the sender's IP address (required)
#         port: 39539           # its source port; absent: any
#
# outputs.vmc: receivers that get a performer's avatar, one VMC bundle per pose (root, every
# humanoid bone, OK, time). UDP, fire and forget: a missing receiver costs nothing but a counted
# send error. ReloadConfig applies changes while serving.
# outputs:
#   vmc:
#     - host: 127.0.0.1         # the receiver's IP address (required)
#       port: 39539             # VMC's customary receiver port
#       performer: remote_person  # whose avatar (required)
