// The target editor of the biofeedback column: a draft target set, built by placing sphere
// targets (a click in the midsagittal view while "Place by click" is on, or "At sensor": the
// chosen sensor's current position, the keyboard way), adding the midsagittal "Set target"
// contour, an optional sequence; sent to the server as a `targets` message (acked; with the
// control token when the server needs one), saved as / loaded from a JSON file. The server
// validates the set and its error text is shown as it is. Start / Pause / Resume / Stop send the
// sequence commands. Positions come from the raw coil frame, never the smoothed display.
import { parseTargetSet, targetSetToJson, parseTargetsSummary } from '../protocol/targets.js';

export class TargetEditor {
  constructor(app) {
    this.app = app;
    const $ = (id) => document.getElementById(id);
    this.el = { sensor: $('te-sensor'), radius: $('te-radius'), outer: $('te-outer'), dwell: $('te-dwell'), pick: $('te-pick'),
      atSensor: $('te-at-sensor'), contour: $('te-contour'), list: $('te-list'), seq: $('te-seq'), trials: $('te-trials'),
      trialS: $('te-trial-s'), restS: $('te-rest-s'), interleave: $('te-interleave'), send: $('te-send'), clear: $('te-clear'),
      save: $('te-save'), load: $('te-load'), loadFile: $('te-load-file'), result: $('te-result'), seqResult: $('seq-result'),
      start: $('seq-start'), pause: $('seq-pause'), resume: $('seq-resume'), stop: $('seq-stop'), mid: $('midsagittal') };
    this.draft = []; // targets in parseTargetSet's normalised shape
    this.edited = false; // the draft differs from the server's set: a new target_set does not replace it
    this.picking = false;
    const e = this.el;
    e.pick.onclick = () => this.setPicking(!this.picking);
    e.atSensor.onclick = () => this.placeAtSensor();
    e.contour.onclick = () => this.addContour();
    e.send.onclick = () => this.send();
    e.clear.onclick = () => this.clearOnServer();
    e.save.onclick = () => this.save();
    e.load.onclick = () => e.loadFile.click();
    e.loadFile.onchange = () => this.load(e.loadFile.files[0]);
    e.seq.onchange = () => { this.syncSeqInputs(); this.edited = true; };
    for (const k of ['trials', 'trialS', 'restS', 'interleave']) e[k].onchange = () => { this.edited = true; };
    e.start.onclick = () => this.seqCommand('targets_start');
    e.pause.onclick = () => this.seqCommand('targets_pause');
    e.resume.onclick = () => this.seqCommand('targets_resume');
    e.stop.onclick = () => this.seqCommand('targets_stop');
    e.mid.addEventListener('click', (ev) => this.onMidClick(ev));
    document.addEventListener('keydown', (ev) => { if (ev.key === 'Escape' && this.picking) this.setPicking(false); });
    this.syncSeqInputs();
    this.renderList();
  }

  fromHello(hello, info) {
    const keep = this.el.sensor.value;
    const usable = info.filter((s) => s.group !== 'reference' && s.group !== 'unused');
    this.el.sensor.replaceChildren(...usable.map((s) => { const o = document.createElement('option'); o.value = s.name; o.textContent = s.role ? `${s.name} (${s.role})` : s.name; return o; }));
    if (usable.some((s) => s.name === keep)) this.el.sensor.value = keep;
    const on = hello.streams.includes('targets');
    for (const b of document.querySelectorAll('#bio-editor button, #bio-editor input, #bio-editor select, #seq-controls button')) b.disabled = !on;
    this.el.contour.disabled = !on || !hello.rig;
    this.status(on ? '' : 'this server offers no targets stream');
  }

  // the server's set replaces the draft unless the draft was edited since the last send
  fromServerSet(set) {
    if (this.edited) return;
    this.draft = set ? set.targets.map((t) => ({ ...t })) : [];
    if (set?.sequence) {
      const q = set.sequence;
      this.el.seq.checked = true; this.el.trials.value = String(q.trials); this.el.trialS.value = String(q.trialS);
      this.el.restS.value = String(q.restS); this.el.interleave.checked = q.interleave;
    } else this.el.seq.checked = false;
    this.syncSeqInputs();
    this.renderList();
  }

  syncSeqInputs() { for (const k of ['trials', 'trialS', 'restS', 'interleave']) this.el[k].disabled = !this.el.seq.checked || this.el.seq.disabled; }

  setPicking(on) {
    this.picking = on;
    this.el.pick.setAttribute('aria-pressed', String(on));
    this.el.pick.classList.toggle('active', on);
    this.el.mid.classList.toggle('picking', on);
    if (on) this.status('click in the midsagittal view to place the target (Esc: cancel)');
  }

  onMidClick(ev) {
    if (!this.picking) return;
    const r = this.el.mid.getBoundingClientRect();
    const p = this.app.mid.toMm(ev.clientX - r.left, ev.clientY - r.top);
    if (!p) return;
    // the view is the y = 0 projection: the click gives x and z; y is the sensor's current
    // lateral position (the tongue coils sit near, not on, the midline), 0 without a pose
    const y = this.sensorPos(this.el.sensor.value)?.[1] ?? 0;
    this.addSphere([p.x, y, p.z]);
    this.setPicking(false);
  }

  sensorPos(name) {
    const i = (this.app.hello?.sensors || []).findIndex((s) => s.name === name);
    const c = this.app.coils; // the raw frame, not the smoothed display
    if (i < 0 || i >= c.count || c.status[i] > 1) return null;
    const p = [c.pos[i * 3], c.pos[i * 3 + 1], c.pos[i * 3 + 2]];
    return p.every(Number.isFinite) ? p : null;
  }

  placeAtSensor() {
    const p = this.sensorPos(this.el.sensor.value);
    if (!p) { this.status(`${this.el.sensor.value || 'the sensor'} has no pose in the current frame`, true); return; }
    this.addSphere(p);
  }

  params() {
    const num = (el, d) => { const v = Number(el.value); return Number.isFinite(v) ? v : d; };
    const radiusMm = num(this.el.radius, 3);
    return { radiusMm, outerMm: Math.max(radiusMm, num(this.el.outer, 8)), dwellMs: Math.max(0, num(this.el.dwell, 200)) };
  }

  uniqueName(base) {
    const names = new Set(this.draft.map((t) => t.name));
    for (let k = 1; ; k++) if (!names.has(`${base}-${k}`)) return `${base}-${k}`;
  }

  addSphere(center) {
    const sensor = this.el.sensor.value;
    const t = { name: this.uniqueName(sensor || 'target'), shape: 'sphere', sensor, center: center.map((v) => Math.round(v * 100) / 100), path: null, segments: null, ...this.params() };
    this.draft.push(t);
    this.changed(`added ${t.name} at (${t.center.map((v) => v.toFixed(1)).join(', ')}) mm; Send to score it`);
  }

  addContour() {
    const m = this.app.mid;
    if (!m.target) { this.status('set the midsagittal target first (Set target, t)', true); return; }
    const p = this.params();
    const t = { name: this.uniqueName('contour'), shape: 'contour', sensor: '', center: null, path: null, segments: Array.from(m.target, (v) => Math.round(v * 100) / 100), ...p };
    this.draft.push(t);
    this.changed(`added ${t.name} (${m.targetN} segments); Send to score it`);
  }

  remove(name) { this.draft = this.draft.filter((t) => t.name !== name); this.changed(`removed ${name}`); }

  changed(msg) { this.edited = true; this.renderList(); this.status(msg); this.app.mid.dirty = true; }

  renderList() {
    const rows = this.draft.map((t) => {
      const li = document.createElement('li');
      const where = t.shape === 'sphere' ? `(${t.center.map((v) => v.toFixed(1)).join(', ')})` : t.shape === 'path' ? t.path.kind : `${t.segments.length / 4} segments`;
      const span = document.createElement('span');
      span.textContent = `${t.name} · ${t.shape === 'contour' ? 'contour' : t.sensor} · ${where} · r ${t.radiusMm} / ${t.outerMm} mm · ${t.dwellMs} ms`;
      const b = document.createElement('button');
      b.className = 'icon'; b.textContent = '×'; b.title = `remove ${t.name}`; b.setAttribute('aria-label', `remove ${t.name}`);
      b.onclick = () => this.remove(t.name);
      li.append(span, b);
      return li;
    });
    if (!rows.length) { const li = document.createElement('li'); li.className = 'dim'; li.textContent = 'no targets in the draft'; rows.push(li); }
    this.el.list.replaceChildren(...rows);
  }

  // the draft as the protocol's JSON set (null when empty)
  setJson() {
    if (!this.draft.length) return null;
    const set = { targets: this.draft, sequence: null };
    if (this.el.seq.checked) {
      set.sequence = { order: this.draft.map((t) => t.name), trials: Math.max(1, Math.round(Number(this.el.trials.value) || 1)),
        trialS: Number(this.el.trialS.value) || 4, restS: Math.max(0, Number(this.el.restS.value) || 0), interleave: this.el.interleave.checked };
    }
    return targetSetToJson(set);
  }

  async send() {
    const json = this.setJson();
    if (!json) { this.status('the draft is empty: place a target first (Clear removes the set on the server)', true); return null; }
    return this.sendSet(json);
  }
  async clearOnServer() { this.draft = []; this.renderList(); return this.sendSet(null); }

  async sendSet(json) {
    this.status('sending…');
    const ack = await this.app.sendTargets(json);
    if (ack.ok) {
      this.edited = false;
      const n = ack.result?.targets ?? (json ? json.targets.length : 0);
      this.status(json ? `server accepted ${n} target${n === 1 ? '' : 's'}` : 'server cleared the target set');
    } else this.status(`server refused: ${ack.error || ack.code || 'no reason given'}`, true);
    return ack;
  }

  async seqCommand(name) {
    const ack = await this.app.command(name, {});
    const el = this.el.seqResult;
    if (ack.ok) {
      const s = parseTargetsSummary(ack.result);
      this.app.targets.applySummary(s);
      el.textContent = s ? `${name.slice(8)}: ${s.state}${s.trials ? ` · trial ${s.trial}/${s.trials}` : ''}` : `${name}: ok`;
      el.classList.remove('error');
    } else {
      const err = String(ack.error || ack.code || 'refused');
      el.textContent = err.startsWith(`${name}:`) ? err : `${name}: ${err}`; // the server's text often names the command already
      el.classList.add('error');
    }
    return ack;
  }

  save() {
    const json = this.setJson();
    if (!json) { this.status('nothing to save: the draft is empty', true); return; }
    const blob = new Blob([JSON.stringify(json, null, 2) + '\n'], { type: 'application/json' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob); a.download = 'targets.json';
    document.body.appendChild(a); a.click(); a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
    this.status('saved targets.json');
  }

  async load(file) {
    if (!file) return;
    try {
      const json = JSON.parse(await file.text());
      // a file holds the set itself ({"targets": …}) or a whole targets message ({"set": …})
      const set = parseTargetSet(json && json.set !== undefined ? json.set : json, file.name);
      this.edited = false; // adopt it
      this.fromServerSet(set);
      this.edited = true;
      this.status(`loaded ${set ? set.targets.length : 0} targets from ${file.name}; Send to use them`);
    } catch (e) {
      this.status(`${file.name}: ${e.message}`, true);
    }
    this.el.loadFile.value = '';
  }

  status(text, error = false) { this.el.result.textContent = text; this.el.result.classList.toggle('error', error); }

  // draft targets not on the server yet: white dashed circles in the midsagittal view
  drawDraft(ctx, X, Z, s) {
    if (!this.edited) return;
    ctx.save();
    ctx.strokeStyle = 'rgba(230, 237, 243, 0.8)'; ctx.lineWidth = 1.2; ctx.setLineDash([4, 3]);
    for (const t of this.draft) {
      if (t.shape !== 'sphere') continue;
      ctx.beginPath(); ctx.arc(X(t.center[0]), Z(t.center[2]), Math.max(1, t.radiusMm * s), 0, Math.PI * 2); ctx.stroke(); // a draft may hold a radius the server will refuse
    }
    ctx.restore();
  }
}
