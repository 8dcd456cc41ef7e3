// End-to-end tests of the browser viewer against `emalive serve` (docs/viewer.md):
//   node tests/e2e/run.mjs            (scripts/test.sh calls it through web-client/scripts/test.sh)
// Needs web-client/dist (npm run build), Debian's chromium and playwright-core (npm ci in
// web-client/). Skips with a message when the binary or `serve` is not available yet, or when
// chromium is missing; EMALIVE_E2E_STRICT=1 turns those skips into failures (CI).
// Artifacts (screenshots, server log) go to build/e2e-artifacts/. Last line: "N passed, N failed, N skipped".
import { mkdirSync, existsSync, writeFileSync, readdirSync, rmSync } from 'node:fs';
import { join, isAbsolute } from 'node:path';
import { launch, chromiumMissing } from './browser.mjs';
import { ROOT, DIST, useMock, serveUnavailable, freePort, ServerProcess } from './server.mjs';
import { runNetworkSourceTests, networkSourceTestCount } from './network_sources.mjs';
import { runTargetsTests, targetsTestCount } from './targets.mjs';
import { runTemplateTests, templateTestCount } from './template.mjs';

const ARTIFACTS = process.env.EMALIVE_E2E_ARTIFACTS || join(ROOT, 'build', 'e2e-artifacts');
const strict = process.env.EMALIVE_E2E_STRICT === '1';
const results = { passed: 0, failed: 0, skipped: 0 };
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function summary() {
  console.log(`${results.passed} passed, ${results.failed} failed, ${results.skipped} skipped`);
  process.exit(results.failed ? 1 : 0);
}
function skipAll(reason, count) {
  console.log(`SKIP e2e: ${reason}`);
  if (strict) { results.failed++; console.log('not ok - e2e preconditions (EMALIVE_E2E_STRICT=1)'); }
  else results.skipped += count;
  summary();
}

const tests = [];
const test = (name, fn) => tests.push({ name, fn });
class Skip extends Error {}
const skip = (why) => { throw new Skip(why); };
function assert(cond, msg) { if (!cond) throw new Error(msg); }

async function waitFor(page, fn, arg, timeoutMs, what) {
  try { await page.waitForFunction(fn, arg, { timeout: timeoutMs, polling: 50 }); }
  catch { throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}; stats: ${JSON.stringify(await page.evaluate(() => window.emalive?.stats))}`); }
}
const stats = (page) => page.evaluate(() => ({ ...window.emalive.stats }));
async function pausedState(page) { return page.evaluate(() => window.emalive.status?.replay?.paused); }

// ------------------------------------------------------------------ the tests (in order)
let ctx; // {server, port, browser, page, hello}

test('page loads from serve and receives hello and frames', async () => {
  const { page } = ctx;
  await waitFor(page, () => window.emalive && window.emalive.hello && window.emalive.stats.frames > 30, null, 20000, '30 frames');
  ctx.hello = await page.evaluate(() => window.emalive.hello);
  const s = await stats(page);
  assert(s.decodeErrors === 0, `decode errors: ${s.decodeErrors}`);
  assert(ctx.hello.sensors.length > 0, 'hello lists no sensors');
});

test('frames arrive in order (sequence numbers strictly increase)', async () => {
  const { page } = ctx;
  await sleep(1500);
  const { seqs, s } = await page.evaluate(() => ({ seqs: window.emalive.recentSeqs(), s: { ...window.emalive.stats } }));
  assert(seqs.length > 50, `only ${seqs.length} frames in 1.5 s`);
  for (let i = 1; i < seqs.length; i++) assert(seqs[i] > seqs[i - 1], `seq ${seqs[i]} after ${seqs[i - 1]} (index ${i})`);
  assert(s.discontinuities === 0, `${s.discontinuities} discontinuities without any seek`);
  assert(s.lastSeq === seqs[seqs.length - 1], 'stats.lastSeq is the newest seq');
  // the offset from the best ping exchange is wrong by at most half its round trip, so the
  // (true, positive) latency can read at most that much below zero
  assert(Number.isFinite(s.latencyMs) && Number.isFinite(s.clockOffsetMs), `latency ${s.latencyMs} ms, clock offset ${s.clockOffsetMs} ms`);
  assert(s.latencyMs > -(s.rttMs / 2 + 2), `latency ${s.latencyMs} ms is below −rtt/2 (rtt ${s.rttMs} ms): clock offset sign or units wrong`);
});

test('tongue vertices and canvas pixels change between two moments', async () => {
  const { page } = ctx;
  if (!ctx.hello.rig) skip('the server has no rig loaded (hello.rig = null): no mesh stream');
  await waitFor(page, () => window.emalive.stats.meshFrames > 10, null, 10000, 'mesh frames');
  const n = await page.evaluate(() => window.emalive.tongueVertexCount());
  assert(n === ctx.hello.rig.tongue_vertices, `decoder has ${n} vertices, hello says ${ctx.hello.rig.tongue_vertices}`);
  // the 3D view may draw only a few times a second on a software rasteriser: poll ≤ 8 s
  const a = await page.evaluate(() => window.emalive.tongueVertexChecksum());
  const shot3dA = await page.locator('#view3d canvas').first().screenshot();
  const midA = await page.locator('#midsagittal').screenshot();
  let b = a, changed3d = false, changedMid = false;
  for (let k = 0; k < 16 && !(b !== a && changed3d && changedMid); k++) {
    await sleep(500);
    b = await page.evaluate(() => window.emalive.tongueVertexChecksum());
    if (!changed3d) changed3d = !shot3dA.equals(await page.locator('#view3d canvas').first().screenshot());
    if (!changedMid) changedMid = !midA.equals(await page.locator('#midsagittal').screenshot());
  }
  assert(Number.isFinite(a) && Number.isFinite(b), 'vertex checksum is not finite');
  assert(a !== b, 'tongue vertices did not change');
  assert(changedMid, 'midsagittal canvas pixels did not change');
  assert(changed3d, '3D canvas pixels did not change');
  const segs = await page.evaluate(() => window.emalive.midsagittalSegments());
  assert(segs > 3, `the y = 0 cut of the tongue has only ${segs} segments`);
});

test('screenshots of the 3D and midsagittal views saved', async () => {
  const { page } = ctx;
  await page.locator('#panel-3d').screenshot({ path: join(ARTIFACTS, 'viewer-3d.png') });
  await page.locator('#panel-mid').screenshot({ path: join(ARTIFACTS, 'viewer-midsagittal.png') });
  await page.screenshot({ path: join(ARTIFACTS, 'viewer-page.png') });
  for (const f of ['viewer-3d.png', 'viewer-midsagittal.png', 'viewer-page.png']) assert(existsSync(join(ARTIFACTS, f)), `${f} missing`);
});

test('pause stops the sequence advancing, and the BVH stream agrees with the coils', async () => {
  const { page } = ctx;
  if (!ctx.hello.replay) skip(`source is ${ctx.hello.source?.kind} (not a replay): no pause`);
  if (await pausedState(page)) skip('replay already paused');
  await page.click('#btn-play');
  await waitFor(page, () => window.emalive.status?.replay?.paused === true || document.getElementById('btn-play').getAttribute('aria-label') === 'play', null, 5000, 'the pause to take effect');
  // frames already sent before the pause may still be queued in a loaded browser: wait (≤ 10 s)
  // until two samples 500 ms apart agree, then the sequence must stay put
  let s1 = (await stats(page)).lastSeq;
  for (let k = 0; k < 20; k++) { await sleep(500); const s = (await stats(page)).lastSeq; if (s === s1) break; s1 = s; }
  await sleep(1500);
  const s2 = (await stats(page)).lastSeq;
  assert(s1 === s2, `seq advanced from ${s1} to ${s2} while paused`);
  // the last BVH motion line and the last coils frame are the same frame now
  const { coils, bvh, hello } = await page.evaluate(() => ({ coils: window.emalive.coils(), bvh: window.emalive.bvhPose(), hello: window.emalive.hello }));
  if (!bvh) skip('no BVH stream received');
  let compared = 0;
  hello.sensors.forEach((sn, i) => {
    const j = bvh.names.indexOf(sn.name);
    if (j < 0 || coils.status[i] > 1 || !Number.isFinite(bvh.pos[j * 3])) return;
    for (let a = 0; a < 3; a++) {
      const d = Math.abs(bvh.pos[j * 3 + a] - coils.pos[i * 3 + a]);
      assert(d < 0.05, `${sn.name} axis ${a}: BVH ${bvh.pos[j * 3 + a]} vs coils ${coils.pos[i * 3 + a]}`);
    }
    compared++;
  });
  assert(compared > 0, 'no sensor to compare between BVH and coils');
});

test('resume restarts the sequence', async () => {
  const { page } = ctx;
  if (!ctx.hello.replay) skip('not a replay');
  const s1 = (await stats(page)).lastSeq;
  await page.click('#btn-play');
  await waitFor(page, (s) => window.emalive.stats.lastSeq > s + 20, s1, 5000, 'seq to advance after resume');
  const seqs = await page.evaluate(() => window.emalive.recentSeqs());
  assert(seqs[seqs.length - 1] > s1, 'seq did not advance');
});

test('seek jumps the replay position and the sequence', async () => {
  const { page } = ctx;
  if (!ctx.hello.replay || ctx.hello.replay.seekable === false) skip('replay not seekable');
  const dur = ctx.hello.replay.duration_s, rate = ctx.hello.rate;
  const pos = await page.evaluate(() => window.emalive.status?.replay?.position_s ?? 0);
  // a target far from the current position (in a short looped file: half a file away)
  const target = Math.round(((pos + dur / 2) % dur) * 100) / 100;
  const seqBefore = (await stats(page)).lastSeq;
  const disc0 = (await stats(page)).discontinuities;
  await page.$eval('#seek', (el, x) => { el.value = String(x); el.dispatchEvent(new Event('input')); el.dispatchEvent(new Event('change')); }, target);
  await waitFor(page, (d) => window.emalive.stats.discontinuities > d, disc0, 5000, 'the sequence jump of the seek');
  await sleep(500);
  const seqs = await page.evaluate(() => window.emalive.recentSeqs());
  const step = Math.max(1, Math.round(rate / Math.min(60, rate)));
  let i = seqs.lastIndexOf(seqBefore);
  assert(i >= 0, `seq ${seqBefore} from before the seek is no longer in the recent list`);
  while (i + 1 < seqs.length && seqs[i + 1] - seqs[i] === step) i++;
  assert(i + 1 < seqs.length, 'no jump in the sequence after the seek');
  // seq = sample index in the file (+ loops × samples): the first frame after the jump is at the target
  const landed = ((seqs[i + 1] / rate) % dur + dur) % dur;
  const off = Math.min(Math.abs(landed - target), dur - Math.abs(landed - target));
  assert(off < 0.1, `first frame after seeking to ${target} s is at ${landed.toFixed(3)} s of the file (seq ${seqs[i + 1]})`);
  const tail = seqs.slice(i + 1);
  for (let k = 1; k < tail.length; k++) assert(tail[k] > tail[k - 1], `after the seek: seq ${tail[k]} after ${tail[k - 1]}`);
});

test('keyboard: space pauses and resumes', async () => {
  const { page } = ctx;
  if (!ctx.hello.replay) skip('not a replay');
  await page.locator('#midsagittal').click(); // focus the page, not a control
  await page.keyboard.press(' ');
  await waitFor(page, () => window.emalive.status?.replay?.paused === true, null, 5000, 'paused after space');
  await page.keyboard.press(' ');
  await waitFor(page, () => window.emalive.status?.replay?.paused === false, null, 5000, 'playing after space');
});

test('midsagittal target: set from the current frame, the distance reads 0 then grows', async () => {
  const { page } = ctx;
  if (!ctx.hello.rig) skip('no rig');
  // set the target and read the distance in one task, so that no frame lands in between
  const d0 = await page.evaluate(() => { document.getElementById('btn-target').click(); return window.emalive.targetDistance(); });
  assert(d0.meanMm < 1e-6, `distance right after setting the target is ${d0.meanMm} mm`);
  await waitFor(page, () => window.emalive.targetDistance().meanMm > 0.01, null, 5000, 'the tongue to move away from the target');
  const text = await page.textContent('#target-readout');
  assert(/mean [0-9.]+ mm/.test(text), `readout '${text}'`);
  await page.click('#btn-target-clear');
});

test('record start/stop shows in the status bar and writes a recording', async () => {
  const { page } = ctx;
  // the server creates args.dir below its recording folder (a relative name, no '..')
  const name = `e2e-viewer-${process.pid}-${Date.now()}`;
  const ack = await page.evaluate((d) => window.emalive.command('record_start', { dir: d }), name);
  assert(ack.ok, `record_start: ${ack.error}`);
  if (!useMock) assert(ack.result?.dir === name, `record_start ack dir '${ack.result?.dir}' is not '${name}' (relative to recording.dir)`);
  await waitFor(page, () => window.emalive.status?.recording?.active === true, null, 5000, 'status.recording.active');
  await waitFor(page, () => /REC/.test(document.getElementById('st-rec').textContent) && /Stop/.test(document.getElementById('btn-record').textContent), null, 3000, 'the REC indicator');
  const dir = await page.evaluate(() => window.emalive.status.recording.dir);
  await sleep(800);
  await page.click('#btn-record'); // the toolbar button stops it
  await waitFor(page, () => window.emalive.status?.recording?.active === false, null, 5000, 'recording to stop');
  if (!useMock) {
    assert(dir && dir.includes(name), `status.recording.dir '${dir}' is not the requested '${name}'`);
    assert(!isAbsolute(dir), `status.recording.dir '${dir}' shows the server's absolute path`);
    const abs = join(ROOT, 'recordings', dir); // relative to serve's recording.dir

    assert(existsSync(abs) && readdirSync(abs).length > 0, `nothing written into ${abs}`);
    rmSync(abs, { recursive: true, force: true }); // only the folder this test asked for
  }
});

test('capture bind pose is acknowledged', async () => {
  const { page } = ctx;
  if (!ctx.hello.rig) skip('no rig loaded');
  await page.click('#btn-bind');
  await waitFor(page, () => /bind pose captured|capture_bind_pose:/.test(document.getElementById('st-msg').textContent), null, 8000, 'the bind pose ack');
  const msg = await page.textContent('#st-msg');
  assert(msg === 'bind pose captured', `status bar says '${msg}'`);
});

test('a server restart is survived by reconnecting, without a page reload', async () => {
  const { page } = ctx;
  await page.evaluate(() => { window.__noReload = 42; });
  const before = await stats(page);
  await ctx.server.stop();
  await waitFor(page, () => window.emalive.stats.connection !== 'open', null, 10000, 'the viewer to notice the server is gone');
  await sleep(1500);
  ctx.server = new ServerProcess(ctx.port, join(ARTIFACTS, 'serve.log'));
  await ctx.server.start();
  await waitFor(page, (f) => window.emalive.stats.connection === 'open' && window.emalive.stats.frames > f + 30, before.frames, 20000, 'frames after the restart');
  const after = await stats(page);
  assert(after.reconnects >= 1, `reconnects = ${after.reconnects}`);
  assert(await page.evaluate(() => window.__noReload) === 42, 'the page was reloaded');
  await page.screenshot({ path: join(ARTIFACTS, 'viewer-after-reconnect.png') });
});

test('JSON coils and float32 meshes decode too (?format=json&mesh=float32)', async () => {
  const page = await ctx.browser.newPage({ viewport: { width: 1024, height: 640 } });
  try {
    await page.goto(`http://127.0.0.1:${ctx.port}/?format=json&mesh=float32&webgl=0`);
    await waitFor(page, () => window.emalive && window.emalive.stats.frames > 30, null, 20000, 'JSON coil frames');
    if (ctx.hello.rig) await waitFor(page, () => window.emalive.stats.meshFrames > 10, null, 10000, 'float32 mesh frames');
    const s = await stats(page);
    assert(s.decodeErrors === 0, `${s.decodeErrors} decode errors`);
    const seqs = await page.evaluate(() => window.emalive.recentSeqs());
    for (let i = 1; i < seqs.length; i++) assert(seqs[i] > seqs[i - 1], `seq ${seqs[i]} after ${seqs[i - 1]}`);
  } finally { await page.close(); }
});

test('viewer token required to connect; control token asked for by the first command', async () => {
  if (useMock) skip('the mock server has no viewer tokens');
  const cfg = join(ARTIFACTS, 'e2e-tokens.json');
  const viewer = 'viewer-e2e-0123456789', control = 'control-e2e-0123456789';
  writeFileSync(cfg, JSON.stringify({ security: { viewer_token: viewer, control_token: control } }));
  const port = await freePort();
  const server = new ServerProcess(port, join(ARTIFACTS, 'serve-tokens.log'), ['--config', cfg]);
  await server.start(`?token=${viewer}`);
  const page = await ctx.browser.newPage({ viewport: { width: 1280, height: 720 } });
  try {
    await page.goto(`http://127.0.0.1:${port}/`);
    await sleep(2500);
    const refused = await stats(page);
    assert(refused.frames === 0 && refused.connection !== 'open', `connected without the viewer token: ${JSON.stringify(refused)}`);
    await page.goto(`http://127.0.0.1:${port}/?token=${viewer}`);
    await waitFor(page, () => window.emalive?.stats.frames > 10, null, 15000, 'frames with the viewer token');
    assert(await page.evaluate(() => window.emalive.hello.tokenRequired), 'hello does not say control.token_required');
    await page.click('#btn-record');
    await page.waitForSelector('#token-dialog[open]', { timeout: 3000 });
    await page.fill('#token-input', 'wrong-token-0123456789');
    await page.click('#token-ok');
    await waitFor(page, () => /record_start:/.test(document.getElementById('st-msg').textContent), null, 5000, 'the refusal');
    assert(!(await page.evaluate(() => window.emalive.status?.recording?.active)), 'recording started with a wrong token');
    await page.click('#btn-record');
    await page.waitForSelector('#token-dialog[open]', { timeout: 3000 }); // asked again after the refusal
    await page.fill('#token-input', control);
    await page.click('#token-ok');
    await waitFor(page, () => window.emalive.status?.recording?.active === true, null, 5000, 'recording with the right token');
    await page.click('#btn-record'); // the token is remembered: no dialog
    await waitFor(page, () => window.emalive.status?.recording?.active === false, null, 5000, 'recording to stop');
  } finally {
    await page.close();
    await server.stop();
  }
});

test('without WebGL: a clear message, and the 2D views still work', async () => {
  const browser = await launch({ webgl: false });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    await page.goto(`http://127.0.0.1:${ctx.port}/`);
    await waitFor(page, () => window.emalive && window.emalive.stats.frames > 20, null, 20000, 'frames without WebGL');
    assert(!(await page.evaluate(() => window.emalive.webgl())), 'WebGL was available despite --disable-3d-apis');
    const msg = await page.textContent('#webgl-message');
    assert(await page.isVisible('#webgl-message') && /3D view off/.test(msg), `message: '${msg}'`);
    if (ctx.hello.rig) {
      await waitFor(page, () => window.emalive.midsagittalSegments() > 3, null, 10000, 'the midsagittal contour');
      const a = await page.locator('#midsagittal').screenshot();
      await sleep(700);
      const b = await page.locator('#midsagittal').screenshot();
      assert(!a.equals(b), 'midsagittal view does not move without WebGL');
    }
    await page.screenshot({ path: join(ARTIFACTS, 'viewer-no-webgl.png') });
  } finally { await browser.close(); }
});

test('layouts at 1280x720, laptop 1366x768 and 1440x900, and small 1024x640: every panel visible, nothing overflows', async () => {
  const { page } = ctx;
  for (const [w, h] of [[1366, 768], [1440, 900], [1024, 640], [1280, 720]]) {
    const drawn3d = (await stats(page)).rendered3d || 0;
    await page.setViewportSize({ width: w, height: h });
    await sleep(400);
    // a software rasteriser draws the 3D view a few times a second: wait for a draw after the resize
    if (await page.evaluate(() => window.emalive.webgl())) {
      await waitFor(page, (n) => (window.emalive.stats.rendered3d || 0) > n + 1, drawn3d, 5000, `a 3D draw at ${w}x${h}`);
    }
    const r = await page.evaluate(() => {
      const box = (s) => { const b = document.querySelector(s).getBoundingClientRect(); return { s, x: b.left, y: b.top, r: b.right, b: b.bottom, w: b.width, h: b.height }; };
      const d = document.documentElement;
      return {
        scrollW: d.scrollWidth, scrollH: d.scrollHeight, innerW: window.innerWidth, innerH: window.innerHeight,
        panels: ['#panel-3d', '#panel-mid', '#panel-plots', '#statusbar', '#toolbar'].map(box),
        // the last control of the toolbar and the status bar's key fields must be on screen
        onScreen: ['#btn-help', '#btn-record', '#seek', '#st-conn', '#st-source', '#st-rate', '#st-latency', '#st-drops', '#st-rec'].map(box),
        midCanvas: box('#midsagittal'),
        chips: [...document.querySelectorAll('#st-sensors .chip')].map((e) => { const b = e.getBoundingClientRect(); return { name: e.textContent, r: b.right, b: b.bottom }; }),
      };
    });
    assert(r.scrollW <= r.innerW, `page is ${r.scrollW} px wide in a ${r.innerW} px window at ${w}x${h}`);
    if (w >= 1000) assert(r.scrollH <= r.innerH, `page is ${r.scrollH} px high in a ${r.innerH} px window at ${w}x${h}`);
    for (const b of r.panels) assert(b.w > 100 && b.h > 20, `${b.s} is ${b.w}x${b.h} at ${w}x${h}`);
    if (w >= 1000) {
      for (const b of [...r.panels, ...r.onScreen]) {
        assert(b.x >= -0.5 && b.r <= r.innerW + 0.5 && b.y >= -0.5 && b.b <= r.innerH + 0.5 && b.w > 0,
          `${b.s} at (${b.x}, ${b.y})–(${b.r}, ${b.b}) is not inside the ${r.innerW}x${r.innerH} window`);
      }
      // per-sensor health: every sensor's chip is on screen
      for (const c of r.chips) assert(c.r <= r.innerW + 0.5 && c.b <= r.innerH + 0.5, `sensor chip ${c.name} ends at (${c.r}, ${c.b}), outside the ${r.innerW}x${r.innerH} window`);
      assert(r.midCanvas.w > 300 && r.midCanvas.h > 200, `midsagittal canvas only ${r.midCanvas.w}x${r.midCanvas.h} at ${w}x${h}`);
    }
    if (w !== 1024) await page.screenshot({ path: join(ARTIFACTS, `viewer-${w}x${h}.png`) });
  }
});

test('midsagittal palate and jaw are open oral contours; a live palate message is drawn', async () => {
  const { page } = ctx;
  if (!ctx.hello.rig) skip('the server has no rig loaded (hello.rig = null): no palate or jaw');
  await waitFor(page, () => window.emalive.palateContour().points.length >= 8 && window.emalive.jawContour().length >= 4, null, 8000, 'palate and jaw contours');
  const open = (pts, what, minSpanMm = 5) => {
    const n = pts.length / 2;
    for (let i = 1; i < n; i++) assert(pts[2 * i] < pts[2 * (i - 1)], `${what}: x must fall from anterior to posterior (point ${i}: ${pts[2 * i]} after ${pts[2 * (i - 1)]})`);
    const span = pts[0] - pts[2 * (n - 1)];
    assert(span > minSpanMm, `${what}: spans only ${span} mm`);
    return span;
  };
  const p = await page.evaluate(() => window.emalive.palateContour());
  assert(['measured', 'live', 'mesh'].includes(p.source), `palate source ${p.source}`);
  if (p.source === 'live') {
    // the server's own live estimate (once a second): finite (x, z) pairs; its shape is the server's
    assert(p.points.length >= 4 && p.points.every(Number.isFinite), `live palate ${JSON.stringify(p.points)}`);
  } else {
    const span = open(p.points, `palate (${p.source})`);
    assert(span > 20, `palate spans ${span} mm, expected the vault (> 20 mm)`);
  }
  open(await page.evaluate(() => window.emalive.jawContour()), 'jaw', 3);
  // the live estimate (protocol.md: {"type":"palate","source":"live",...}) replaces a mesh cut,
  // never a measured contour
  const live = [[-2, 0, -1], [-10, 0, 8], [-25, 0, 14], [-45, 0, 11]];
  const after = await page.evaluate((pts) => {
    window.emalive.injectMessage(JSON.stringify({ type: 'palate', source: 'live', points_mm: pts, samples: 300 }));
    return window.emalive.palateContour();
  }, live);
  if (p.source === 'measured') assert(after.source === 'measured', `a live palate replaced the measured one (${after.source})`);
  else assert(after.source === 'live' && after.points.length === 8 && after.points[0] === -2 && after.points[7] === 11, `live palate: ${JSON.stringify(after)}`);
  assert((await stats(page)).palateMessages >= 1, 'palate message counted');
  await sleep(300);
  await page.locator('#panel-mid').screenshot({ path: join(ARTIFACTS, 'viewer-midsagittal-live-palate.png') });
});

// ------------------------------------------------------------------ runner
async function main() {
  const why = serveUnavailable();
  if (why) return skipAll(why, tests.length + networkSourceTestCount + targetsTestCount() + templateTestCount());
  const noBrowser = chromiumMissing();
  if (noBrowser) return skipAll(noBrowser, tests.length + networkSourceTestCount + targetsTestCount() + templateTestCount());
  if (!existsSync(join(DIST, 'index.html'))) {
    console.log(`not ok - ${DIST}/index.html missing: run npm run build in web-client/`); results.failed++; return summary();
  }
  mkdirSync(ARTIFACTS, { recursive: true });
  const recordings = join(ROOT, 'recordings'); // serve's default recording.dir (relative to its cwd)
  const recordingsExisted = existsSync(recordings);
  writeFileSync(join(ARTIFACTS, 'serve.log'), ''); // this run's log only (the restart test appends)
  for (const f of readdirSync(ARTIFACTS)) if (/^failed-\d+\.png$/.test(f)) rmSync(join(ARTIFACTS, f)); // from earlier runs
  const port = await freePort();
  const server = new ServerProcess(port, join(ARTIFACTS, 'serve.log'));
  console.log(`# e2e against ${useMock ? 'the MOCK server (development only)' : 'emalive serve'} on port ${port}`);
  try { await server.start(); } catch (e) { console.log(`not ok - start the server: ${e.message}`); results.failed++; return summary(); }
  console.log(`# ${server.command}`);
  const browser = await launch({ webgl: true });
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  const consoleLog = [];
  page.on('console', (m) => consoleLog.push(`[${m.type()}] ${m.text()}`));
  page.on('pageerror', (e) => consoleLog.push(`[pageerror] ${e.message}`));
  ctx = { server, port, browser, page, hello: null };
  await page.goto(`http://127.0.0.1:${port}/`);
  let broken = false;
  for (const t of tests) {
    if (broken) { console.log(`ok - ${t.name} # SKIP the page never received frames`); results.skipped++; continue; }
    const t0 = Date.now();
    try {
      await t.fn();
      console.log(`ok - ${t.name} (${Date.now() - t0} ms)`); results.passed++;
    } catch (e) {
      if (e instanceof Skip) { console.log(`ok - ${t.name} # SKIP ${e.message}`); results.skipped++; continue; }
      console.log(`not ok - ${t.name}: ${e.message}`); results.failed++;
      await page.screenshot({ path: join(ARTIFACTS, `failed-${tests.indexOf(t)}.png`) }).catch(() => {});
      if (t === tests[0]) broken = true;
    }
  }
  writeFileSync(join(ARTIFACTS, 'browser-console.log'), consoleLog.join('\n') + '\n');
  await browser.close();
  try { await ctx.server.stop(); } catch (e) { console.log(`not ok - server shutdown: ${e.message}`); results.failed++; }
  if (!useMock) {  // each network source kind through its simulated device (network_sources.mjs)
    const r = await runNetworkSourceTests(ARTIFACTS);
    results.passed += r.passed;
    results.failed += r.failed;
  }
  { // biofeedback: targets placed, sent, scored; a sequence; latency (targets.mjs)
    const r = await runTargetsTests(ARTIFACTS);
    results.passed += r.passed; results.failed += r.failed; results.skipped += r.skipped;
  }
  if (!useMock) { // the template tongue: a recording made by serve, played as a ghost (template.mjs)
    const r = await runTemplateTests(ARTIFACTS);
    results.passed += r.passed; results.failed += r.failed; results.skipped += r.skipped;
  }
  // the token test records into serve's default folder: remove it when this run created it
  if (!recordingsExisted && existsSync(recordings)) rmSync(recordings, { recursive: true, force: true });
  console.log(`# artifacts: ${ARTIFACTS}`);
  summary();
}
main().catch((e) => { console.log(`not ok - e2e harness: ${e.stack || e}`); results.failed++; summary(); });
