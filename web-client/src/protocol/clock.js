// Server clock offset from ping/pong (docs/protocol.md): offset = client clock − server clock,
// estimated from the exchange with the smallest round trip among the recent ones (the one least
// disturbed by queueing), assuming a symmetric path. Latency of a frame rendered at client time
// `now` = now − (t_received + offset). All times in seconds. No DOM dependency.
export class ClockSync {
  constructor(window = 16) {
    this.window = window;
    this.samples = []; // {rtt, offset}
    this.offset = NaN;
    this.rtt = NaN;
  }
  // tSend/tRecv: client clock at ping send and pong receipt; tServer: pong.t_server.
  addSample(tSend, tServer, tRecv) {
    const rtt = tRecv - tSend;
    if (!(rtt >= 0) || !Number.isFinite(tServer)) return;
    this.samples.push({ rtt, offset: (tSend + tRecv) / 2 - tServer });
    if (this.samples.length > this.window) this.samples.shift();
    let best = this.samples[0];
    for (const s of this.samples) if (s.rtt < best.rtt) best = s;
    this.offset = best.offset;
    this.rtt = best.rtt;
  }
  reset() { this.samples = []; this.offset = NaN; this.rtt = NaN; }
  get ready() { return Number.isFinite(this.offset); }
  // Server time -> client time.
  toClient(tServer) { return tServer + this.offset; }
  latency(now, tReceived) { return now - (tReceived + this.offset); }
}
