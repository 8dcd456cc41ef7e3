// End-to-end: the template tongue in the viewer (docs/biofeedback.md "The template tongue",
// docs/viewer.md). Makes a recording first: `emalive serve --record DIR` on its built-in replay for
// about 3 s, stopped with SIGTERM (DIR/0001.amp); then `emalive serve --config CFG` with
// {"recording":{"dir":DIR}} and a page in headless Chromium at 1280x720. Through the page's own
// controls: 0001.amp started from the Template group is acked, template mesh messages (kind 3) and
// template messages arrive, the ghost is drawn (3D mesh and coil rings, midsagittal cut), its
// time advances; a bad file name shows the server's error; no template message for 1 s (replay
// paused) hides the ghost; Stop hides it; the group works by keyboard and fits 1280x720.
// Screenshots: viewer-template-*.png in the artefacts folder; logs serve-template*.log.
// Called by run.mjs after its own tests; returns {passed, failed, skipped}.
import { existsSync, mkdtempSync, rmSync, writeFileSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch } from './browser.mjs';
import { runOnPage, runStandalone, Skip } from './page_tests.mjs';
import { DIST, freePort, ServerProcess } from './server.mjs';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
function assert(cond, msg) { if (!cond) throw new Error(msg); }

async function waitFor(page, fn, arg, timeoutMs, what) {
  try { await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 50 }); }
  catch {
    const t = await page.evaluate(() => window.emalive?.template?.()).catch(() => '?');
    throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}; template: ${JSON.stringify(t)}; result: ${await page.textContent('#tpl-result').catch(() => '?')}`);
  }
}
const probe = (page) => page.evaluate(() => window.emalive.template());

const tests = [];
const test = (name, fn) => tests.push({ name, fn });
export const templateTestCount = () => tests.length;
let ctx; // {page, artifacts, hello}

test('the viewer subscribes to the template stream hello offers; the Template group is enabled', async () => {
  const { page } = ctx;
  await waitFor(page, () => window.emalive?.hello && window.emalive.stats.frames > 30, null, 20000, '30 frames');
  ctx.hello = await page.evaluate(() => window.emalive.hello);
  if (!ctx.hello.streams.includes('template')) throw new Skip(`hello.streams has no 'template' (${ctx.hello.streams.join(', ')})`);
  const dis = await page.$$eval('#bio-template input, #bio-template button', (l) => l.filter((e) => e.disabled).map((e) => e.id));
  assert(dis.length === 0, `disabled: ${dis.join(', ')}`);
  const t = await probe(page);
  assert(!t.shown && t.frames === 0, `a ghost before any template: ${JSON.stringify(t)}`);
});

test('Start with 0001.amp: acked, template mesh and template messages arrive, the ghost is drawn', async () => {
  const { page } = ctx;
  await page.fill('#tpl-file', '0001.amp');
  await page.check('#tpl-loop');
  await page.click('#tpl-start');
  await waitFor(page, () => /playing|template_start/.test(document.getElementById('tpl-result').textContent), null, 6000, 'the ack');
  const result = await page.textContent('#tpl-result');
  assert(/^playing 0001\.amp · \d+\.\d\d s · looping$/.test(result), `after Start: '${result}'`);
  assert(!(await page.$eval('#tpl-result', (e) => e.classList.contains('error'))), 'the result is marked as an error');
  await waitFor(page, () => window.emalive.template().frames > 10 && window.emalive.template().shown, null, 6000, 'template messages');
  const t = await probe(page);
  assert(t.status.active === true && t.status.file === '0001.amp' && t.status.durationS > 1, `status ${JSON.stringify(t.status)}`);
  assert(t.sample.sensors === ctx.hello.sensors.length, `template sensors ${t.sample.sensors}, hello ${ctx.hello.sensors.length}`);
  if (!ctx.hello.rig) { console.log('# no rig: no template mesh (coils only)'); return; }
  await waitFor(page, () => window.emalive.template().meshFrames > 10, null, 6000, 'template mesh messages (kind 3)');
  // the 3D view renders a few times a second on a software rasteriser: give it a moment
  await waitFor(page, () => { const g = window.emalive.template().ghost; return g.meshVisible && g.midSegments > 0 && g.rings > 0 && g.midCoils > 0; }, null, 6000, 'the ghost drawn');
  const g = (await probe(page)).ghost;
  assert(g.vertexCount === ctx.hello.rig.tongue_vertices, `ghost has ${g.vertexCount} vertices, hello.rig ${ctx.hello.rig.tongue_vertices}`);
  assert(Number.isFinite(g.checksum), 'ghost vertices not finite');
  const stats = await page.evaluate(() => ({ ...window.emalive.stats }));
  assert(stats.decodeErrors === 0, `${stats.decodeErrors} decode errors`);
  // the ghost moves (a recorded production) and is not the live tongue
  const c0 = g.checksum;
  await waitFor(page, (c) => window.emalive.template().ghost.checksum !== c, c0, 3000, 'the ghost to move');
  const live = await page.evaluate(() => window.emalive.tongueVertexChecksum());
  assert(Math.abs(live - (await probe(page)).ghost.checksum) > 1e-3, 'the ghost equals the live tongue');
  const legend = await page.textContent('#mid-legend');
  assert(/template/.test(legend), `midsagittal legend '${legend}'`);
  console.log(`# ghost: ${g.vertexCount} vertices, ${g.midSegments} midsagittal segments, ${g.rings} coil rings; ${stats.templateMeshFrames} kind-3 and ${stats.templateFrames} template messages so far`);
  await sleep(700);
  await page.locator('#panel-3d').screenshot({ path: join(ctx.artifacts, 'viewer-template-3d.png') });
  await page.locator('#panel-mid').screenshot({ path: join(ctx.artifacts, 'viewer-template-midsagittal.png') });
  await page.screenshot({ path: join(ctx.artifacts, 'viewer-template-page.png') });
});

test('the template time advances (t_template / duration in the Template group)', async () => {
  const { page } = ctx;
  const read = async () => { const s = await page.textContent('#tpl-time'); const m = s.match(/^(\d+\.\d\d) \/ (\d+\.\d\d) s/); return { s, t: m && Number(m[1]), d: m && Number(m[2]) }; };
  const a = await read(), p0 = await probe(page);
  await sleep(700);
  const b = await read(), p1 = await probe(page);
  assert(a.t !== null && b.t !== null, `time readouts '${a.s}', '${b.s}'`);
  assert(b.d === a.d && Math.abs(b.d - p1.status.durationS) < 0.006, `duration ${a.d} / ${b.d}, status ${p1.status.durationS}`);
  assert(b.t !== a.t && b.t <= b.d + 1e-9, `time ${a.t} → ${b.t} (duration ${b.d})`);
  // t_template of the messages: forward, or wrapped round with the loop count up
  const fwd = p1.sample.loop > p0.sample.loop || (p1.sample.loop === p0.sample.loop && p1.sample.tTemplate > p0.sample.tTemplate);
  assert(fwd, `template ${JSON.stringify(p0.sample)} → ${JSON.stringify(p1.sample)}`);
  assert(p1.sample.seq > p0.sample.seq, 'template seq did not advance');
});

test('a bad file name shows the server\'s error; the template playing goes on', async () => {
  const { page } = ctx;
  await page.fill('#tpl-file', 'no-such-recording.amp');
  await page.click('#tpl-start');
  await waitFor(page, () => document.getElementById('tpl-result').classList.contains('error'), null, 6000, 'the refusal');
  const text = await page.textContent('#tpl-result');
  assert(/^template_start: .*no-such-recording\.amp/.test(text), `result '${text}'`);
  const before = (await probe(page)).frames;
  await sleep(400);
  const t = await probe(page);
  assert(t.shown && t.frames > before && t.status.file === '0001.amp', `after the refusal: ${JSON.stringify(t)}`);
  // an empty name is refused by the page itself
  await page.fill('#tpl-file', '  ');
  await page.click('#tpl-start');
  assert(/enter a recording/.test(await page.textContent('#tpl-result')), await page.textContent('#tpl-result'));
});

test('no template message for 1 s hides the ghost (replay paused); it comes back on resume', async () => {
  const { page } = ctx;
  if (!ctx.hello.replay) throw new Error('no replay: cannot stop the frames');
  assert((await page.evaluate(() => window.emalive.command('pause'))).ok, 'pause');
  // Resumed whatever happens here: the later tests need the live frames.
  try {
    await waitFor(page, () => !window.emalive.template().shown, null, 4000, 'the ghost to hide');
    const t = await probe(page);
    assert(t.status.active === true, `the status still says active: ${JSON.stringify(t.status)}`);
    assert(!t.ghost.visible && t.ghost.midSegments === 0, `ghost while stale: ${JSON.stringify(t.ghost)}`);
    // The panel's text is rendered on the page's next plot tick, after the ghost's visibility.
    await waitFor(page, () => /not shown/.test(document.getElementById('tpl-time').textContent), null, 2000,
      `'not shown' in the Template group's time (${await page.textContent('#tpl-time')})`);
  } finally {
    assert((await page.evaluate(() => window.emalive.command('resume'))).ok, 'resume');
  }
  await waitFor(page, () => window.emalive.template().shown, null, 4000, 'the ghost back');
});

test('Stop hides the ghost', async () => {
  const { page } = ctx;
  await page.click('#tpl-stop');
  await waitFor(page, () => /stopped|template_stop/.test(document.getElementById('tpl-result').textContent), null, 6000, 'the stop ack');
  assert((await page.textContent('#tpl-result')) === 'template stopped', await page.textContent('#tpl-result'));
  await waitFor(page, () => !window.emalive.template().shown, null, 2000, 'the ghost to hide');
  const frames = (await probe(page)).frames;
  await sleep(1200);
  const t = await probe(page);
  assert(!t.shown && !t.ghost.visible && !t.ghost.meshVisible && t.ghost.rings === 0 && t.ghost.midSegments === 0, `after Stop: ${JSON.stringify(t)}`);
  assert(t.status.active === false, `status ${JSON.stringify(t.status)}`);
  assert(t.frames === frames, `${t.frames - frames} template messages after Stop`);
  assert((await page.textContent('#tpl-time')) === '–', `time '${await page.textContent('#tpl-time')}'`);
  assert(!/template/.test(await page.textContent('#mid-legend')), 'legend still lists the template');
  await page.locator('#panel-3d').screenshot({ path: join(ctx.artifacts, 'viewer-template-stopped-3d.png') });
});

test('keyboard: Tab reaches the Template group; Enter in the file field starts, Space on Stop stops (no play/pause)', async () => {
  const { page } = ctx;
  const paused0 = await page.evaluate(() => window.emalive.status?.replay?.paused);
  await page.focus('#tpl-file');
  await page.fill('#tpl-file', '0001.amp');
  const order = [];
  for (let k = 0; k < 4; k++) { await page.keyboard.press('Tab'); order.push(await page.evaluate(() => document.activeElement.id)); }
  assert(order.slice(0, 3).join() === 'tpl-loop,tpl-start,tpl-stop', `tab order from the file field: ${order.join(', ')}`);
  await page.focus('#tpl-file');
  await page.keyboard.press('Enter');
  await waitFor(page, () => /^playing/.test(document.getElementById('tpl-result').textContent), null, 6000, 'the start by Enter');
  await waitFor(page, () => window.emalive.template().shown, null, 4000, 'the ghost');
  await page.focus('#tpl-stop');
  await page.keyboard.press(' ');
  await waitFor(page, () => document.getElementById('tpl-result').textContent === 'template stopped', null, 6000, 'the stop by Space');
  await waitFor(page, () => !window.emalive.template().shown, null, 2000, 'the ghost to hide');
  await sleep(300);
  assert((await page.evaluate(() => window.emalive.status?.replay?.paused)) === paused0, 'Space toggled play/pause');
  // typing in the field is not taken for shortcuts (r = record)
  await page.focus('#tpl-file');
  await page.fill('#tpl-file', '');
  await page.keyboard.type('rb0001.amp');
  await sleep(300);
  const rec = await page.evaluate(() => window.emalive.status?.recording?.active);
  assert(!rec, 'typing r in the file field started a recording');
  assert((await page.inputValue('#tpl-file')) === 'rb0001.amp', 'typed text');
});

test('the Template group at 1280x720: inside the window, nothing overflows', async () => {
  const { page } = ctx;
  await page.setViewportSize({ width: 1280, height: 720 });
  await page.locator('#bio-template').scrollIntoViewIfNeeded();
  await sleep(300);
  const r = await page.evaluate(() => {
    const b = (s) => { const x = document.querySelector(s).getBoundingClientRect(); return { s, x: x.left, y: x.top, r: x.right, b: x.bottom, w: x.width, h: x.height }; };
    const d = document.documentElement;
    return { W: innerWidth, H: innerHeight, sw: d.scrollWidth, sh: d.scrollHeight, panel: b('#panel-bio'),
      boxes: ['#tpl-file', '#tpl-loop', '#tpl-start', '#tpl-stop', '#tpl-time', '#tpl-result'].map(b) };
  });
  assert(r.sw <= r.W && r.sh <= r.H, `page ${r.sw}x${r.sh} in ${r.W}x${r.H}`);
  for (const b of r.boxes) {
    assert(b.w > 0 && b.x >= r.panel.x - 0.5 && b.r <= r.panel.r + 0.5 && b.y >= r.panel.y - 0.5 && b.b <= Math.min(r.H, r.panel.b) + 0.5,
      `${b.s} at (${b.x}, ${b.y})–(${b.r}, ${b.b}), panel (${r.panel.x}, ${r.panel.y})–(${r.panel.r}, ${r.panel.b})`);
  }
  await page.locator('#panel-bio').screenshot({ path: join(ctx.artifacts, 'viewer-template-panel.png') });
});

// A recording of serve's built-in replay: `serve --record DIR` for ~3 s, then SIGTERM.
async function makeRecording(dir, artifacts) {
  const port = await freePort();
  const server = new ServerProcess(port, join(artifacts, 'serve-template-record.log'));
  const saved = process.env.EMALIVE_E2E_SERVE_ARGS;
  process.env.EMALIVE_E2E_SERVE_ARGS = `serve --port {port} --web-root ${DIST} --record ${dir}`;
  try { await server.start(); } finally { if (saved === undefined) delete process.env.EMALIVE_E2E_SERVE_ARGS; else process.env.EMALIVE_E2E_SERVE_ARGS = saved; }
  await sleep(3000);
  const r = await server.stop();
  const amp = join(dir, '0001.amp');
  if (!existsSync(amp)) throw new Error(`serve --record ${dir} wrote no 0001.amp (exit ${JSON.stringify(r)})`);
  return { amp, bytes: statSync(amp).size };
}

// Runs the tests in order on one server and page; a TAP-like line each.
export async function runTemplateTests(artifacts) {
  const results = { passed: 0, failed: 0, skipped: 0 };
  const logPath = join(artifacts, 'serve-template.log');
  writeFileSync(logPath, '');
  writeFileSync(join(artifacts, 'serve-template-record.log'), '');
  const dir = mkdtempSync(join(tmpdir(), 'emalive-e2e-template-'));
  let server = null, browser = null;
  try {
    const rec = await makeRecording(dir, artifacts);
    console.log(`# template: recorded ${rec.amp} (${rec.bytes} bytes)`);
    const cfg = join(dir, 'serve.json');
    writeFileSync(cfg, JSON.stringify({ recording: { dir }, http: { port: 0 } }));
    const port = await freePort();
    server = new ServerProcess(port, logPath);
    const saved = process.env.EMALIVE_E2E_SERVE_ARGS;
    // --port on the command line takes the place of http.port (0: any free port) of the file
    process.env.EMALIVE_E2E_SERVE_ARGS = `serve --config ${cfg} --port {port} --web-root ${DIST}`;
    try { await server.start(); } finally { if (saved === undefined) delete process.env.EMALIVE_E2E_SERVE_ARGS; else process.env.EMALIVE_E2E_SERVE_ARGS = saved; }
    console.log(`# template: ${server.command}`);
    browser = await launch({ webgl: true });
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    const consoleLog = [];
    page.on('pageerror', (e) => consoleLog.push(e.message));
    ctx = { page, artifacts, hello: null };
    await page.goto(`http://127.0.0.1:${port}/`);
    await runOnPage('template', tests, page, artifacts, results);
    if (consoleLog.length) { console.log(`not ok - template: page errors: ${consoleLog.join('; ')}`); results.failed++; }
  } catch (e) {
    console.log(`not ok - template: ${e.message}`); results.failed++;
  } finally {
    if (browser) await browser.close().catch(() => {});
    if (server) await server.stop().catch(() => {});
    rmSync(dir, { recursive: true, force: true });
  }
  return results;
}

// `node tests/e2e/template.mjs`: only these tests (run.mjs runs them with the others)
if (import.meta.url === `file://${process.argv[1]}`) await runStandalone('template', tests.length, runTemplateTests);
