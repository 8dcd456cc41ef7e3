// WebSocket with automatic reconnect: exponential backoff (0.25 s doubling to 5 s, ±20 % jitter),
// reset once a connection has delivered its `hello`. No page reload is ever needed.
export class Connection {
  constructor(url, { onOpen, onMessage, onClose, onStateChange }) {
    this.url = url;
    this.handlers = { onOpen, onMessage, onClose, onStateChange };
    this.attempt = 0;
    this.ws = null;
    this.timer = null;
    this.state = 'idle';
    this.retryAt = 0;
    this.stopped = false;
  }
  connect() {
    clearTimeout(this.timer);
    this.setState('connecting');
    let ws;
    try { ws = new WebSocket(this.url); } catch (e) { this.scheduleReconnect(String(e)); return; }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      this.setState('open');
      // the server's first message is hello: without one in 5 s, start over
      this.helloTimer = setTimeout(() => { if (this.ws === ws) ws.close(1000, 'no hello within 5 s'); }, 5000);
      this.handlers.onOpen?.();
    };
    ws.onmessage = (ev) => this.handlers.onMessage?.(ev.data);
    ws.onclose = (ev) => {
      if (this.ws !== ws) return;
      clearTimeout(this.helloTimer);
      this.ws = null;
      this.handlers.onClose?.(ev.code, ev.reason);
      if (!this.stopped) this.scheduleReconnect(ev.reason || `code ${ev.code}`);
    };
    ws.onerror = () => {}; // followed by close
  }
  helloReceived() { this.attempt = 0; clearTimeout(this.helloTimer); }
  scheduleReconnect(reason) {
    const base = Math.min(5, 0.25 * 2 ** this.attempt);
    const delay = base * (0.8 + 0.4 * Math.random());
    this.attempt++;
    this.retryAt = performance.now() + delay * 1000;
    this.reason = reason;
    this.setState('reconnecting');
    this.timer = setTimeout(() => this.connect(), delay * 1000);
  }
  send(text) {
    if (this.ws && this.ws.readyState === 1) { this.ws.send(text); return true; }
    return false;
  }
  close() { this.stopped = true; clearTimeout(this.timer); this.ws?.close(1000); this.setState('closed'); }
  setState(s) { this.state = s; this.handlers.onStateChange?.(s); }
}
