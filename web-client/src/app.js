// The viewer: connection, decoding, state, the render loop and the controls. Frames are state,
// not events: every message is decoded on arrival into preallocated arrays (the mesh decoder's
// array is the tongue's GPU buffer source), and the newest state is drawn once per animation
// frame. window.emalive exposes stats and probes for tests (docs/viewer.md).
import { classify, checkHello, parseStatus, parsePalateMessage, subscribeMessage, pingMessage, commandMessage, parseMeshTopology } from './protocol/messages.js';
import { CoilFrame, decodeCoils, decodeCoilsJson, STATUS_NAMES } from './protocol/coils_decoder.js';
import { MeshDecoder } from './protocol/mesh_decoder.js';
import { KIND_TEMPLATE_MESH } from './protocol/binary_header.js';
import { parseTemplateMessage, parseTemplateStatus } from './protocol/template.js';
import { TemplatePanel } from './view/template_panel.js';
import { BvhStream } from './protocol/bvh.js';
import { ClockSync } from './protocol/clock.js';
import { CoilHistory, SeqTracker } from './state/history.js';
import { classifySensors, defaultPlotSensors } from './state/sensors.js';
import { Connection } from './net/connection.js';
import { Midsagittal } from './view/midsagittal.js';
import { Plots } from './view/plots.js';
import { StatusBar } from './view/statusbar.js';
import { Controls } from './view/controls.js';
import { parseTargetSetMessage, parseTargetsFrame, parseTargetEvent, parseTargetsSummary, targetsMessage } from './protocol/targets.js';
import { TargetState } from './state/targets.js';
import { OneEuroVec3, SMOOTHING } from './state/one_euro.js';
import { drawTargets2d } from './view/targets2d.js';
import { ScorePanel } from './view/score_panel.js';
import { TargetEditor } from './view/target_editor.js';

const HISTORY_S = 30;
const STREAMS = ['coils', 'status', 'bvh', 'mesh', 'palate', 'targets', 'template'];
const TEMPLATE_STALE_MS = 1000; // the ghost hides when no template message arrived for this long
const LATENCY_SAMPLES = 4096;
const T_RECEIVED_SLOTS = 1024; // seq → t_received of the last coil frames (the targets message has no t_received)
const nowS = () => (performance.timeOrigin + performance.now()) / 1000;

export class App {
  constructor({ wsUrl, httpBase, viewerToken, options, Scene3D, webglError }) {
    this.wsUrl = wsUrl; this.httpBase = httpBase; this.viewerToken = viewerToken; this.options = options;
    this.stats = { frames: 0, lastSeq: -1, dropped: 0, decodeMs: 0, latencyMs: NaN, fps: 0,
      rxFps: 0, meshFrames: 0, bvhFrames: 0, rendered: 0, superseded: 0, serverSkipped: 0, discontinuities: 0,
      decodeErrors: 0, palateMessages: 0, render3dMs: 0, clockOffsetMs: NaN, rttMs: NaN, reconnects: 0, connection: 'idle',
      targetFrames: 0, targetEvents: 0, targetLatencyMs: NaN, templateFrames: 0, templateMeshFrames: 0 };
    this.coils = new CoilFrame(16);
    this.mesh = new MeshDecoder(0);
    this.bvh = new BvhStream();
    this.clock = new ClockSync();
    this.seq = new SeqTracker();
    this.hello = null; this.status = null; this.topology = null;
    this.coilsNew = false; this.meshNew = false; this.receivedSinceRender = 0;
    this.pending = new Map(); this.cmdId = 0;
    this.controlToken = sessionStorage.getItem('emalive.controlToken') || '';
    // biofeedback: the server's scores, and t_received by seq to time their drawing
    this.targets = new TargetState();
    this.tRecvSeq = new Float64Array(T_RECEIVED_SLOTS).fill(-1); this.tRecv = new Float64Array(T_RECEIVED_SLOTS);
    this.targetLatency = { draw: [], draw3d: [] }; this.targetSeqFor3d = -1;
    // display-only smoothing of the drawn coils (never what is sent, scored or plotted)
    this.smooth = new OneEuroVec3(16, SMOOTHING.medium); this.smoothOn = false;
    this.displayCoils = new CoilFrame(16);
    // the template tongue (a ghost): its own mesh decoder (kind 3), the last template message,
    // the server's template status; shown while active and fresh (TEMPLATE_STALE_MS)
    this.tplMesh = new MeshDecoder(0, { kind: KIND_TEMPLATE_MESH });
    this.tpl = { status: null, sample: null, lastAt: -Infinity, meshNew: false, coilsNew: false, visible: false };

    this.mid = new Midsagittal(document.getElementById('midsagittal'), document.getElementById('mid-legend'));
    this.plots = new Plots(document.getElementById('plots'), document.getElementById('readout'));
    this.statusBar = new StatusBar(this);
    this.controls = new Controls(this);
    this.scorePanel = new ScorePanel(this.targets);
    this.editor = new TargetEditor(this);
    this.templatePanel = new TemplatePanel(this);
    this.mid.overlays.push((ctx, X, Z, s) => drawTargets2d(ctx, X, Z, s, this.targets, performance.now()),
      (ctx, X, Z, s) => this.editor.drawDraft(ctx, X, Z, s));
    this.setupSmoothing();
    this.scene = null;
    if (Scene3D) {
      try { this.scene = new Scene3D(document.getElementById('view3d')); } catch (e) { webglError = `WebGL failed to start (${e.message}).`; }
    }
    if (!this.scene) this.controls.showWebglMessage(webglError || 'WebGL is unavailable.');
    this.targets3d = null;
    if (this.scene) import('./view/targets3d.js').then((m) => { this.targets3d = new m.Targets3D(this.scene); this.targets.version++; });
    this.template3d = null;
    if (this.scene) import('./view/template3d.js').then((m) => {
      this.template3d = new m.Template3D(this.scene);
      if (this.info) this.template3d.setSensors(this.info);
      if (this.topology) this.template3d.setTopology(this.topology, this.tplMesh.positions);
      this.tpl.meshNew = this.tplMesh.keyframes > 0; this.tpl.coilsNew = Boolean(this.tpl.sample); // drawTemplate applies the visibility
    });

    this.connection = new Connection(this.wsUrl, {
      onOpen: () => {},
      onMessage: (d) => this.onMessage(d),
      onClose: (code, reason) => this.onClose(code, reason),
      onStateChange: (s) => { this.stats.connection = s; this.statusBar.dirty = true; },
    });
    this.fpsWindow = { t: performance.now(), rendered: 0, received: 0 };
    this.decodeAcc = 0; this.decodeCount = 0;
    this.lastPlot = 0; this.lastStatusBar = 0;
    this.expose();
    this.connection.connect();
    requestAnimationFrame((t) => this.frame(t));
  }

  // ---- messages
  onMessage(data) {
    try {
      const m = classify(data);
      if (m.kind === 'binary') return this.onBinary(m.data);
      if (m.kind === 'bvh') { if (this.bvh.push(m.text) === 'frame') this.stats.bvhFrames++; return; }
      const msg = m.msg;
      switch (msg.type) {
        case 'hello': return this.onHello(msg);
        case 'status': this.status = msg; this.statusInfo = parseStatus(msg); this.stats.serverSkipped = this.statusInfo.clientSkipped; this.statusBar.dirty = true; this.controls.fromStatus(msg);
          if (msg.targets) this.targets.applySummary(parseTargetsSummary(msg.targets));
          if (msg.template) this.tpl.status = parseTemplateStatus(msg.template);
          return;
        case 'target_set': { const m2 = parseTargetSetMessage(msg); this.targets.applySet(m2); this.editor.fromServerSet(m2.set); this.mid.dirty = true; return; }
        case 'targets': this.targets.applyFrame(parseTargetsFrame(msg)); this.stats.targetFrames++; return;
        case 'target_event': this.targets.applyEvent(parseTargetEvent(msg), performance.now()); this.stats.targetEvents++; return;
        case 'template': this.tpl.sample = parseTemplateMessage(msg); this.tpl.lastAt = performance.now(); this.tpl.coilsNew = true; this.stats.templateFrames++; return;
        case 'palate': { const p = parsePalateMessage(msg); this.livePalate = p; this.stats.palateMessages++; this.mid.setLivePalate(p.contour); return; }
        case 'coils': { const t0 = performance.now(); decodeCoilsJson(msg, this.coils); this.afterCoils(performance.now() - t0); return; }
        case 'pong': this.clock.addSample(msg.t_client, msg.t_server, nowS()); this.stats.clockOffsetMs = this.clock.offset * 1000; this.stats.rttMs = this.clock.rtt * 1000; return;
        case 'ack': return this.onAck(msg);
        case 'error': this.statusBar.message(`server: ${msg.code}: ${msg.message}`); return;
        default: return; // newer message types: ignored (protocol.md: additions keep the version)
      }
    } catch (e) {
      this.stats.decodeErrors++;
      this.statusBar.message(e.message);
      console.warn(e);
    }
  }

  onBinary(buf) {
    const t0 = performance.now();
    const kind = new Uint8Array(buf, 0, Math.min(1, buf.byteLength))[0];
    if (kind === 2) {
      try { this.mesh.decode(buf); } catch (e) { this.resubscribeForKeyframe(); throw e; }
      this.stats.meshFrames++;
      this.meshNew = true;
      this.decodeAcc += performance.now() - t0; this.decodeCount++;
      return;
    }
    if (kind === KIND_TEMPLATE_MESH) { // always a float32 keyframe: nothing to resynchronise after an error
      this.tplMesh.decode(buf);
      this.stats.templateMeshFrames++;
      this.tpl.lastAt = performance.now(); this.tpl.meshNew = true;
      this.decodeAcc += performance.now() - t0; this.decodeCount++;
      return;
    }
    decodeCoils(buf, this.coils);
    this.afterCoils(performance.now() - t0);
  }

  afterCoils(decodeMs) {
    const h = this.coils.header;
    const step = Math.max(1, Math.round((this.hello?.rate || 200) / this.subscribedRate()));
    this.seq.push(h.seq, step, (this.hello?.rate || 200) * 2, performance.now());
    this.stats.frames++;
    this.stats.lastSeq = h.seq;
    this.stats.dropped = this.seq.gaps;
    this.stats.discontinuities = this.seq.discontinuities;
    this.decodeAcc += decodeMs; this.decodeCount++;
    this.fpsWindow.received++;
    const slot = h.seq % T_RECEIVED_SLOTS;
    this.tRecvSeq[slot] = h.seq; this.tRecv[slot] = h.tReceived;
    if (this.smoothOn) { // every frame goes through the filter, also those superseded before a draw
      this.displayCoils.copyFrom(this.coils);
      this.smooth.filter(this.coils.pos, h.tDevice, this.displayCoils.pos, this.coils.count);
    }
    if (this.history) {
      if (this.seq.discontinuities !== this.lastDisc) { this.history.clear(); this.scene?.clearTrails(); this.smooth.reset(); this.lastDisc = this.seq.discontinuities; }
      this.history.push(h.tDevice, this.coils.pos);
    }
    if (this.coilsNew) this.stats.superseded++;
    this.coilsNew = true;
  }

  async onHello(msg) {
    this.hello = checkHello(msg);
    if (this.hadSession) this.stats.reconnects++; // sessions after the first one
    this.hadSession = true;
    if (/^connection closed/.test(this.statusBar.el.msg.textContent)) this.statusBar.message(''); // reconnected
    this.connection.helloReceived();
    this.seq.reset(); this.lastDisc = 0; this.clock.reset();
    this.livePalate = null; this.mid.setLivePalate(null);
    this.targets.reset(); // the server sends its target_set right after the subscribe
    this.tpl.status = null; this.tpl.sample = null; this.tpl.lastAt = -Infinity; // a new session: its status tells
    this.info = classifySensors(this.hello.sensors, this.hello.referenceSensors);
    this.history = new CoilHistory(this.info.length, Math.ceil(HISTORY_S * this.subscribedRate() * 1.2) + 16);
    const keep = (this.plotSelection || []).filter((i) => i < this.info.length);
    this.plots.configure(this.info, this.history, keep.length ? keep : defaultPlotSensors(this.info));
    this.controls.fromHello(this.hello, this.info);
    this.editor.fromHello(this.hello, this.info);
    this.templatePanel.fromHello(this.hello);
    this.template3d?.setSensors(this.info);
    this.mid.setSensors(this.info);
    this.scene?.setSensors(this.info);
    this.statusBar.dirty = true;
    this.connection.send(subscribeMessage({ streams: this.streams(), format: this.options.format, rate: this.subscribedRate(), meshEncoding: this.options.meshEncoding }));
    this.startPings();
    if (this.hello.rig) await this.loadTopology(this.hello.rig);
    else { this.topology = null; this.mid.setTopology(null); this.scene?.setTopology(null); }
  }

  // the streams this viewer wants of those hello offers (targets only from servers that score)
  streams() { return STREAMS.filter((s) => this.hello.streams.includes(s) && (s !== 'mesh' || this.hello.rig)); }

  subscribedRate() { return Math.min(this.options.rate, this.hello?.rate || this.options.rate); }

  async loadTopology(rig) {
    const url = new URL(rig.mesh || '/api/mesh', this.httpBase);
    if (this.viewerToken) url.searchParams.set('token', this.viewerToken);
    try {
      const r = await fetch(url);
      if (!r.ok) throw new Error(`GET ${url.pathname}: HTTP ${r.status}`);
      this.topology = parseMeshTopology(await r.json());
    } catch (e) {
      this.statusBar.message(`mesh topology: ${e.message}`);
      this.topology = null;
      return;
    }
    if (this.mesh.vertexCount !== this.topology.tongue.vertexCount) this.mesh.resize(this.topology.tongue.vertexCount);
    // seed with the rest pose until the first mesh message arrives
    if (this.stats.meshFrames === 0) this.mesh.positions.set(this.topology.tongue.vertices);
    this.scene?.setTopology(this.topology, this.mesh.positions);
    if (this.tplMesh.vertexCount !== this.topology.tongue.vertexCount) this.tplMesh.resize(this.topology.tongue.vertexCount);
    this.template3d?.setTopology(this.topology, this.tplMesh.positions);
    this.tpl.meshNew = this.tplMesh.keyframes > 0;
    this.mid.setTopology(this.topology);
    this.mid.update(this.mesh.positions, this.stats.meshFrames ? this.mesh.jaw : IDENTITY_JAW);
    this.meshNew = true;
  }

  resubscribeForKeyframe() {
    // the decoder refuses deltas after an error; a fresh subscribe makes the server send a
    // keyframe. At most once a second: the deltas still in flight fail too, and the server
    // closes clients that send too many messages.
    if (!this.hello) return;
    const now = performance.now();
    if (now - (this.lastResubscribe || -Infinity) < 1000) return;
    this.lastResubscribe = now;
    this.connection.send(subscribeMessage({ streams: this.streams(), format: this.options.format, rate: this.subscribedRate(), meshEncoding: this.options.meshEncoding }));
  }

  startPings() {
    clearInterval(this.pingTimer);
    const ping = () => this.connection.send(pingMessage(nowS()));
    ping(); setTimeout(ping, 150); setTimeout(ping, 400);
    this.pingTimer = setInterval(ping, 2000);
  }

  onClose(code, reason) {
    clearInterval(this.pingTimer);
    for (const [, p] of this.pending) p.resolve({ ok: false, error: 'connection closed' });
    this.pending.clear();
    this.statusBar.message(`connection closed (${code}${reason ? `: ${reason}` : ''})`);
    this.bvh.reset();
  }

  // ---- commands
  command(name, args = {}) {
    return this.acked(name, (id, token) => commandMessage(id, name, args, token));
  }

  // a `targets` message (docs/biofeedback.md): acked like a command, with the control token
  sendTargets(setJson) {
    return this.acked('targets', (id, token) => targetsMessage(id, setJson, token));
  }

  // Sends a message built by build(id, token) and resolves with its ack: the control token is
  // asked for when the server needs one, and forgotten when the server refuses it.
  async acked(name, build) {
    if (!this.hello) return { ok: false, error: 'not connected' };
    if (!this.hello.commandsEnabled) {
      const error = 'commands are disabled on this server (no control token is configured)';
      this.statusBar.message(`${name}: ${error}`);
      return { ok: false, error };
    }
    if (this.hello.tokenRequired && !this.controlToken) {
      const t = await this.controls.askToken();
      if (!t) return { ok: false, error: 'no control token' };
      this.controlToken = t; sessionStorage.setItem('emalive.controlToken', t);
    }
    const id = `c${++this.cmdId}`;
    const p = new Promise((resolve) => this.pending.set(id, { resolve, name }));
    if (!this.connection.send(build(id, this.hello.tokenRequired ? this.controlToken : undefined))) {
      this.pending.delete(id); return { ok: false, error: 'not connected' };
    }
    setTimeout(() => { if (this.pending.has(id)) { this.pending.get(id).resolve({ ok: false, error: 'no ack within 5 s' }); this.pending.delete(id); } }, 5000);
    const ack = await p;
    if (!ack.ok) {
      this.statusBar.message(`${name}: ${ack.error}`);
      if (/unauthori[sz]ed|token/i.test(ack.error || '')) { this.controlToken = ''; sessionStorage.removeItem('emalive.controlToken'); }
    } else this.statusBar.message('');
    return ack;
  }

  // a template_start / template_stop ack: shown or hidden at once, not at the next status
  templateFromAck(t) {
    this.tpl.status = { ...(this.tpl.status || {}), ...t };
    if (!t.active) { this.tpl.sample = null; this.tpl.lastAt = -Infinity; }
  }

  // the ghost is shown while the server says the template plays and its messages keep coming
  templateShown(now) {
    const T = this.tpl;
    return T.status?.active !== false && now - T.lastAt < TEMPLATE_STALE_MS;
  }

  drawTemplate(now) {
    const T = this.tpl, g3 = this.template3d;
    if (this.topology && g3 && g3.attr && g3.attr.array !== this.tplMesh.positions) g3.setTopology(this.topology, this.tplMesh.positions); // the decoder reallocated
    if (T.meshNew && this.topology) {
      if (this.tplMesh.vertexCount === this.topology.tongue.vertexCount) { g3?.meshChanged(); this.mid.updateGhost(this.tplMesh.positions); }
      else this.statusBar.message(`template mesh: ${this.tplMesh.vertexCount} vertices, /api/mesh's tongue has ${this.topology.tongue.vertexCount}`);
      T.meshNew = false;
    }
    if (T.coilsNew && T.sample) { g3?.setCoils(T.sample); this.mid.setGhostCoils(T.sample); T.coilsNew = false; }
    const vis = this.templateShown(now);
    if (vis !== T.visible || (g3 && g3.group.visible !== vis)) { T.visible = vis; g3?.setVisible(vis); this.mid.setGhostVisible(vis); }
  }

  onAck(msg) {
    const p = this.pending.get(msg.id);
    if (!p) return;
    this.pending.delete(msg.id);
    p.resolve(msg);
    if (msg.ok && p.name === 'seek') this.seq.expectJump(performance.now());
    if (msg.ok) this.controls.fromAck(p.name, msg.result || {});
  }

  // ---- render loop
  frame(t) {
    requestAnimationFrame((tt) => this.frame(tt));
    let drew = false;
    if (this.topology && this.scene && this.scene.tongueAttr && this.scene.tongueAttr.array !== this.mesh.positions
        && this.mesh.vertexCount === this.topology.tongue.vertexCount) {
      this.scene.setTopology(this.topology, this.mesh.positions); // the decoder reallocated (vertex count changed)
    }
    if (this.meshNew && this.topology) {
      this.scene?.tongueChanged();
      this.scene?.setJaw(this.mesh.jaw);
      this.mid.update(this.mesh.positions, this.mesh.jaw);
      this.meshNew = false;
      drew = true;
    }
    const drawn = this.smoothOn ? this.displayCoils : this.coils;
    if (this.coilsNew) {
      this.scene?.setCoils(drawn);
      this.coilsNew = false;
      drew = true;
      if (this.clock.ready) {
        this.stats.latencyMs = this.clock.latency(nowS(), this.coils.header.tReceived) * 1000;
      }
    }
    const T = this.targets, now = performance.now();
    this.drawTemplate(now);
    const targetsNew = T.frameNew;
    if (targetsNew || T.version !== this.targetsVersion || T.anyCue(now)) {
      this.targetsVersion = T.version; T.frameNew = false;
      if (this.targets3d) { this.targets3d.setSet(T.set, T.setKey); this.targets3d.update(T, now); }
      this.mid.dirty = true;
    }
    if (drew || this.mid.dirty) this.mid.draw(drawn);
    if (targetsNew && T.frame) { this.recordTargetLatency('draw', T.frame.seq); if (this.targets3d) this.targetSeqFor3d = T.frame.seq; }
    let drew3d = false;
    if (this.scene) {
      const r0 = performance.now();
      drew3d = this.scene.render();
      if (drew3d) this.stats.render3dMs = performance.now() - r0;
      if (drew3d && this.targetSeqFor3d >= 0) { this.recordTargetLatency('draw3d', this.targetSeqFor3d); this.targetSeqFor3d = -1; }
    }
    if (drew) { this.stats.rendered++; this.fpsWindow.rendered++; }
    if (drew3d) { this.stats.rendered3d = (this.stats.rendered3d || 0) + 1; }
    if (t - this.fpsWindow.t >= 1000) {
      const dt = (t - this.fpsWindow.t) / 1000;
      this.stats.fps = this.fpsWindow.rendered / dt; this.stats.rxFps = this.fpsWindow.received / dt;
      // mean decode time per message over the last second (performance.now() is coarse, ~0.1 ms)
      if (this.decodeCount) this.stats.decodeMs = this.decodeAcc / this.decodeCount;
      // A software rasteriser competes with decoding for the CPU: when frames queue up (latency
      // grows) draw the 3D view less often, and more often again once the queue has drained.
      if (this.scene?.software && Number.isFinite(this.stats.latencyMs)) {
        const sc = this.scene;
        if (this.stats.latencyMs > 80) sc.minIntervalMs = Math.min(1000, sc.minIntervalMs * (this.stats.latencyMs > 250 ? 2.5 : 1.6));
        else if (this.stats.latencyMs < 30) sc.minIntervalMs = Math.max(50, sc.minIntervalMs / 1.2);
        this.stats.render3dIntervalMs = sc.minIntervalMs;
      }
      this.decodeAcc = 0; this.decodeCount = 0;
      this.fpsWindow = { t, rendered: 0, received: 0 };
      this.statusBar.dirty = true;
    }
    if (t - this.lastPlot > 66) { this.plots.update(this.coils, STATUS_NAMES); this.lastPlot = t; this.controls.updateTargetReadout(); this.scorePanel.render(now); this.templatePanel.render(); this.showSmoothingDelay(); }
    if (t - this.lastStatusBar > 250 && this.statusBar.dirty) { this.statusBar.render(); this.lastStatusBar = t; }
  }

  // Feedback latency of a scored frame: from its arrival at the server (t_received of the coil
  // frame with the same seq) to now, in the animation frame that drew it, on the server clock.
  recordTargetLatency(which, seq) {
    const slot = seq % T_RECEIVED_SLOTS;
    if (this.tRecvSeq[slot] !== seq || !this.clock.ready) return;
    const ms = this.clock.latency(nowS(), this.tRecv[slot]) * 1000;
    const a = this.targetLatency[which];
    if (a.length >= LATENCY_SAMPLES) a.shift();
    a.push(ms);
    if (which === 'draw') this.stats.targetLatencyMs = ms;
  }

  setupSmoothing() {
    const box = document.getElementById('opt-smooth'), strength = document.getElementById('opt-smooth-strength');
    this.smoothEl = document.getElementById('smooth-delay');
    const apply = () => {
      this.smooth.setParams(SMOOTHING[strength.value] || SMOOTHING.medium);
      this.smoothOn = box.checked;
      if (this.smoothOn) this.displayCoils.copyFrom(this.coils);
      this.scene?.clearTrails(); this.coilsNew = true;
      this.showSmoothingDelay();
    };
    box.onchange = apply; strength.onchange = apply;
    apply();
  }

  showSmoothingDelay() {
    if (!this.smoothOn) { this.smoothEl.textContent = 'off'; this.smoothEl.title = ''; return; }
    const tongue = (this.info || []).filter((s) => s.group === 'tongue').map((s) => s.index);
    const d = this.smooth.delayMs(tongue.length ? tongue : undefined);
    this.smoothEl.textContent = `+${Number.isFinite(d) ? d.toFixed(0) : '–'} ms`;
    this.smoothEl.title = `delay the filter adds to the drawn tongue coils now (≤ ${this.smooth.maxDelayMs().toFixed(0)} ms at rest); scores are computed by the server on the raw poses`;
  }

  // ---- test and debugging probes
  expose() {
    const app = this;
    window.emalive = {
      stats: this.stats,
      get hello() { return app.hello; },
      get status() { return app.status; },
      tongueVertexCount: () => app.mesh.vertexCount,
      tongueVertices: () => Array.from(app.mesh.positions),
      tongueVertexChecksum: () => { let s = 0; const p = app.mesh.positions; for (let i = 0; i < p.length; i++) s += p[i] * ((i % 7) + 1); return s; },
      recentSeqs: () => app.seq.recent.slice(),
      coils: () => ({ seq: app.coils.header.seq, tDevice: app.coils.header.tDevice, pos: Array.from(app.coils.pos.subarray(0, app.coils.count * 3)), status: Array.from(app.coils.status.subarray(0, app.coils.count)) }),
      bvhPose: () => (app.bvh.pose ? { names: app.bvh.header.joints.map((j) => j.name), pos: Array.from(app.bvh.pose.pos), axis: Array.from(app.bvh.pose.axis) } : null),
      targetDistance: () => ({ ...app.mid.distance }),
      midsagittalSegments: () => app.mid.tongueN,
      palateContour: () => ({ source: app.mid.palateSource, points: app.mid.palateLine ? Array.from(app.mid.palateLine) : [] }),
      jawContour: () => (app.mid.jawLine ? Array.from(app.mid.jawLine) : []),
      injectMessage: (text) => app.onMessage(text),
      webgl: () => Boolean(app.scene),
      command: (name, args) => app.command(name, args),
      targets: () => ({ set: app.targets.set, state: app.targets.state, trial: app.targets.trial, trials: app.targets.trials,
        frame: app.targets.frame, trialRows: app.targets.trialRows.slice(), summary: Object.fromEntries(app.targets.summary) }),
      targetLatency: () => ({ draw: app.targetLatency.draw.slice(), draw3d: app.targetLatency.draw3d.slice() }),
      glRenderer: () => (app.scene ? app.scene.rendererName() : ''),
      midsagittalPixel: (x, z) => app.mid.toPx(x, z),
      sendTargets: (set) => app.sendTargets(set),
      // the template tongue: status, the last template message, what is drawn of the ghost
      template: () => {
        const T = app.tpl, g = app.template3d?.info() || { visible: false, meshVisible: false, rings: 0 };
        const p = app.tplMesh.positions;
        let checksum = 0; for (let i = 0; i < p.length; i++) checksum += p[i] * ((i % 7) + 1);
        return { status: T.status, shown: T.visible,
          sample: T.sample ? { seq: T.sample.seq, tTemplate: T.sample.tTemplate, sample: T.sample.sample, loop: T.sample.loop, sensors: T.sample.sensors.length } : null,
          ghost: { ...g, vertexCount: app.tplMesh.keyframes ? app.tplMesh.vertexCount : 0, checksum, midSegments: T.visible ? app.mid.ghostN : 0,
            midCoils: T.visible && app.mid.ghostCoils ? app.mid.ghostCoils.sensors.filter((c) => c.status <= 1 && !app.mid.ghostSkip.has(c.name)).length : 0 },
          frames: app.stats.templateFrames, meshFrames: app.stats.templateMeshFrames };
      },
      templateStart: (file, loop = true) => { app.templatePanel.el.file.value = file; app.templatePanel.el.loop.checked = loop; return app.templatePanel.start(); },
    };
  }
}

const IDENTITY_JAW = Float32Array.from([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]);
