// The status bar: connection, source, rates, latency and clock offset, drops, per-sensor health,
// recording state, the last message. Re-rendered at most 4 times a second.
import { STATUS_NAMES } from '../protocol/coils_decoder.js';

// hello/status source.kind → what the user reads (issue: live device, replay, synthetic)
const KIND_LABELS = { replay: 'replay', synth: 'synthetic', serial: 'live · serial', usb: 'live · USB', live: 'live' };

export class StatusBar {
  constructor(app) {
    this.app = app;
    this.el = Object.fromEntries(['conn', 'source', 'rate', 'latency', 'drops', 'sensors', 'rec', 'msg'].map((k) => [k, document.getElementById(`st-${k}`)]));
    this.dirty = true;
    this.chips = [];
  }
  message(text) { this.el.msg.textContent = text; this.el.msg.title = text; }

  render() {
    const { app } = this, s = app.stats, c = app.connection;
    this.dirty = false;
    const conn = s.connection;
    let label = conn;
    if (conn === 'reconnecting') label = `reconnecting in ${Math.max(0, (c.retryAt - performance.now()) / 1000).toFixed(1)} s`;
    if (conn === 'open' && !app.hello) label = 'open, waiting for hello';
    this.el.conn.className = `st conn-${conn}`;
    this.el.conn.innerHTML = `<i class="dot"></i><b>${label}</b>`;
    this.el.conn.title = c.reason ? `last close: ${c.reason}` : '';
    if (conn === 'reconnecting') this.dirty = true; // keep the countdown moving

    const st = app.status?.source, h = app.hello;
    const rawKind = st?.kind || h?.source?.kind || '–';
    const kind = KIND_LABELS[rawKind] || rawKind;
    let state = st?.state || h?.source?.state || '';
    if (app.status?.replay?.paused && state === 'streaming') state = 'paused';
    this.el.source.innerHTML = h ? `<span class="dim">source</span> ${kind} · <span class="${state === 'streaming' || state === 'paused' ? '' : 'rec-on'}">${state}</span>` : '';
    this.el.source.title = h?.source?.uri || '';
    this.el.rate.innerHTML = `<span class="dim">rx</span> ${s.rxFps.toFixed(1)} Hz <span class="dim">draw</span> ${s.fps.toFixed(0)} fps`;
    this.el.rate.title = `frames received per second (subscribed ${app.subscribedRate()} /s of the source's ${app.hello?.rate ?? '–'} Hz) and frames drawn per second`;
    const f = (x, d = 1) => (Number.isFinite(x) ? x.toFixed(d) : '–');
    this.el.latency.innerHTML = `<span class="dim">latency</span> ${f(s.latencyMs)} ms`;
    this.el.latency.title = `end-to-end: frame received by the server → drawn here, corrected by the server clock offset ${f(s.clockOffsetMs)} ms (ping/pong, best round trip ${f(s.rttMs, 2)} ms); decode ${f(s.decodeMs, 3)} ms/message`;
    this.el.drops.title = 'dropped: frames missing from the sequence (seq gaps) · skipped: frames the server skipped for this client (slow consumer)';
    this.el.drops.innerHTML = `<span class="dim">dropped</span> ${s.dropped}<span class="dim">/skipped</span> ${s.serverSkipped}` + (s.decodeErrors ? ` <span class="rec-on">decode errors ${s.decodeErrors}</span>` : '');

    // per-sensor chips
    const info = app.info || [];
    if (this.chips.length !== info.length) {
      this.el.sensors.replaceChildren(...info.map((i) => { const e = document.createElement('span'); e.className = 'chip'; e.textContent = i.name; return e; }));
      this.chips = [...this.el.sensors.children];
    }
    const co = app.coils;
    info.forEach((i, k) => {
      if (k >= co.count) return;
      const sn = STATUS_NAMES[co.status[k]];
      this.chips[k].className = `chip ${sn}${i.group === 'unused' ? ' unused' : ''}`;
      this.chips[k].title = `${i.name} (${i.role || i.group}): ${sn}, rms ${Number.isFinite(co.rms[k]) ? co.rms[k].toFixed(2) : '–'}`;
    });

    const r = app.status?.recording;
    if (r?.active) this.el.rec.innerHTML = `<span class="rec-on">● REC</span> <span class="mono">${r.frames ?? ''}</span>`;
    else this.el.rec.innerHTML = '<span class="dim">rec off</span>';
    this.el.rec.title = r?.active ? `recording ${r.sweep || ''} in ${r.dir || ''}` : 'not recording';
  }
}
