// End-to-end: biofeedback in the viewer (docs/biofeedback.md, docs/viewer.md). `emalive serve` on
// its built-in replay session, a page in headless Chromium; through the page's own controls:
// place a sphere target by clicking in the midsagittal view at sensor T1's current position,
// send it (the server acks), see it scored (a score > 0, an entry and a hit in the score panel);
// a refused set shows the server's error text; Save / Load round-trip the draft; a 1-trial
// sequence ends with a trial row; keyboard activation; the layout at 1280x720. Prints the
// feedback latency (server arrival of a frame → the requestAnimationFrame that drew its scores)
// p50/p99 and the WebGL renderer. Screenshots: viewer-targets-*.png in the artefacts folder.
// Called by run.mjs after its own tests; returns {passed, failed, skipped}.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { launch } from './browser.mjs';
import { runOnPage, runStandalone, Skip } from './page_tests.mjs';
import { DIST, freePort, ServerProcess } from './server.mjs';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
function assert(cond, msg) { if (!cond) throw new Error(msg); }
const pct = (a, p) => { if (!a.length) return NaN; const s = a.slice().sort((x, y) => x - y); return s[Math.min(s.length - 1, Math.floor(p * s.length))]; };

async function waitFor(page, fn, arg, timeoutMs, what) {
  try { await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 50 }); }
  catch { throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}; panel: ${await page.textContent('#panel-bio').catch(() => '?')}`); }
}

const tests = [];
const test = (name, fn) => tests.push({ name, fn });
export const targetsTestCount = () => tests.length;
let ctx; // {page, artifacts, hello}

test('the viewer subscribes to the targets stream hello offers', async () => {
  const { page } = ctx;
  await waitFor(page, () => window.emalive?.hello && window.emalive.stats.frames > 30, null, 20000, '30 frames');
  ctx.hello = await page.evaluate(() => window.emalive.hello);
  if (!ctx.hello.streams.includes('targets')) throw new Skip(`hello.streams has no 'targets' (${ctx.hello.streams.join(', ')})`);
  if (!ctx.hello.sensors.some((s) => s.name === 'T1')) throw new Skip('the layout has no sensor T1');
  // a subscriber gets target_set at once and then per-frame scores (none while no set: the
  // frames carry an empty list or none at all), so only the state says it arrived
  await waitFor(page, () => /no targets|scoring|ready|running|paused|done/.test(document.getElementById('bio-state').textContent), null, 5000, 'the sequence state');
  const opts = await page.$$eval('#te-sensor option', (o) => o.map((x) => x.value));
  assert(opts.includes('T1'), `sensor select lists ${opts.join(', ')}`);
});

test('a sphere target placed by a click at T1 is acked by the server and scored inside (score > 0, enter, hit)', async () => {
  const { page } = ctx;
  if (ctx.hello.replay) {
    // pause so that T1 stays where it is clicked; frames (and scores) stop meanwhile
    const ack = await page.evaluate(() => window.emalive.command('pause'));
    assert(ack.ok, `pause: ${ack.error}`);
    let s1 = await page.evaluate(() => window.emalive.stats.lastSeq);
    for (let k = 0; k < 20; k++) { await sleep(300); const s = await page.evaluate(() => window.emalive.stats.lastSeq); if (s === s1) break; s1 = s; }
  }
  await page.selectOption('#te-sensor', 'T1');
  await page.fill('#te-radius', '4'); await page.fill('#te-outer', '10'); await page.fill('#te-dwell', '0');
  await page.click('#te-pick');
  const t1 = await page.evaluate(() => {
    const e = window.emalive, i = e.hello.sensors.findIndex((s) => s.name === 'T1'), c = e.coils();
    const p = [c.pos[i * 3], c.pos[i * 3 + 1], c.pos[i * 3 + 2]];
    return { p, px: e.midsagittalPixel(p[0], p[2]) };
  });
  assert(t1.p.every(Number.isFinite) && t1.px, `T1 has no pose: ${JSON.stringify(t1)}`);
  const box = await page.locator('#midsagittal').boundingBox();
  await page.mouse.click(box.x + t1.px.px, box.y + t1.px.py);
  const items = await page.$$eval('#te-list li', (l) => l.map((x) => x.textContent));
  assert(items.length === 1 && /^T1-1 · T1 · \(/.test(items[0]), `draft list: ${JSON.stringify(items)}`);
  const c = items[0].match(/\((-?[\d.]+), (-?[\d.]+), (-?[\d.]+)\)/).slice(1).map(Number);
  assert(Math.abs(c[0] - t1.p[0]) < 0.6 && Math.abs(c[2] - t1.p[2]) < 0.6, `placed at ${c}, T1 at ${t1.p}`);
  await page.click('#te-send');
  await waitFor(page, () => /server (accepted|refused)/.test(document.getElementById('te-result').textContent), null, 6000, 'the ack');
  const result = await page.textContent('#te-result');
  assert(result === 'server accepted 1 target', `after Send: '${result}'`);
  // the server puts a new set in force with the next frame (its targets stage runs per frame),
  // so while paused the target_set waits for the resume; the first frame then is still at T1
  const events0 = await page.evaluate(() => window.emalive.stats.targetEvents);
  if (ctx.hello.replay) assert((await page.evaluate(() => window.emalive.command('resume'))).ok, 'resume');
  await waitFor(page, () => window.emalive.targets().set?.targets?.[0]?.name === 'T1-1', null, 5000, 'the target_set from the server');
  // the score panel shows it: a live score above 0 at some moment, and entries and hits counted
  await waitFor(page, () => [...document.querySelectorAll('#bio-live .val')].some((e) => Number(e.textContent) > 0), null, 10000, 'a score > 0 in the panel');
  await waitFor(page, () => {
    const row = [...document.querySelectorAll('#bio-summary tr')].find((r) => r.cells[0]?.textContent === 'T1-1');
    return row && Number(row.cells[1].textContent) >= 1 && Number(row.cells[2].textContent) >= 1;
  }, null, 10000, 'an entry and a hit in the per-target summary');
  const ev = await page.evaluate(() => window.emalive.stats.targetEvents);
  assert(ev > events0, 'no target_event arrived');
  const dist = await page.textContent('#bio-live tr:nth-child(2) .dist');
  assert(Number.isFinite(Number(dist)), `distance readout '${dist}'`);
  await page.locator('#panel-mid').screenshot({ path: join(ctx.artifacts, 'viewer-targets-midsagittal.png') });
});

test('feedback latency: server arrival of a frame → the animation frame that draws its scores', async () => {
  const { page } = ctx;
  const before = await page.evaluate(() => window.emalive.targetLatency().draw.length);
  await sleep(6000);
  const { draw, draw3d, renderer, offset, rtt, rate } = await page.evaluate(() => ({ ...window.emalive.targetLatency(), renderer: window.emalive.glRenderer(),
    offset: window.emalive.stats.clockOffsetMs, rtt: window.emalive.stats.rttMs, rate: window.emalive.stats.rxFps }));
  const d = draw.slice(before);
  assert(d.length > 100, `only ${d.length} latency samples in 6 s`);
  const f = (x) => (Number.isFinite(x) ? x.toFixed(1) : '–');
  console.log(`# feedback latency (server t_received → rAF drawing the scores, midsagittal + panel), ${d.length} frames at ${f(rate)}/s: p50 ${f(pct(d, 0.5))} ms, p99 ${f(pct(d, 0.99))} ms, max ${f(Math.max(...d))} ms`);
  if (draw3d.length) console.log(`# 3D view (drawn at most every 50-1000 ms on a software rasteriser), ${draw3d.length} draws: p50 ${f(pct(draw3d, 0.5))} ms, p99 ${f(pct(draw3d, 0.99))} ms`);
  console.log(`# renderer: ${renderer || 'none (no WebGL)'}; clock offset ${f(offset)} ms, ping rtt ${f(rtt)} ms`);
  assert(pct(d, 0.5) > -(rtt / 2 + 2), `median latency ${pct(d, 0.5)} ms is below −rtt/2: clock offset sign or units wrong`);
  ctx.latency = { p50: pct(d, 0.5), p99: pct(d, 0.99), renderer };
});

test('a set the server refuses shows its error text; the set in force stays', async () => {
  const { page } = ctx;
  await page.fill('#te-radius', '-2');
  await page.click('#te-at-sensor');
  await page.click('#te-send');
  await waitFor(page, () => /server (accepted|refused)/.test(document.getElementById('te-result').textContent) && !/accepted 1 target/.test(document.getElementById('te-result').textContent), null, 6000, 'the refusal');
  const text = await page.textContent('#te-result');
  assert(/^server refused: .*radius_mm/.test(text), `result: '${text}'`);
  const names = await page.evaluate(() => window.emalive.targets().set.targets.map((t) => t.name));
  assert(names.join() === 'T1-1', `set in force: ${names}`);
  await page.click('#te-list li:nth-child(2) button'); // remove the bad one again
  await page.fill('#te-radius', '4');
  assert((await page.$$('#te-list li')).length === 1, 'remove button');
});

test('Save downloads the draft as JSON, Load reads it back', async () => {
  const { page } = ctx;
  const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 5000 }), page.click('#te-save')]);
  const path = await dl.path();
  const json = JSON.parse(readFileSync(path, 'utf8'));
  assert(json.targets.length === 1 && json.targets[0].name === 'T1-1' && json.targets[0].sensor === 'T1' && json.targets[0].center_mm.length === 3, `saved ${JSON.stringify(json)}`);
  json.targets.push({ name: 'sweep', sensor: 'T2', shape: 'path', path: { kind: 'oscillate', from_mm: [-30, 0, -10], to_mm: [-20, 0, -5], frequency_hz: 0.5 }, radius_mm: 4 });
  await page.setInputFiles('#te-load-file', { name: 'set.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(json)) });
  await waitFor(page, () => document.querySelectorAll('#te-list li').length === 2, null, 3000, 'the loaded draft');
  assert(/loaded 2 targets/.test(await page.textContent('#te-result')), await page.textContent('#te-result'));
  await page.setInputFiles('#te-load-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{"targets":[{"name":"x","center_mm":[1,2]}]}') });
  await waitFor(page, () => /center_mm/.test(document.getElementById('te-result').textContent), null, 3000, 'the load error');
  await page.click('#te-list li:nth-child(2) button'); // keep only T1-1
});

test('a 1-trial sequence: Start runs it, the trial ends with a row in the score panel', async () => {
  const { page } = ctx;
  await page.check('#te-seq');
  await page.fill('#te-trials', '1'); await page.fill('#te-trial-s', '1.5'); await page.fill('#te-rest-s', '0.2');
  await page.click('#te-send');
  await waitFor(page, () => window.emalive.targets().set?.sequence && window.emalive.targets().state === 'ready', null, 6000, 'the sequence to be ready');
  assert(/^server accepted 1 target$/.test(await page.textContent('#te-result')), await page.textContent('#te-result'));
  // The panel's text is rendered on the page's next plot tick, after the state it shows.
  await waitFor(page, () => /ready/.test(document.getElementById('bio-state').textContent), null, 2000,
    `'ready' in the sequence state (${await page.textContent('#bio-state')})`);
  await page.click('#seq-start');
  await waitFor(page, () => /start: /.test(document.getElementById('seq-result').textContent), null, 5000, 'the start ack');
  await waitFor(page, () => document.querySelectorAll('#bio-trials tr.ok, #bio-trials tr.miss').length === 1, null, 10000, 'a trial_end row');
  await waitFor(page, () => /done/.test(document.getElementById('bio-state').textContent), null, 5000, 'the sequence to end');
  const row = await page.$$eval('#bio-trials tr.ok td, #bio-trials tr.miss td', (t) => t.map((x) => x.textContent));
  assert(row[0] === '1' && row[1] === 'T1-1' && /^(hit|miss)$/.test(row[2]) && Number.isFinite(Number(row[4])), `trial row ${JSON.stringify(row)}`);
  const state = await page.textContent('#bio-state');
  assert(/trial 1\/1/.test(state), `state '${state}'`);
  const sum = await page.$$eval('#bio-summary tr td', (t) => t.map((x) => x.textContent));
  assert(sum[0] === 'T1-1' && sum[1] === '1', `summary ${JSON.stringify(sum)}`);
  console.log(`# trial: ${row.join(' | ')}; state: ${state}`);
  // a command that does not apply: the server's reason is shown
  await page.click('#seq-pause');
  await waitFor(page, () => /pause/.test(document.getElementById('seq-result').textContent), null, 5000, 'the pause answer');
});

test('keyboard: the editor is reachable and works without the mouse', async () => {
  const { page } = ctx;
  const unfocusable = await page.evaluate(() => [...document.querySelectorAll('#panel-bio button, #panel-bio input:not([type=file]), #panel-bio select')]
    .filter((e) => e.tabIndex < 0 || e.offsetParent === null).map((e) => e.id || e.textContent));
  assert(!unfocusable.length, `not focusable: ${unfocusable.join(', ')}`);
  const unlabelled = await page.evaluate(() => [...document.querySelectorAll('#panel-bio input:not([type=file]), #panel-bio select')]
    .filter((e) => !e.closest('label') && !e.getAttribute('aria-label')).map((e) => e.id));
  assert(!unlabelled.length, `no label: ${unlabelled.join(', ')}`);
  const n0 = (await page.$$('#te-list li button')).length;
  await page.focus('#te-at-sensor');
  await page.keyboard.press('Enter');
  await page.keyboard.press(' ');
  const n1 = (await page.$$('#te-list li button')).length;
  assert(n1 === n0 + 2, `Enter and space on 'At sensor' gave ${n1 - n0} targets`);
  // Tab from the last draft target's remove button reaches the sequence controls of the editor
  await page.focus('#te-seq');
  await page.keyboard.press('Tab');
  assert(await page.evaluate(() => document.activeElement.id) === 'te-trials', 'Tab order in the editor');
  await page.click('#te-list li:nth-child(3) button'); await page.click('#te-list li:nth-child(2) button');
});

test('display smoothing (one-euro) toggles, shows its delay and leaves the raw frame alone', async () => {
  const { page } = ctx;
  assert((await page.textContent('#smooth-delay')) === 'off', 'smoothing is off by default');
  await page.check('#opt-smooth');
  await waitFor(page, () => /^\+\d+ ms$/.test(document.getElementById('smooth-delay').textContent), null, 3000, 'the delay readout');
  const d = await page.textContent('#smooth-delay');
  const s = await page.evaluate(() => ({ raw: window.emalive.coils(), frames: window.emalive.stats.frames }));
  assert(s.raw.pos.every((v, i) => Number.isFinite(v) || s.raw.status[Math.floor(i / 3)] > 1), 'raw coils not finite');
  console.log(`# smoothing on (medium): ${d}`);
  await page.uncheck('#opt-smooth');
});

test('the biofeedback panel at 1280x720: inside the window, nothing overflows; screenshots', async () => {
  const { page } = ctx;
  await page.setViewportSize({ width: 1280, height: 720 });
  await sleep(500);
  const r = await page.evaluate(() => {
    const b = (s) => { const x = document.querySelector(s).getBoundingClientRect(); return { s, x: x.left, y: x.top, r: x.right, b: x.bottom, w: x.width, h: x.height }; };
    const d = document.documentElement;
    return { W: innerWidth, H: innerHeight, sw: d.scrollWidth, sh: d.scrollHeight, boxes: ['#panel-bio', '#panel-mid', '#panel-3d', '#panel-plots', '#bio-live', '#seq-start', '#btn-help'].map(b), mid: b('#midsagittal') };
  });
  assert(r.sw <= r.W && r.sh <= r.H, `page ${r.sw}x${r.sh} in ${r.W}x${r.H}`);
  for (const b of r.boxes) assert(b.w > 0 && b.x >= -0.5 && b.r <= r.W + 0.5 && b.y >= -0.5 && b.b <= r.H + 0.5, `${b.s} at (${b.x}, ${b.y})–(${b.r}, ${b.b})`);
  assert(r.mid.w > 300 && r.mid.h > 200, `midsagittal canvas ${r.mid.w}x${r.mid.h}`);
  await page.locator('#panel-bio').screenshot({ path: join(ctx.artifacts, 'viewer-targets-panel.png') });
  await page.screenshot({ path: join(ctx.artifacts, 'viewer-targets-page.png') });
  // fold the column and back (keyboard)
  await page.focus('#btn-bio-collapse'); await page.keyboard.press('Enter');
  assert(await page.evaluate(() => document.getElementById('layout').classList.contains('bio-collapsed')), 'fold');
  await page.keyboard.press('Enter');
  assert(!(await page.evaluate(() => document.getElementById('layout').classList.contains('bio-collapsed'))), 'unfold');
});

// Runs the tests in order on one server and page; a TAP-like line each.
export async function runTargetsTests(artifacts) {
  const results = { passed: 0, failed: 0, skipped: 0 };
  const logPath = join(artifacts, 'serve-targets.log');
  const port = await freePort();
  const server = new ServerProcess(port, logPath);
  let browser = null;
  // the built-in replay session (serve's default source), unless EMALIVE_E2E_SERVE_ARGS says otherwise
  const saved = process.env.EMALIVE_E2E_SERVE_ARGS;
  if (saved === undefined) process.env.EMALIVE_E2E_SERVE_ARGS = `serve --port {port} --web-root ${DIST}`;
  try {
    try { await server.start(); } finally { if (saved === undefined) delete process.env.EMALIVE_E2E_SERVE_ARGS; }
    console.log(`# targets: ${server.command}`);
    browser = await launch({ webgl: true });
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 }, acceptDownloads: true });
    const consoleLog = [];
    page.on('pageerror', (e) => consoleLog.push(e.message));
    ctx = { page, artifacts, hello: null };
    await page.goto(`http://127.0.0.1:${port}/`);
    await runOnPage('targets', tests, page, artifacts, results);
    if (consoleLog.length) { console.log(`not ok - targets: page errors: ${consoleLog.join('; ')}`); results.failed++; }
  } catch (e) {
    console.log(`not ok - targets: ${e.message}; see ${logPath}`); results.failed++;
  } finally {
    if (browser) await browser.close().catch(() => {});
    await server.stop().catch(() => {});
  }
  return results;
}

// `node tests/e2e/targets.mjs`: only these tests (run.mjs runs them with the others)
if (import.meta.url === `file://${process.argv[1]}`) await runStandalone('targets', tests.length, runTargetsTests);
