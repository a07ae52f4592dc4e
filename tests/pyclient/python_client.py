#!/usr/bin/env python3
"""An independent client of hoi-serverd: speaks proto/hoi/v1/stream.proto with Debian's
python3-protobuf and its own varint-delimited TCP framing (none of our C++ code).

    python3 python_client.py --pb-dir DIR --ready-file READY [--performer NAME] [--frames N]

DIR holds the modules `protoc --python_out=DIR proto/hoi/v1/stream.proto` generates
(hoi/v1/stream_pb2.py); READY is the daemon's --ready-file (`ROLE HOST:PORT` per line).

It checks, against a live daemon whose room serves exactly one pair:
  * rig: Hello (an SMPL-22 skeleton of its own, joint_map "smpl") -> Welcome (token, UDP port);
    N frames over TCP at ~60 Hz; a few more over UDP with the Welcome's token;
  * subscriber: Hello -> Welcome, Subscribe -> PerformerInfo (our skeleton back) then
    AvatarPoses: field sizes, increasing source sequences, finite values, unit quaternions,
    capture times echoed, server times ordered, contact bitmask within the 22 SMPL roles;
    the last frame sent is the last pose received (latest-frame-wins never skips the newest);
  * a late subscriber gets the PerformerInfo and the latest pose at once;
  * Heartbeat is answered;
  * an unknown major version gets Error UNSUPPORTED_VERSION (fatal) and the connection closes;
  * a UDP datagram with a forged token is dropped and counted
    (hoi_drops_total{reason="unknown_token"} on GET /metrics) and never becomes a pose;
  * a reconnecting rig resumes its performer (Welcome.resumed) and its poses keep flowing;
  * with --daemon-pid: on SIGTERM, connected clients get Error UNAVAILABLE and a close.
Exit status 0 when every check passes; failures are listed on stderr.
"""

import argparse
import math
import os
import re
import signal
import socket
import struct
import sys
import time
import urllib.request

MAX_MESSAGE = 1 << 20  # our own limit on what we accept from the daemon

SMPL_NAMES = [
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
    "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck", "left_collar",
    "right_collar", "head", "left_shoulder", "right_shoulder", "left_elbow", "right_elbow",
    "left_wrist", "right_wrist"]
SMPL_PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19]
# Our own person: a 1.68 m adult in T-pose (+Y up, +Z forward, +X to the body's left), metres.
# Deliberately not the numbers of core/body's smpl_skeleton().
SMPL_OFFSETS = [
    (0.0, 0.90, 0.0), (0.085, -0.065, 0.0), (-0.085, -0.065, 0.0), (0.0, 0.10, -0.015),
    (0.0, -0.385, 0.0), (0.0, -0.385, 0.0), (0.0, 0.125, 0.01), (0.0, -0.395, -0.025),
    (0.0, -0.395, -0.025), (0.0, 0.055, 0.02), (0.0, -0.055, 0.125), (0.0, -0.055, 0.125),
    (0.0, 0.21, -0.02), (0.065, 0.115, -0.01), (-0.065, 0.115, -0.01), (0.0, 0.085, 0.035),
    (0.115, 0.04, -0.01), (-0.115, 0.04, -0.01), (0.25, 0.0, -0.02), (-0.25, 0.0, -0.02),
    (0.24, 0.0, 0.0), (-0.24, 0.0, 0.0)]
NUM_JOINTS = len(SMPL_NAMES)

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL: " + what, file=sys.stderr)
    return cond


def log(msg):
    print("python_client: " + msg, file=sys.stderr, flush=True)


# --- framing -------------------------------------------------------------------------------

def encode_varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


class Connection:
    """One TCP connection carrying varint-length-delimited Envelopes."""

    def __init__(self, pb, host, port, timeout=5.0):
        self.pb = pb
        self.sock = socket.create_connection((host, port), timeout=timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.buf = bytearray()
        self.eof = False

    def send(self, envelope):
        body = envelope.SerializeToString()
        self.sock.sendall(encode_varint(len(body)) + body)

    def _fill(self, deadline):
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return False
        self.sock.settimeout(remaining)
        try:
            chunk = self.sock.recv(65536)
        except socket.timeout:
            return False
        except ConnectionResetError:
            chunk = b""
        if not chunk:
            self.eof = True
            return False
        self.buf += chunk
        return True

    def _try_parse(self):
        """(size, header_len) if a whole varint header is buffered, else None."""
        size = 0
        for i in range(min(len(self.buf), 10)):
            b = self.buf[i]
            size |= (b & 0x7F) << (7 * i)
            if not b & 0x80:
                return size, i + 1
        if len(self.buf) >= 10:
            raise ValueError("varint length prefix longer than 10 bytes")
        return None

    def receive(self, timeout):
        """The next Envelope, or None on timeout or end of stream (see .eof)."""
        deadline = time.monotonic() + timeout
        while True:
            head = self._try_parse()
            if head is not None:
                size, n = head
                if size > MAX_MESSAGE:
                    raise ValueError("daemon sent a %d-byte message" % size)
                if len(self.buf) >= n + size:
                    body = bytes(self.buf[n:n + size])
                    del self.buf[:n + size]
                    env = self.pb.Envelope()
                    env.ParseFromString(body)
                    return env
            if self.eof or not self._fill(deadline):
                return None

    def wait_closed(self, timeout):
        """True if the peer closes within timeout (anything still arriving is discarded)."""
        deadline = time.monotonic() + timeout
        while not self.eof:
            if not self._fill(deadline) and not self.eof:
                return False
            self.buf.clear()
        return True

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass


# --- helpers -------------------------------------------------------------------------------

def now_us():
    # CLOCK_MONOTONIC, the daemon's and hoi-sub's steady clock on Linux.
    return time.monotonic_ns() // 1000


def read_ready(path):
    roles = {}
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 2:
                host, _, port = parts[1].rpartition(":")
                roles[parts[0]] = (host.strip("[]"), int(port))
    return roles


def metrics(http):
    with urllib.request.urlopen("http://%s:%d/metrics" % http, timeout=5) as r:
        text = r.read().decode()
    values = {}
    for line in text.splitlines():
        if line.startswith("#") or not line.strip():
            continue
        m = re.match(r'^([A-Za-z_:][A-Za-z0-9_:]*(?:\{[^}]*\})?)\s+(\S+)$', line)
        if m:
            values[m.group(1)] = float(m.group(2))
    return values


def quat_about(axis, angle):
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def hello(pb, role, performer="", skeleton=False, major=1):
    env = pb.Envelope()
    h = env.hello
    h.version.major = major
    h.version.minor = 0
    h.role = role
    h.client_name = "python-client"
    if performer:
        h.performer = performer
    if skeleton:
        s = h.skeleton
        s.names.extend(SMPL_NAMES)
        s.parents.extend(SMPL_PARENTS)
        for o in SMPL_OFFSETS:
            s.offsets_m.extend(o)
        s.joint_map = "smpl"
    return env


def make_frame(pb, seq, t):
    """A person standing 0.9 m in front of the chair, swaying: unit quaternions."""
    env = pb.Envelope()
    f = env.frame
    f.sequence = seq
    f.capture_time_us = now_us()
    f.root_position_m.extend([0.05 * math.sin(t), 0.90, 0.9])
    for j in range(NUM_JOINTS):
        if j == 0:
            q = quat_about((0, 1, 0), 0.2 * math.sin(t))
        elif SMPL_NAMES[j] in ("left_knee", "right_knee"):
            q = quat_about((1, 0, 0), 0.3 + 0.2 * math.sin(t))
        elif SMPL_NAMES[j] in ("left_shoulder", "left_elbow"):
            q = quat_about((0, 0, 1), -0.6 + 0.1 * math.cos(t))
        elif SMPL_NAMES[j] in ("right_shoulder", "right_elbow"):
            q = quat_about((0, 0, 1), 0.6 - 0.1 * math.cos(t))
        else:
            q = (0.0, 0.0, 0.0, 1.0)
        f.local_rotations.extend(q)
    return env


def expect_welcome(conn, what):
    env = conn.receive(5.0)
    if not check(env is not None and env.WhichOneof("body") == "welcome",
                 "%s: expected a Welcome, got %s" % (what, None if env is None else env)):
        return None
    check(env.welcome.version.major == 1, "%s: Welcome.version.major is %d" % (what, env.welcome.version.major))
    check(env.welcome.server_time_us > 0, "%s: Welcome.server_time_us is not set" % what)
    return env.welcome


def finite(values):
    return all(math.isfinite(v) for v in values)


def check_pose(p, name, sent, what):
    ok = True
    ok &= check(p.performer == name, "%s: pose.performer '%s'" % (what, p.performer))
    ok &= check(p.pair_id != "", "%s: pose.pair_id is empty" % what)
    ok &= check(len(p.root_position_m) == 3, "%s: %d root values" % (what, len(p.root_position_m)))
    ok &= check(len(p.local_rotations) == 4 * NUM_JOINTS, "%s: %d rotation values" % (what, len(p.local_rotations)))
    ok &= check(len(p.joint_positions_m) == 3 * NUM_JOINTS,
                "%s: %d joint position values" % (what, len(p.joint_positions_m)))
    ok &= check(finite(p.root_position_m) and finite(p.local_rotations) and finite(p.joint_positions_m)
                and math.isfinite(p.solve_time_us), "%s: non-finite values" % what)
    for j in range(len(p.local_rotations) // 4):
        q = p.local_rotations[4 * j:4 * j + 4]
        n = math.sqrt(sum(v * v for v in q))
        if not check(abs(n - 1) < 1e-3, "%s: rotation of joint %d has norm %g" % (what, j, n)):
            ok = False
            break
    # Joint 0 is the root: its world position is the root position.
    if len(p.joint_positions_m) >= 3 and len(p.root_position_m) == 3:
        d = max(abs(p.joint_positions_m[k] - p.root_position_m[k]) for k in range(3))
        ok &= check(d < 1e-3, "%s: joint 0 is %g m from the root position" % (what, d))
    # Positions in the room: within a few metres of the chair, head above the floor-ish.
    ok &= check(all(abs(v) < 10 for v in p.joint_positions_m), "%s: joint positions beyond 10 m" % what)
    ok &= check(isinstance(p.contact_roles, int) and 0 <= p.contact_roles < (1 << 22),
                "%s: contact_roles %r is not a 22-bit role mask" % (what, p.contact_roles))
    ok &= check(isinstance(p.solved, bool), "%s: solved is not a bool" % what)
    ok &= check(p.solve_time_us >= 0, "%s: solve_time_us %g" % (what, p.solve_time_us))
    ok &= check(p.server_receive_time_us > 0 and p.server_send_time_us >= p.server_receive_time_us,
                "%s: server times receive %d send %d" % (what, p.server_receive_time_us, p.server_send_time_us))
    if p.source_sequence in sent:
        ok &= check(p.capture_time_us == sent[p.source_sequence],
                    "%s: capture_time_us %d, we sent %d for sequence %d" %
                    (what, p.capture_time_us, sent[p.source_sequence], p.source_sequence))
        ok &= check(p.server_receive_time_us >= p.capture_time_us,
                    "%s: received by the server (%d) before captured (%d)" %
                    (what, p.server_receive_time_us, p.capture_time_us))
    else:
        ok &= check(False, "%s: source_sequence %d was never sent with a valid token" % (what, p.source_sequence))
    return ok


def check_info(env, name, what):
    if not check(env is not None and env.WhichOneof("body") == "performer_info",
                 "%s: expected a PerformerInfo first, got %s" % (what, None if env is None else env.WhichOneof("body"))):
        return None
    info = env.performer_info
    check(info.performer == name, "%s: PerformerInfo.performer '%s'" % (what, info.performer))
    check(info.active, "%s: PerformerInfo.active is false" % what)
    check(info.pair_id != "", "%s: PerformerInfo.pair_id is empty" % what)
    s = info.skeleton
    check(list(s.names) == SMPL_NAMES, "%s: skeleton names %s" % (what, list(s.names)))
    check(list(s.parents) == SMPL_PARENTS, "%s: skeleton parents %s" % (what, list(s.parents)))
    check(len(s.offsets_m) == 3 * NUM_JOINTS, "%s: %d offset values" % (what, len(s.offsets_m)))
    if len(s.offsets_m) == 3 * NUM_JOINTS:
        err = max(abs(s.offsets_m[3 * j + k] - SMPL_OFFSETS[j][k]) for j in range(NUM_JOINTS) for k in range(3))
        check(err < 1e-5, "%s: skeleton offsets differ from ours by %g m" % (what, err))
    return info


def wait_metric(http, key, at_least, timeout):
    deadline = time.monotonic() + timeout
    value = None
    while time.monotonic() < deadline:
        value = metrics(http).get(key, 0)
        if value >= at_least:
            return value
        time.sleep(0.05)
    return value


# --- the checks ----------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pb-dir", required=True)
    ap.add_argument("--ready-file", required=True)
    ap.add_argument("--performer", default="py_rig")
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--udp-frames", type=int, default=10)
    ap.add_argument("--rate", type=float, default=60.0)
    ap.add_argument("--daemon-pid", type=int, default=0,
                    help="at the end, SIGTERM this daemon and check that clients are told and closed")
    args = ap.parse_args()
    sys.path.insert(0, args.pb_dir)
    from hoi.v1 import stream_pb2 as pb  # generated at test time

    ends = read_ready(args.ready_file)
    for role in ("ingest_tcp", "ingest_udp", "subscribe_tcp", "http"):
        if not check(role in ends, "ready file lacks '%s'" % role):
            return 1
    http = ends["http"]
    name = args.performer
    m0 = metrics(http)

    # Subscriber first, so it sees the performer join.
    sub = Connection(pb, *ends["subscribe_tcp"])
    sub.send(hello(pb, pb.ROLE_SUBSCRIBER))
    expect_welcome(sub, "subscriber")
    env = pb.Envelope()
    env.subscribe.performers.append(name)
    sub.send(env)
    # Heartbeat echo on the subscriber connection; once it is answered the Subscribe (sent
    # before it on the same connection) is in effect, so no pose of the rig can be missed.
    env = pb.Envelope()
    env.heartbeat.time_us = now_us()
    sub.send(env)
    got = sub.receive(5.0)
    check(got is not None and got.WhichOneof("body") == "heartbeat" and got.heartbeat.time_us > 0,
          "subscriber: Heartbeat not answered (got %s)" % (None if got is None else got.WhichOneof("body")))

    rig = Connection(pb, *ends["ingest_tcp"])
    rig.send(hello(pb, pb.ROLE_RIG, performer=name, skeleton=True))
    welcome = expect_welcome(rig, "rig")
    if welcome is None:
        return 1
    # The protocol only says bytes; anything shorter than 8 would be guessable.
    check(len(welcome.session_token) >= 8, "rig: session token of %d bytes" % len(welcome.session_token))
    check(welcome.udp_port == ends["ingest_udp"][1],
          "rig: Welcome.udp_port %d, ready file says %d" % (welcome.udp_port, ends["ingest_udp"][1]))
    check(welcome.pair_id != "", "rig: Welcome.pair_id is empty")
    check(not welcome.resumed, "rig: a new performer was reported as resumed")
    log("rig welcomed: room '%s', pair '%s', UDP port %d" % (welcome.room, welcome.pair_id, welcome.udp_port))

    # Frames over TCP at the given rate, reading the subscriber as we go.
    sent = {}
    received = []
    info = None
    period = 1.0 / args.rate
    start = time.monotonic()

    def drain(timeout):
        """Handles what the subscriber receives for `timeout` seconds (paces the rig too)."""
        nonlocal info
        deadline = time.monotonic() + timeout
        while True:
            env = sub.receive(max(0.0, deadline - time.monotonic()))
            if env is None:
                if time.monotonic() >= deadline or sub.eof:
                    return
                continue
            kind = env.WhichOneof("body")
            if info is None:
                info = check_info(env, name, "subscriber") or False
            elif kind == "pose":
                received.append(env.pose)
            elif kind == "performer_info":
                check_info(env, name, "subscriber (PerformerInfo again)")
            elif kind == "error":
                check(False, "subscriber: Error %s: %s" % (pb.Error.Code.Name(env.error.code), env.error.message))
            elif kind != "heartbeat":
                check(False, "subscriber: unexpected %s" % kind)

    for seq in range(1, args.frames + 1):
        env = make_frame(pb, seq, seq * period * 2 * math.pi / 2.0)
        sent[seq] = env.frame.capture_time_us
        rig.send(env)
        drain(max(0.0, start + seq * period - time.monotonic()))
        # The rig must not have received an Error for a valid frame.
        bad = rig.receive(0.0)
        if bad is not None:
            check(bad.WhichOneof("body") != "error", "rig: daemon refused frame %d: %s" % (seq, bad))

    # A few frames over UDP with the real token (the TCP connection stays open for control).
    udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    udp_to = ends["ingest_udp"]
    udp_in0 = metrics(http).get("hoi_frames_in_udp_total", 0)
    for k in range(args.udp_frames):
        seq = args.frames + 1 + k
        env = make_frame(pb, seq, seq * period * math.pi)
        env.session_token = welcome.session_token
        data = env.SerializeToString()
        check(len(data) <= 1200, "UDP datagram of %d bytes exceeds 1200" % len(data))
        sent[seq] = env.frame.capture_time_us
        udp.sendto(data, udp_to)
        drain(max(0.0, start + seq * period - time.monotonic()))
    last_sent = args.frames + args.udp_frames
    udp_in = wait_metric(http, "hoi_frames_in_udp_total", udp_in0 + 1, 5.0)
    check(udp_in >= udp_in0 + 1, "UDP frames with the Welcome's token were not accepted (%s)" % udp_in)

    # The newest frame is never skipped: wait for its pose.
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and not (received and received[-1].source_sequence >= last_sent):
        drain(0.2)
    check(info, "subscriber: no PerformerInfo")
    check(len(received) > 0, "subscriber: no poses")
    seqs = [p.source_sequence for p in received]
    log("subscriber: %d poses, sequences %s..%s" % (len(received), seqs[0] if seqs else "-", seqs[-1] if seqs else "-"))
    udp_delivered = udp_in - udp_in0
    if udp_delivered >= args.udp_frames:
        check(seqs and seqs[-1] == last_sent, "subscriber: last pose has sequence %s, last frame sent %d" %
              (seqs[-1] if seqs else None, last_sent))
    check(all(b > a for a, b in zip(seqs, seqs[1:])), "subscriber: sequences not strictly increasing: %s" % seqs)
    for i, p in enumerate(received):
        if not check_pose(p, name, sent, "pose %d (sequence %d)" % (i, p.source_sequence)):
            break
    lat = sorted((p.server_send_time_us - p.server_receive_time_us) for p in received)
    if lat:
        log("daemon latency (receive -> send) p50 %.2f ms, max %.2f ms" % (lat[len(lat) // 2] / 1e3, lat[-1] / 1e3))
    contacts = sum(1 for p in received if p.contact_roles)
    log("%d of %d poses report contacts" % (contacts, len(received)))

    # Gaps are allowed only where the daemon counted a stale (latest-frame-wins) skip or a drop.
    m1 = metrics(http)
    gaps = (seqs[0] - 1 if seqs else 0) + sum(b - a - 1 for a, b in zip(seqs, seqs[1:]))
    explained = sum(m1.get('hoi_drops_total{reason="%s"}' % r, 0) - m0.get('hoi_drops_total{reason="%s"}' % r, 0)
                    for r in ("stale", "subscriber_queue", "frame_queue", "bad_frame"))
    lost_udp = args.udp_frames - udp_delivered
    missing = sorted(set(range(1, last_sent + 1)) - set(seqs))
    log("%d sequence gaps%s; daemon drops meanwhile: %s" % (gaps, " (missing %s)" % missing[:10] if missing else "", ", ".join(
        "%s %d" % (r, m1.get('hoi_drops_total{reason="%s"}' % r, 0) - m0.get('hoi_drops_total{reason="%s"}' % r, 0))
        for r in ("stale", "out_of_order", "bad_frame", "subscriber_queue", "frame_queue"))))
    check(gaps <= explained + lost_udp,
          "subscriber: %d sequence gaps, but the daemon counted %d drops (and %d UDP datagrams were lost)" %
          (gaps, explained, lost_udp))

    # A forged UDP token: dropped and counted, never a pose.
    forged0 = m1.get('hoi_drops_total{reason="unknown_token"}', 0)
    env = make_frame(pb, 1000000, 0.0)
    env.session_token = bytes(b ^ 0x5A for b in welcome.session_token)
    udp.sendto(env.SerializeToString(), udp_to)
    forged = wait_metric(http, 'hoi_drops_total{reason="unknown_token"}', forged0 + 1, 5.0)
    check(forged == forged0 + 1, "forged UDP token: unknown_token drops went %s -> %s" % (forged0, forged))
    # A datagram that is no Envelope at all.
    bad0 = m1.get('hoi_drops_total{reason="bad_datagram"}', 0)
    udp.sendto(b"\xff\xfe garbage", udp_to)
    bad = wait_metric(http, 'hoi_drops_total{reason="bad_datagram"}', bad0 + 1, 5.0)
    check(bad == bad0 + 1, "garbage datagram: bad_datagram drops went %s -> %s" % (bad0, bad))
    drain(0.3)
    check(all(p.source_sequence != 1000000 for p in received), "a frame with a forged token became a pose")

    # A late subscriber: PerformerInfo and the latest pose immediately.
    late = Connection(pb, *ends["subscribe_tcp"])
    late.send(hello(pb, pb.ROLE_SUBSCRIBER))
    expect_welcome(late, "late subscriber")
    env = pb.Envelope()
    env.subscribe.SetInParent()  # all performers
    late.send(env)
    check_info(late.receive(5.0), name, "late subscriber")
    env = late.receive(5.0)
    if check(env is not None and env.WhichOneof("body") == "pose", "late subscriber: no latest pose"):
        check(env.pose.source_sequence == seqs[-1],
              "late subscriber: latest pose has sequence %d, the last pose was %d" % (env.pose.source_sequence, seqs[-1]))
        check_pose(env.pose, name, sent, "late subscriber's pose")
    late.close()

    # An unknown major version: Error UNSUPPORTED_VERSION, fatal, then the daemon closes.
    vm0 = metrics(http).get("hoi_version_mismatches_total", 0)
    for endpoint, role in (("ingest_tcp", pb.ROLE_RIG), ("subscribe_tcp", pb.ROLE_SUBSCRIBER)):
        bad = Connection(pb, *ends[endpoint])
        bad.send(hello(pb, role, performer="py_future", skeleton=role == pb.ROLE_RIG, major=99))
        env = bad.receive(5.0)
        if check(env is not None and env.WhichOneof("body") == "error",
                 "%s: version 99: expected an Error, got %s" % (endpoint, env)):
            check(env.error.code == pb.Error.UNSUPPORTED_VERSION,
                  "%s: version 99: Error code %s" % (endpoint, pb.Error.Code.Name(env.error.code)))
            check(env.error.fatal, "%s: version 99: Error not fatal" % endpoint)
            check(env.error.message != "", "%s: version 99: Error without a message" % endpoint)
        check(bad.wait_closed(5.0), "%s: version 99: the daemon did not close the connection" % endpoint)
        bad.close()
    vm = metrics(http).get("hoi_version_mismatches_total", 0)
    check(vm == vm0 + 2, "hoi_version_mismatches_total went %s -> %s" % (vm0, vm))

    # The well-behaved connections still work after all that.
    env = pb.Envelope()
    env.heartbeat.time_us = now_us()
    rig.send(env)
    got = rig.receive(5.0)
    check(got is not None and got.WhichOneof("body") == "heartbeat", "rig: Heartbeat not answered after the bad clients")
    with urllib.request.urlopen("http://%s:%d/healthz" % http, timeout=5) as r:
        check(r.status == 200, "/healthz status %d" % r.status)

    # A rig that reconnects with the same performer and skeleton resumes it; its new
    # connection numbers frames afresh, and the subscriber keeps receiving.
    rig.close()
    drain(0.3)
    rig = Connection(pb, *ends["ingest_tcp"])
    rig.send(hello(pb, pb.ROLE_RIG, performer=name, skeleton=True))
    welcome = expect_welcome(rig, "reconnected rig")
    if welcome is not None:
        check(welcome.resumed, "reconnected rig: Welcome.resumed is false")
        before = len(received)
        for seq in range(1, 6):
            env = make_frame(pb, seq, seq * period)
            sent[seq] = env.frame.capture_time_us
            rig.send(env)
            drain(period)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and not (len(received) > before and received[-1].source_sequence == 5):
            drain(0.2)
        after = [p.source_sequence for p in received[before:]]
        check(after and after[-1] == 5, "subscriber after the rig resumed: sequences %s, want ...5" % after)
        for p in received[before:]:
            if not check_pose(p, name, sent, "pose after resume (sequence %d)" % p.source_sequence):
                break

    # SIGTERM with clients connected: each gets Error UNAVAILABLE (fatal) and a close.
    if args.daemon_pid:
        os.kill(args.daemon_pid, signal.SIGTERM)
        for conn, what in ((sub, "subscriber"), (rig, "rig")):
            env = conn.receive(5.0)
            while env is not None and env.WhichOneof("body") in ("pose", "heartbeat", "performer_info"):
                env = conn.receive(5.0)
            if check(env is not None and env.WhichOneof("body") == "error",
                     "%s on shutdown: expected an Error, got %s" % (what, env)):
                check(env.error.code == pb.Error.UNAVAILABLE and env.error.fatal,
                      "%s on shutdown: Error %s fatal=%s" % (what, pb.Error.Code.Name(env.error.code), env.error.fatal))
            check(conn.wait_closed(5.0), "%s on shutdown: the daemon did not close the connection" % what)

    rig.close()
    sub.close()
    udp.close()
    if failures:
        log("%d check(s) failed" % len(failures))
        return 1
    log("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
