// The viewer's subscriber connection: WebSocket /v1/stream, one binary hoi.v1.Envelope per
// message (README "Protocol"). The schema is proto/hoi/v1/stream.proto itself, bundled as text
// and parsed by protobufjs at start: no second, hand-written schema to drift from it.
//
// Conversation: Hello{version 1.0, ROLE_SUBSCRIBER} -> Welcome; Subscribe{} -> PerformerInfo*
// and AvatarPose*. A Heartbeat every few seconds keeps the connection alive (the daemon closes
// one silent for limits.idle_timeout_s) and measures the offset between this page's clock and
// the daemon's steady clock, so that end-to-end latency can be read across the two clocks.
// The connection is re-established with backoff whenever it drops (the daemon restarted).
import protobuf from 'protobufjs';
import protoText from '../../../proto/hoi/v1/stream.proto?raw';

const root = protobuf.parse(protoText, { keepCase: true }).root;
export const Envelope = root.lookupType('hoi.v1.Envelope');

const kHeartbeatMs = 5000;
const kBackoffMinMs = 250;
const kBackoffMaxMs = 4000;

/** This page's clock in microseconds (monotonic within the page, like the daemon's). */
export function localNowUs() {
  return (performance.timeOrigin + performance.now()) * 1000;
}

/** int64 fields arrive as numbers (or Long objects when long.js is around). */
export function num(v) {
  if (typeof v === 'number') return v;
  if (v == null) return 0;
  return typeof v.toNumber === 'function' ? v.toNumber() : Number(v);
}

const decodeOptions = { longs: Number, enums: String, defaults: true, oneofs: true, arrays: true };

export class StreamClient {
  /**
   * @param {string} url ws:// or wss:// URL of /v1/stream
   * @param {object} handlers onOpen(), onWelcome(welcome), onInfo(info, localUs),
   *   onPose(pose, localUs), onError(error), onClose(reason)
   */
  constructor(url, handlers) {
    this.url = url;
    this.h = handlers;
    this.ws = null;
    this.backoffMs = kBackoffMinMs;
    this.heartbeatTimer = null;
    this.reconnectTimer = null;
    this.pendingHeartbeatUs = 0;
    // Offset such that server_us = local_us + offsetUs, from the best (shortest round trip)
    // heartbeat sample; before any, from the Welcome (biased by one one-way delay).
    this.offsetUs = null;
    this.bestRttUs = Infinity;
    this.stopped = false;
  }

  start() {
    this.stopped = false;
    this.connect();
  }

  stop() {
    this.stopped = true;
    clearTimeout(this.reconnectTimer);
    clearInterval(this.heartbeatTimer);
    if (this.ws) this.ws.close();
  }

  send(body) {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return;
    this.ws.send(Envelope.encode(Envelope.fromObject(body)).finish());
  }

  connect() {
    const ws = new WebSocket(this.url);
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      this.h.onOpen?.();
      this.send({ hello: { version: { major: 1, minor: 0 }, role: 'ROLE_SUBSCRIBER', client_name: 'hoi-viewer' } });
    };
    ws.onmessage = (event) => this.onMessage(event.data);
    ws.onclose = (event) => {
      if (this.ws !== ws) return;
      clearInterval(this.heartbeatTimer);
      this.heartbeatTimer = null;
      this.ws = null;
      // A new daemon has a new steady-clock origin only across reboots, but measure afresh.
      this.offsetUs = null;
      this.bestRttUs = Infinity;
      this.h.onClose?.(event.reason || `code ${event.code}`);
      if (this.stopped) return;
      this.reconnectTimer = setTimeout(() => this.connect(), this.backoffMs);
      this.backoffMs = Math.min(this.backoffMs * 2, kBackoffMaxMs);
    };
    // Errors are followed by a close event; the reconnect happens there.
    ws.onerror = () => {};
  }

  onMessage(data) {
    const localUs = localNowUs();
    let env;
    try {
      env = Envelope.toObject(Envelope.decode(new Uint8Array(data)), decodeOptions);
    } catch (e) {
      this.h.onError?.({ code: 'DECODE', message: String(e), fatal: false });
      return;
    }
    switch (env.body) {
      case 'welcome':
        this.backoffMs = kBackoffMinMs;
        if (this.offsetUs === null) this.offsetUs = num(env.welcome.server_time_us) - localUs;
        this.h.onWelcome?.(env.welcome);
        this.send({ subscribe: {} });
        this.heartbeatTimer = setInterval(() => this.heartbeat(), kHeartbeatMs);
        this.heartbeat();
        break;
      case 'performer_info':
        this.h.onInfo?.(env.performer_info, localUs);
        break;
      case 'pose':
        this.h.onPose?.(env.pose, localUs);
        break;
      case 'heartbeat': {
        if (this.pendingHeartbeatUs > 0) {
          const rtt = localUs - this.pendingHeartbeatUs;
          if (rtt <= this.bestRttUs) {
            this.bestRttUs = rtt;
            this.offsetUs = num(env.heartbeat.time_us) - (this.pendingHeartbeatUs + localUs) / 2;
          }
          this.pendingHeartbeatUs = 0;
        }
        break;
      }
      case 'error':
        this.h.onError?.(env.error);
        break;
      default:
        break;
    }
  }

  heartbeat() {
    const t = localNowUs();
    this.pendingHeartbeatUs = t;
    this.send({ heartbeat: { time_us: Math.round(t) } });
  }

  /** The daemon's steady clock at local time `localUs`, or null before the first Welcome. */
  serverUs(localUs) {
    return this.offsetUs === null ? null : localUs + this.offsetUs;
  }
}
