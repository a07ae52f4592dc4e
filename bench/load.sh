#!/usr/bin/env bash
# Load benchmark of hoi-serverd (issue 4 "Load benchmark"): P performers at 60 Hz from
# `hoi-rig --performers P --loop`, S subscribers per performer (`hoi-sub --stats-json`), all on
# loopback, for a bounded time. Samples the daemon's CPU and memory every second into a CSV
# and prints frames in, poses out, drops by reason, end-to-end latency, CPU and RSS.
#
#   bench/load.sh [--performers P] [--subs-per-performer S] [--duration D] [--soak [SECONDS]]
#                 [--sub-mode per-performer|all] [--udp] [--rate HZ] [--out DIR] [--check]
#
# Every flag has an environment twin: PERFORMERS (16), SUBS_PER_PERFORMER (4), DURATION (20),
# SOAK (unset; SOAK=600 runs a 10-minute soak: DURATION=SOAK), SUB_MODE (per-performer: P*S
# hoi-sub processes, each filtering one performer; all: S processes subscribing to every
# performer, the same fan-out with fewer client processes), TRANSPORT (tcp|udp), RATE (60),
# OUT_DIR (default a new /tmp/hoi-load.XXXXXX, kept), CHECK (1: exit non-zero on real
# failures), BUILD_DIR (build/release), and HOI_SERVERD, HOI_RIG, HOI_SUB, HOI_PREPROCESS to
# point at binaries directly.
#
# The run ends with SIGTERM to the daemon while every subscriber is connected: each gets its
# remaining poses and an UNAVAILABLE, and writes its stats.
#
# CHECK fails only on real failures, never on timings: the daemon crashed or did not exit 0 on
# SIGTERM, a client failed, no pose arrived, or subscribers saw more sequence gaps than the
# daemon counted drops. (Latest-frame-wins skips stale frames under load by design; each such
# skip of a performer is a gap at each of its subscribers, and each subscriber-queue drop a gap
# at one subscriber: explained = S * (stale + frame_queue + bad_frame) + subscriber_queue.)
#
# Latency is capture stamp (hoi-rig's steady clock at send) -> hoi-sub's receipt, end to end on
# one host. hoi-sub reports percentiles only, so across subscribers: p50 = median of their p50s,
# p99 = the max of their p99s (an upper bound of the true p99), max = max of max.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PERFORMERS="${PERFORMERS:-16}"
SUBS_PER_PERFORMER="${SUBS_PER_PERFORMER:-4}"
DURATION="${DURATION:-20}"
SOAK="${SOAK:-}"
SUB_MODE="${SUB_MODE:-per-performer}"
TRANSPORT="${TRANSPORT:-tcp}"
RATE="${RATE:-60}"
OUT_DIR="${OUT_DIR:-}"
CHECK="${CHECK:-0}"
BUILD_DIR="${BUILD_DIR:-$repo/build/release}"

usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "${BASH_SOURCE[0]}"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --performers) PERFORMERS="$2"; shift 2 ;;
    --subs-per-performer) SUBS_PER_PERFORMER="$2"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --soak)
      if [ $# -gt 1 ] && [[ "$2" =~ ^[0-9]+$ ]]; then SOAK="$2"; shift 2; else SOAK=600; shift; fi ;;
    --sub-mode) SUB_MODE="$2"; shift 2 ;;
    --udp) TRANSPORT=udp; shift ;;
    --rate) RATE="$2"; shift 2 ;;
    --out) OUT_DIR="$2"; shift 2 ;;
    --check) CHECK=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "load.sh: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
[ -n "$SOAK" ] && DURATION="$SOAK"
for v in PERFORMERS SUBS_PER_PERFORMER DURATION RATE; do
  [[ "${!v}" =~ ^[0-9]+(\.[0-9]+)?$ ]] || { echo "load.sh: $v must be a number, got '${!v}'" >&2; exit 2; }
done
case "$SUB_MODE" in per-performer|all) ;; *) echo "load.sh: SUB_MODE must be per-performer or all" >&2; exit 2 ;; esac
case "$TRANSPORT" in tcp|udp) ;; *) echo "load.sh: TRANSPORT must be tcp or udp" >&2; exit 2 ;; esac

HOI_SERVERD="${HOI_SERVERD:-$BUILD_DIR/server/hoi-serverd}"
HOI_RIG="${HOI_RIG:-$BUILD_DIR/clients/hoi_rig/hoi-rig}"
HOI_SUB="${HOI_SUB:-$BUILD_DIR/clients/hoi_sub/hoi-sub}"
if [ -z "${HOI_PREPROCESS:-}" ] || [ ! -x "${HOI_PREPROCESS:-}" ]; then
  HOI_PREPROCESS=""
  for p in "$BUILD_DIR/preprocess/hoi-preprocess" "$repo"/build/*/preprocess/hoi-preprocess; do
    if [ -x "$p" ]; then HOI_PREPROCESS="$p"; break; fi
  done
fi
for b in HOI_SERVERD HOI_RIG HOI_SUB HOI_PREPROCESS; do
  [ -n "${!b}" ] && [ -x "${!b}" ] || { echo "load.sh: $b not found ('${!b}'); build it or set $b" >&2; exit 2; }
done

if [ -z "$OUT_DIR" ]; then OUT_DIR="$(mktemp -d "${TMPDIR:-/tmp}/hoi-load.XXXXXX")"; fi
mkdir -p "$OUT_DIR"
OUT_DIR="$(cd "$OUT_DIR" && pwd)"
rm -f "$OUT_DIR"/ready "$OUT_DIR"/sub-*.json "$OUT_DIR"/sub-*.log "$OUT_DIR"/samples.csv

daemon_pid="" sampler_pid="" rig_pid=""
sub_pids=()
cleanup() {
  local rc=$?
  for p in "$sampler_pid" "$rig_pid" "${sub_pids[@]}"; do
    [ -n "$p" ] && kill "$p" 2>/dev/null || true
  done
  if [ -n "$daemon_pid" ] && kill -0 "$daemon_pid" 2>/dev/null; then
    kill -TERM "$daemon_pid" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$daemon_pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$daemon_pid" 2>/dev/null || true
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

log() { echo "load.sh: $*" >&2; }
failures=()
fail() { failures+=("$*"); log "FAIL: $*"; }

# --- assets and config ------------------------------------------------------------------
. "$repo/scripts/lib/test_room.sh"
hoi_test_room "$OUT_DIR" "$HOI_PREPROCESS" load
"$HOI_PREPROCESS" template sit-motion --out "$OUT_DIR/sit.bvh" --seat-height 0.45 >/dev/null

# Limits at their defaults except idle_timeout_s and room for every client of the run.
cat >>"$OUT_DIR/room.yaml" <<EOF
limits:
  idle_timeout_s: 30
  max_performers: $((PERFORMERS > 64 ? PERFORMERS : 64))
  max_connections: $((PERFORMERS * SUBS_PER_PERFORMER + PERFORMERS + 64))
  max_connections_per_address: 0  # every client of the run comes from 127.0.0.1
EOF

load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
"$HOI_SERVERD" --config "$OUT_DIR/room.yaml" --ready-file "$OUT_DIR/ready" >"$OUT_DIR/daemon.log" 2>&1 &
daemon_pid=$!
deadline=$((SECONDS + 30))
until [ -s "$OUT_DIR/ready" ]; do
  kill -0 "$daemon_pid" 2>/dev/null || { log "hoi-serverd exited before it was ready:"; tail -20 "$OUT_DIR/daemon.log" >&2; exit 1; }
  [ "$SECONDS" -lt "$deadline" ] || { log "hoi-serverd not ready after 30 s"; exit 1; }
  sleep 0.05
done
endpoint() { awk -v r="$1" '$1 == r { print $2 }' "$OUT_DIR/ready"; }
INGEST="$(endpoint ingest_tcp)" SUBSCRIBE="$(endpoint subscribe_tcp)" HTTP="$(endpoint http)"
metrics() { curl -fsS --max-time 5 "http://$HTTP/metrics"; }
metric() { awk -v k="$1" '$1 == k { print $2; found = 1 } END { if (!found) print 0 }' "$2"; }

# --- sampler: one CSV row a second ----------------------------------------------------------
clk_tck="$(getconf CLK_TCK)"
sampler() {
  local t0 prev_ticks prev_t now ticks rss hwm threads m fin po ds dq cpu
  echo "epoch_s,t_s,cpu_pct,cpu_ticks,rss_kb,hwm_kb,threads,frames_in,poses_out,drops_stale,drops_subscriber_queue"
  t0="$(date +%s.%N)" prev_ticks="" prev_t=""
  while kill -0 "$daemon_pid" 2>/dev/null; do
    now="$(date +%s.%N)"
    # Fields after the ")" closing comm: state is 1st, utime 12th, stime 13th.
    ticks="$(sed 's/^.*) //' "/proc/$daemon_pid/stat" 2>/dev/null | awk '{ print $12 + $13 }')" || break
    rss="$(awk '/^VmRSS:/ { print $2 }' "/proc/$daemon_pid/status" 2>/dev/null)" || break
    hwm="$(awk '/^VmHWM:/ { print $2 }' "/proc/$daemon_pid/status" 2>/dev/null)" || break
    threads="$(awk '/^Threads:/ { print $2 }' "/proc/$daemon_pid/status" 2>/dev/null)" || break
    m="$(curl -fsS --max-time 1 "http://$HTTP/metrics" 2>/dev/null || true)"
    fin="$(awk '$1 == "hoi_frames_in_total" { print $2 }' <<<"$m")"
    po="$(awk '$1 == "hoi_poses_out_total" { print $2 }' <<<"$m")"
    ds="$(awk '$1 == "hoi_drops_total{reason=\"stale\"}" { print $2 }' <<<"$m")"
    dq="$(awk '$1 == "hoi_drops_total{reason=\"subscriber_queue\"}" { print $2 }' <<<"$m")"
    if [ -n "$prev_ticks" ]; then
      cpu="$(awk -v a="$prev_ticks" -v b="$ticks" -v ta="$prev_t" -v tb="$now" -v hz="$clk_tck" \
        'BEGIN { printf "%.1f", (b - a) / hz / (tb - ta) * 100 }')"
    else
      cpu=""
    fi
    awk -v t="$now" -v t0="$t0" 'BEGIN { printf "%.2f,%.2f", t, t - t0 }'
    echo ",$cpu,$ticks,$rss,$hwm,$threads,${fin:-},${po:-},${ds:-},${dq:-}"
    prev_ticks="$ticks" prev_t="$now"
    sleep "$(awk -v t0="$t0" -v t="$(date +%s.%N)" 'BEGIN { s = 1 - (t - t0) % 1; print (s < 0.2 ? s + 1 : s) }')"
  done
}
sampler >"$OUT_DIR/samples.csv" &
sampler_pid=$!

# --- subscribers, then the rig ----------------------------------------------------------------
if [ "$SUB_MODE" = per-performer ]; then nsubs=$((PERFORMERS * SUBS_PER_PERFORMER)); else nsubs=$SUBS_PER_PERFORMER; fi
# Subscribers run until the daemon's shutdown ends them (hoi-sub writes its stats on the
# daemon's UNAVAILABLE); --duration is only a safety net.
sub_duration=$(awk -v d="$DURATION" 'BEGIN { print d + 120 }')
for ((i = 0; i < nsubs; ++i)); do
  filter=()
  if [ "$SUB_MODE" = per-performer ]; then
    if [ "$PERFORMERS" -eq 1 ]; then filter=(--performer load); else filter=(--performer "load-$((i % PERFORMERS))"); fi
  fi
  "$HOI_SUB" --server "$SUBSCRIBE" "${filter[@]}" --duration "$sub_duration" --quiet \
    --stats-json "$OUT_DIR/sub-$i.json" >"$OUT_DIR/sub-$i.log" 2>&1 &
  sub_pids+=($!)
done
deadline=$((SECONDS + 60))
while :; do
  n="$(metrics | awk '$1 == "hoi_subscribers" { print $2 }')"
  [ "${n:-0}" -ge "$nsubs" ] && break
  [ "$SECONDS" -lt "$deadline" ] || { log "only ${n:-0} of $nsubs subscribers subscribed after 60 s"; exit 1; }
  sleep 0.05
done
log "$nsubs subscriber(s) ($SUB_MODE) subscribed; $PERFORMERS performer(s) at $RATE Hz over $TRANSPORT for $DURATION s"

metrics >"$OUT_DIR/metrics-start.txt"
rig_t0="$(date +%s.%N)"
ticks0="$(sed 's/^.*) //' "/proc/$daemon_pid/stat" | awk '{ print $12 + $13 }')"
rss0="$(awk '/^VmRSS:/ { print $2 }' "/proc/$daemon_pid/status")"
rig_args=(--server "$INGEST" --motion "$OUT_DIR/sit.bvh" --performer load --performers "$PERFORMERS" --loop
  --rate "$RATE" --duration "$DURATION")
[ "$TRANSPORT" = udp ] && rig_args+=(--udp)
"$HOI_RIG" "${rig_args[@]}" >"$OUT_DIR/rig.log" 2>&1 &
rig_pid=$!
rig_rc=0
wait "$rig_pid" || rig_rc=$?
rig_pid=""
rig_t1="$(date +%s.%N)"
ticks1="$(sed 's/^.*) //' "/proc/$daemon_pid/stat" 2>/dev/null | awk '{ print $12 + $13 }')" || ticks1=""
rss1="$(awk '/^VmRSS:/ { print $2 }' "/proc/$daemon_pid/status" 2>/dev/null)" || rss1=""
hwm1="$(awk '/^VmHWM:/ { print $2 }' "/proc/$daemon_pid/status" 2>/dev/null)" || hwm1=""
load_during="$(cut -d' ' -f1-3 /proc/loadavg)"
[ "$rig_rc" -eq 0 ] || fail "hoi-rig exited $rig_rc: $(tail -3 "$OUT_DIR/rig.log" | tr '\n' ' ')"

# The daemon has handled every frame once each accepted frame is solved or counted as
# dropped; then the end metrics, then SIGTERM: every subscriber gets its remaining poses and an
# UNAVAILABLE, writes its stats and exits 0.
daemon_alive=1
kill -0 "$daemon_pid" 2>/dev/null || daemon_alive=0
if [ "$daemon_alive" -eq 1 ]; then
  deadline=$((SECONDS + 30))
  while :; do
    if ! metrics >"$OUT_DIR/metrics-end.txt"; then fail "GET /metrics failed at the end"; break; fi
    done_frames="$(awk '$1 == "hoi_frames_solved_total" || $1 == "hoi_drops_total{reason=\"stale\"}" ||
      $1 == "hoi_drops_total{reason=\"frame_queue\"}" { s += $2 } END { print s + 0 }' "$OUT_DIR/metrics-end.txt")"
    in_frames="$(metric hoi_frames_in_total "$OUT_DIR/metrics-end.txt")"
    # (bad_frame also counts frames refused on arrival, which never count as frames in)
    bad="$(metric 'hoi_drops_total{reason="bad_frame"}' "$OUT_DIR/metrics-end.txt")"
    awk -v d="$done_frames" -v b="$bad" -v i="$in_frames" 'BEGIN { exit !(d + b >= i) }' && break
    if [ "$SECONDS" -ge "$deadline" ]; then fail "the daemon had not handled all $in_frames frames 30 s after the rig stopped ($done_frames)"; break; fi
    sleep 0.05
  done
else
  fail "hoi-serverd died during the run (see $OUT_DIR/daemon.log)"
  cp "$OUT_DIR/metrics-start.txt" "$OUT_DIR/metrics-end.txt"
fi
kill "$sampler_pid" 2>/dev/null || true
wait "$sampler_pid" 2>/dev/null || true
sampler_pid=""

# Clean shutdown with every subscriber still connected.
if [ "$daemon_alive" -eq 1 ]; then
  kill -TERM "$daemon_pid"
  deadline=$((SECONDS + 15))
  while kill -0 "$daemon_pid" 2>/dev/null && [ "$SECONDS" -lt "$deadline" ]; do sleep 0.05; done
  if kill -0 "$daemon_pid" 2>/dev/null; then
    fail "hoi-serverd did not exit within 15 s of SIGTERM"
  else
    rc=0
    wait "$daemon_pid" || rc=$?
    daemon_pid=""
    [ "$rc" -eq 0 ] || fail "hoi-serverd exited $rc on SIGTERM"
  fi
else
  rc=0
  wait "$daemon_pid" || rc=$?
  daemon_pid=""
  log "hoi-serverd exit status: $rc"
fi

# Subscribers end on the daemon's UNAVAILABLE (or the closed connection, if it died).
deadline=$((SECONDS + 15))
for p in "${sub_pids[@]}"; do
  while kill -0 "$p" 2>/dev/null && [ "$SECONDS" -lt "$deadline" ]; do sleep 0.05; done
done
sub_fail=0 sub_stuck=0
for i in "${!sub_pids[@]}"; do
  if kill -0 "${sub_pids[$i]}" 2>/dev/null; then
    sub_stuck=$((sub_stuck + 1))
    kill "${sub_pids[$i]}" 2>/dev/null || true
  fi
  rc=0
  wait "${sub_pids[$i]}" || rc=$?
  if [ "$rc" -ne 0 ]; then
    sub_fail=$((sub_fail + 1))
    [ "$sub_fail" -le 3 ] && log "hoi-sub $i exited $rc: $(tail -2 "$OUT_DIR/sub-$i.log" | tr '\n' ' ')"
  fi
done
sub_pids=()
[ "$sub_stuck" -eq 0 ] || fail "$sub_stuck hoi-sub process(es) still running 15 s after the daemon's shutdown"
[ "$sub_fail" -eq 0 ] || fail "$sub_fail of $nsubs hoi-sub process(es) failed"

# --- summary ---------------------------------------------------------------------------------
E="$OUT_DIR/metrics-end.txt" S0="$OUT_DIR/metrics-start.txt"
delta() { awk -v a="$(metric "$1" "$S0")" -v b="$(metric "$1" "$E")" 'BEGIN { printf "%d", b - a }'; }
frames_sent="$(sed -n 's/.* \([0-9][0-9]*\) frames sent.*/\1/p' "$OUT_DIR/rig.log" | tail -1)"
frames_in="$(delta hoi_frames_in_total)"
frames_solved="$(delta hoi_frames_solved_total)"
solve_fail="$(delta hoi_solve_failures_total)"
poses_out="$(delta hoi_poses_out_total)"
drop_line="" 
for r in stale out_of_order bad_frame unknown_token bad_datagram subscriber_queue frame_queue; do
  declare "drop_$r=$(delta "hoi_drops_total{reason=\"$r\"}")"
  v="drop_$r"
  drop_line+="$r=${!v} "
done
# A quantile of a daemon histogram over the run, as the upper bound of its bucket (ms).
hist_q() {
  awk -v name="$1" -v q="$2" '
    FNR == 1 { f++ }
    index($1, name "_bucket{le=\"") == 1 {
      le = $1; sub(/.*le="/, "", le); sub(/".*/, "", le)
      if (f == 1) a[le] = $2; else { b[le] = $2; order[++n] = le }
    }
    END {
      total = b["+Inf"] - a["+Inf"]
      if (total <= 0) { print "n/a"; exit }
      for (i = 1; i <= n; i++) {
        if (b[order[i]] - a[order[i]] >= q * total) {
          if (order[i] == "+Inf") print "> " order[i - 1] * 1000; else print "<= " order[i] * 1000
          exit
        }
      }
    }' "$S0" "$E"
}
wall="$(awk -v a="$rig_t0" -v b="$rig_t1" 'BEGIN { printf "%.2f", b - a }')"
cpu_pct="n/a"
[ -n "$ticks1" ] && cpu_pct="$(awk -v a="$ticks0" -v b="$ticks1" -v w="$wall" -v hz="$clk_tck" 'BEGIN { printf "%.1f", (b - a) / hz / w * 100 }')"

shopt -s nullglob
jsons=("$OUT_DIR"/sub-*.json)
if [ ${#jsons[@]} -gt 0 ]; then
  agg="$(jq -s '{
      subs: length,
      poses: (map(.poses) | add),
      gaps: (map(.sequence_gaps) | add),
      zero: (map(select(.poses == 0)) | length),
      p50: (map(.latency_ms.p50) | sort | .[(length - 1) / 2 | floor]),
      p50_min: (map(.latency_ms.p50) | min), p50_max: (map(.latency_ms.p50) | max),
      p99_max: (map(.latency_ms.p99) | max), p99_med: (map(.latency_ms.p99) | sort | .[(length - 1) / 2 | floor]),
      max: (map(.latency_ms.max) | max),
      srv_p50: (map(.server_ms.p50) | sort | .[(length - 1) / 2 | floor]),
      srv_p99_max: (map(.server_ms.p99) | max), srv_max: (map(.server_ms.max) | max),
      rate_med: (map(.rate_hz) | sort | .[(length - 1) / 2 | floor])
    }' "${jsons[@]}")"
else
  agg='{"subs":0,"poses":0,"gaps":0,"zero":0,"p50":0,"p50_min":0,"p50_max":0,"p99_max":0,"p99_med":0,"max":0,"srv_p50":0,"srv_p99_max":0,"srv_max":0,"rate_med":0}'
fi
j() { jq -r ".$1" <<<"$agg"; }
poses_rx="$(j poses)" gaps="$(j gaps)"
[ "${#jsons[@]}" -eq "$nsubs" ] || fail "only ${#jsons[@]} of $nsubs subscribers wrote their stats"
# Gaps the daemon accounted for (see the header).
explained=$((SUBS_PER_PERFORMER * (drop_stale + drop_frame_queue + drop_bad_frame) + drop_subscriber_queue))
lost=$((gaps > explained ? gaps - explained : 0))
[ "$poses_rx" -gt 0 ] || fail "no pose reached any subscriber"
[ "$(j zero)" -eq 0 ] || fail "$(j zero) subscriber(s) received no pose"
if [ "$TRANSPORT" = tcp ]; then
  [ "$lost" -eq 0 ] || fail "$gaps sequence gaps at subscribers but the daemon counted only $explained (S x stale/queue/bad drops + subscriber-queue drops): $lost pose(s) lost"
fi

# Memory flatness: RSS after a warm-up (10 % of the run, at least 2 s) vs the end, and a
# least-squares slope over the samples after the warm-up.
flat="$(awk -F, -v a="$rig_t0" -v b="$rig_t1" -v d="$DURATION" '
  NR == 1 || $5 == "" { next }
  { e = $1 + 0; if (e < a || e > b + 0.5) next; n_all++; t[n_all] = e; r[n_all] = $5 }
  END {
    if (n_all < 2) { print "n/a n/a n/a"; exit }
    warm = d * 0.1; if (warm < 2) warm = 2
    n = 0; sx = sy = sxx = sxy = 0; first = ""
    for (i = 1; i <= n_all; i++) {
      if (t[i] - a < warm) continue
      if (first == "") first = r[i]
      n++; sx += t[i]; sy += r[i]; sxx += t[i] * t[i]; sxy += t[i] * r[i]
    }
    if (first == "") first = r[1]
    slope = (n > 2 && n * sxx - sx * sx != 0) ? (n * sxy - sx * sy) / (n * sxx - sx * sx) * 60 : 0
    printf "%s %s %.1f\n", first, r[n_all], slope
  }' "$OUT_DIR/samples.csv")"
read -r rss_warm rss_last rss_slope <<<"$flat"
peak_hwm="$(awk -F, 'NR > 1 && $6 > m { m = $6 } END { print m + 0 }' "$OUT_DIR/samples.csv")"
[ -n "$hwm1" ] && [ "$hwm1" -gt "$peak_hwm" ] && peak_hwm="$hwm1"

{
  echo "== hoi-serverd load: $PERFORMERS performer(s) x $RATE Hz over $TRANSPORT, $nsubs subscriber(s) ($SUB_MODE, $SUBS_PER_PERFORMER per performer), $DURATION s =="
  echo "machine: $(nproc) cores; load average before $load_before, at the end of the run $load_during"
  echo "frames:  sent $frames_sent, in $frames_in, solved $frames_solved (solver failures $solve_fail)"
  echo "poses:   out (daemon) $poses_out, received (subscribers) $poses_rx, median rate per subscriber $(j rate_med) Hz"
  echo "drops:   $drop_line"
  echo "gaps:    $gaps sequence gaps at subscribers; explained by counted drops $explained; lost $lost"
  echo "latency: end to end (capture -> subscriber) p50 $(j p50) ms (subscribers' p50s $(j p50_min)..$(j p50_max)), p99 $(j p99_max) ms (max of the subscribers' p99s; median p99 $(j p99_med)), max $(j max) ms"
  echo "         in the daemon (receive -> send) p50 $(j srv_p50) ms, p99 $(j srv_p99_max) ms (max of p99s), max $(j srv_max) ms"
  echo "         daemon histograms over every frame: receive -> send p50 $(hist_q hoi_server_latency_seconds 0.5) ms, p99 $(hist_q hoi_server_latency_seconds 0.99) ms; solve p50 $(hist_q hoi_solve_seconds 0.5) ms, p99 $(hist_q hoi_solve_seconds 0.99) ms"
  echo "cpu:     daemon $cpu_pct % of one core over $wall s ($(nproc) cores = $(( $(nproc) * 100 )) %)"
  echo "memory:  RSS at rig start $rss0 kB, after warm-up $rss_warm kB, at the end $rss_last kB (after the rig: ${rss1:-n/a} kB); slope $rss_slope kB/min; peak (VmHWM) $peak_hwm kB"
  echo "files:   $OUT_DIR (samples.csv, sub-*.json, daemon.log, rig.log, metrics-*.txt)"
  if [ ${#failures[@]} -gt 0 ]; then
    echo "FAILED:  ${#failures[@]} check(s):"
    printf '  - %s\n' "${failures[@]}"
  else
    echo "result:  ok"
  fi
} | tee "$OUT_DIR/summary.txt"

if [ "$CHECK" = 1 ] && [ ${#failures[@]} -gt 0 ]; then exit 1; fi
exit 0
