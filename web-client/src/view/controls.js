// Toolbar controls and keyboard shortcuts. Replay state follows the server's status (the
// authority); acks update it at once so the buttons do not lag.
export class Controls {
  constructor(app) {
    this.app = app;
    const $ = (id) => document.getElementById(id);
    this.el = { play: $('btn-play'), seek: $('seek'), seekLabel: $('seek-label'), speed: $('speed'), record: $('btn-record'), bind: $('btn-bind'),
      target: $('btn-target'), targetClear: $('btn-target-clear'), palate: $('opt-palate'), trails: $('opt-trails'), labels: $('opt-labels'),
      help: $('btn-help'), tokenDialog: $('token-dialog'), tokenInput: $('token-input'), helpDialog: $('help-dialog'), readout: $('target-readout'),
      plotSensors: $('plot-sensors'), plotAxis: $('plot-axis'), plotWindow: $('plot-window'), webgl: $('webgl-message'), serverName: $('server-name') };
    this.paused = false; this.recording = false; this.seeking = false; this.duration = 0; this.position = 0;
    const e = this.el;
    e.play.onclick = () => this.togglePause();
    e.seek.oninput = () => { this.seeking = true; this.showPosition(Number(e.seek.value)); };
    e.seek.onchange = () => { this.seek(Number(e.seek.value)); };
    e.speed.onchange = () => app.command('speed', { factor: Number(e.speed.value) });
    e.record.onclick = () => this.toggleRecord();
    e.bind.onclick = () => this.bindPose();
    e.target.onclick = () => this.setTarget();
    e.targetClear.onclick = () => { app.mid.clearTarget(); this.updateTargetReadout(); };
    e.palate.onchange = () => app.scene?.setPalateSeeThrough(e.palate.checked);
    e.trails.onchange = () => app.scene?.setTrails(e.trails.checked);
    e.labels.onchange = () => app.scene?.setLabels(e.labels.checked);
    e.help.onclick = () => e.helpDialog.showModal();
    e.plotAxis.onchange = () => { app.plots.axis = Number(e.plotAxis.value); app.plots.rebuild(); };
    e.plotWindow.onchange = () => { app.plots.windowS = Number(e.plotWindow.value); };
    for (const b of document.querySelectorAll('[data-camera]')) b.onclick = () => app.scene?.setPreset(b.dataset.camera);
    document.addEventListener('keydown', (ev) => this.onKey(ev));
    this.setReplayEnabled(false);
  }

  showWebglMessage(reason) {
    this.el.webgl.hidden = false;
    document.getElementById('layout').classList.add('no-webgl');
    this.el.webgl.innerHTML = `<b>3D view off.</b> ${escapeHtml(reason)}<br>The midsagittal view, the plots, the status bar and the controls work without it. ` +
      'Enable hardware acceleration or WebGL in the browser settings to see the 3D view.';
    for (const id of ['opt-palate', 'opt-trails', 'opt-labels']) document.getElementById(id).disabled = true;
    for (const b of document.querySelectorAll('[data-camera]')) b.disabled = true;
  }

  fromHello(hello, info) {
    this.el.serverName.title = `${hello.server}, protocol ${1}`;
    // positions are in the head frame unless the server says otherwise (an additive hello key)
    const coords = hello.coordinates || 'head';
    document.getElementById('frame-label').textContent = coords === 'head' ? 'head frame · mm · origin upper incisor' : `${coords} frame · mm`;
    this.el.target.disabled = this.el.targetClear.disabled = !hello.rig;
    this.el.target.title = hello.rig ? 'Set the midsagittal target from the current frame (t)' : 'needs a rig (the server has none loaded)';
    const replay = hello.source?.kind === 'replay' || Boolean(hello.replay);
    this.duration = hello.replay?.duration_s || 0;
    this.el.seek.max = String(this.duration || 1);
    this.setReplayEnabled(replay, hello.replay?.seekable !== false);
    // plot sensor toggles
    const sel = new Set(this.app.plots.selected);
    const plottable = info.filter((s) => s.group !== 'unused');
    this.el.plotSensors.replaceChildren(...plottable.map((s) => {
      const b = document.createElement('button');
      b.textContent = s.name; b.style.color = s.color; b.dataset.index = String(s.index);
      b.classList.toggle('on', sel.has(s.index));
      b.onclick = () => {
        b.classList.toggle('on');
        const chosen = [...this.el.plotSensors.querySelectorAll('button.on')].map((x) => Number(x.dataset.index));
        this.app.plotSelection = chosen;
        this.app.plots.configure(info, this.app.history, chosen);
      };
      return b;
    }));
  }

  setReplayEnabled(on, seekable = true) {
    this.el.play.disabled = !on; this.el.speed.disabled = !on; this.el.seek.disabled = !on || !seekable;
    this.el.play.title = on ? 'Play/pause (space)' : 'Play/pause: replay sources only';
  }

  fromStatus(st) {
    const r = st.replay;
    if (r) {
      this.paused = Boolean(r.paused);
      this.duration = r.duration_s || this.duration;
      this.el.seek.max = String(this.duration || 1);
      this.position = r.position_s ?? this.position;
      this.positionAt = performance.now();
      if (!this.seeking) { this.el.seek.value = String(this.position); this.showPosition(this.position); }
      const sp = String(r.speed);
      if ([...this.el.speed.options].some((o) => o.value === sp) && document.activeElement !== this.el.speed) this.el.speed.value = sp;
    }
    this.recording = Boolean(st.recording?.active);
    this.renderButtons();
  }

  fromAck(name, result) {
    if (name === 'pause') this.paused = true;
    if (name === 'resume') this.paused = false;
    if (typeof result.paused === 'boolean') this.paused = result.paused;
    if (name === 'record_start') this.recording = true;
    if (name === 'record_stop') this.recording = false;
    if (name === 'seek' && typeof result.position_s === 'number') { this.position = result.position_s; this.el.seek.value = String(this.position); this.showPosition(this.position); }
    this.renderButtons();
  }

  renderButtons() {
    this.el.play.textContent = this.paused ? '▶' : '❚❚';
    this.el.play.setAttribute('aria-label', this.paused ? 'play' : 'pause');
    this.el.play.classList.toggle('active', this.paused);
    this.el.record.textContent = this.recording ? '■ Stop rec' : '● Record';
    this.el.record.classList.toggle('active', this.recording);
  }

  showPosition(p) { this.el.seekLabel.textContent = `${fmtTime(p)} / ${fmtTime(this.duration)}`; }

  async togglePause() { await this.app.command(this.paused ? 'resume' : 'pause'); }
  async seek(positionS) {
    this.seeking = false;
    const p = Math.max(0, Math.min(this.duration || positionS, positionS));
    await this.app.command('seek', { position_s: Math.round(p * 1000) / 1000 });
  }
  seekBy(ds) {
    // extrapolate the last reported position while playing
    const playing = !this.paused && this.positionAt ? (performance.now() - this.positionAt) / 1000 * Number(this.el.speed.value || 1) : 0;
    this.seek(this.position + playing + ds);
  }
  async toggleRecord() { await this.app.command(this.recording ? 'record_stop' : 'record_start'); }
  async bindPose() {
    const ack = await this.app.command('capture_bind_pose', {});
    if (ack.ok) this.app.statusBar.message('bind pose captured');
  }
  setTarget() { if (this.app.mid.setTarget()) this.updateTargetReadout(); }
  updateTargetReadout() {
    const d = this.app.mid.distance;
    this.el.readout.textContent = this.app.mid.target ? `to target: mean ${fmt(d.meanMm)} mm · max ${fmt(d.maxMm)} mm` : '';
  }

  askToken() {
    const d = this.el.tokenDialog;
    this.el.tokenInput.value = '';
    d.showModal();
    return new Promise((resolve) => {
      d.addEventListener('close', () => resolve(d.returnValue === 'ok' ? this.el.tokenInput.value.trim() : ''), { once: true });
    });
  }

  onKey(ev) {
    const tag = ev.target?.tagName;
    if (tag === 'INPUT' && ev.target.type !== 'range' && ev.target.type !== 'checkbox') return;
    if (tag === 'SELECT' || document.querySelector('dialog[open]') || ev.ctrlKey || ev.metaKey || ev.altKey) return;
    const k = ev.key;
    // space and Enter on a control of the biofeedback panel press that control, not play/pause
    if ((k === ' ' || k === 'Enter') && ev.target?.closest?.('#panel-bio')) return;
    const speeds = [...this.el.speed.options].map((o) => Number(o.value)).filter((x) => x > 0);
    const act = {
      ' ': () => this.togglePause(),
      ArrowLeft: () => this.seekBy(ev.shiftKey ? -5 : -1),
      ArrowRight: () => this.seekBy(ev.shiftKey ? 5 : 1),
      '[': () => this.stepSpeed(speeds, -1), ']': () => this.stepSpeed(speeds, 1),
      r: () => this.toggleRecord(), b: () => this.bindPose(),
      t: () => this.setTarget(), T: () => { this.app.mid.clearTarget(); this.updateTargetReadout(); },
      1: () => this.app.scene?.setPreset('front'), 2: () => this.app.scene?.setPreset('side'), 3: () => this.app.scene?.setPreset('top'),
      p: () => { this.el.palate.checked = !this.el.palate.checked; this.el.palate.onchange(); },
      l: () => { this.el.trails.checked = !this.el.trails.checked; this.el.trails.onchange(); },
      '?': () => this.el.helpDialog.showModal(),
    }[k];
    if (!act) return;
    if ((k === ' ' || k.startsWith('Arrow') || k === '[' || k === ']') && this.el.play.disabled) return;
    ev.preventDefault();
    act();
  }

  stepSpeed(speeds, dir) {
    const cur = Number(this.el.speed.value) || 1;
    let i = speeds.indexOf(cur); if (i < 0) i = speeds.indexOf(1);
    const next = speeds[Math.max(0, Math.min(speeds.length - 1, i + dir))];
    this.el.speed.value = String(next);
    this.app.command('speed', { factor: next });
  }
}

const fmt = (x) => (Number.isFinite(x) ? x.toFixed(2) : '–');
function fmtTime(s) { if (!Number.isFinite(s)) return '–'; const m = Math.floor(s / 60); return `${m}:${(s - 60 * m).toFixed(1).padStart(4, '0')}`; }
function escapeHtml(s) { return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c])); }
