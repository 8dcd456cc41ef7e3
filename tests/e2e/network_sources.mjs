// End-to-end: the viewer on each network source kind, in headless Chromium. For cs5 and rtc3d,
// `emalive fake-device --protocol …` plays a session as the real device's server would, over
// loopback TCP; `emalive serve --source cs5:…|rtc3d:…` reads it; the page served by serve must
// show it like any other source: hello names the source kind, frames arrive in order, the rig's
// tongue moves, a screenshot is kept.
//   cs5   the built-in AG500 session as amplitudes (emalive solves them), the default rig;
//   rtc3d the real AG501 sweep ../shared/data/ag501-greek/0021.pos as Wave tools, its rig
//         (the built-in session, solved by the fake device, when the data is absent).
// Called by run.mjs after its own tests (same artefacts folder, same summary line format).
import { spawn } from 'node:child_process';
import { createWriteStream, existsSync } from 'node:fs';
import { join } from 'node:path';
import { launch } from './browser.mjs';
import { ROOT, freePort, emaliveBinary, ServerProcess } from './server.mjs';

const SWEEP = join(ROOT, '..', 'shared', 'data', 'ag501-greek', '0021.pos');
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Starts `emalive fake-device`; resolves with {proc, port} once it prints its address.
async function startFakeDevice(protocol, source, layout, logPath) {
  const args = ['fake-device', '--protocol', protocol, '--listen', '127.0.0.1:0', '--source', source, '--layout', layout];
  const proc = spawn(emaliveBinary(), args, { cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'] });
  const log = createWriteStream(logPath, { flags: 'a' });
  log.write(`$ emalive ${args.join(' ')}\n`);
  proc.stderr.pipe(log);
  let out = '';
  const port = await new Promise((res, rej) => {
    const timer = setTimeout(() => rej(new Error(`fake-device ${protocol} printed no address in 20 s`)), 20000);
    proc.stdout.on('data', (d) => {
      out += d;
      log.write(d);
      const m = /listening on 127\.0\.0\.1:(\d+)/.exec(out);
      if (m) { clearTimeout(timer); res(Number(m[1])); }
    });
    proc.on('exit', (code) => { clearTimeout(timer); rej(new Error(`fake-device ${protocol} exited (${code})`)); });
  });
  return { proc, port };
}

function cases() {
  const haveSweep = existsSync(SWEEP);
  return [
    { kind: 'cs5', source: 'replay:builtin?loop=1', fakeLayout: 'mngu0', serveArgs: [] },
    haveSweep
      ? { kind: 'rtc3d', source: `replay:${SWEEP}?loop=1`, fakeLayout: 'ag501-greek',
          serveArgs: ['--layout', 'ag501-greek', '--rig', join(ROOT, 'config', 'rigs', 'ag501-greek.json')] }
      : { kind: 'rtc3d', source: 'replay:builtin?loop=1', fakeLayout: 'mngu0', serveArgs: [] },
  ];
}

// Runs every case, printing a TAP-like line each; returns {passed, failed}.
export async function runNetworkSourceTests(artifacts) {
  const results = { passed: 0, failed: 0 };
  for (const c of cases()) {
    const name = `viewer on a ${c.kind} device (fake-device --protocol ${c.kind}, ${c.source.startsWith('replay:builtin') ? 'built-in session' : 'AG501 sweep'})`;
    const logPath = join(artifacts, `serve-${c.kind}.log`);
    let fake = null, server = null, browser = null;
    const t0 = Date.now();
    try {
      fake = await startFakeDevice(c.kind, c.source, c.fakeLayout, logPath);
      const port = await freePort();
      server = new ServerProcess(port, logPath);
      await startWithArgs(server, ['serve', '--port', String(port), '--source', `${c.kind}:127.0.0.1:${fake.port}`,
        '--web-root', join(ROOT, 'web-client', 'dist'), ...c.serveArgs]);
      browser = await launch({ webgl: true });
      const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
      await page.goto(`http://127.0.0.1:${port}/`);
      await page.waitForFunction(() => window.emalive && window.emalive.hello && window.emalive.stats.frames > 60,
        null, { timeout: 30000, polling: 100 });
      const hello = await page.evaluate(() => window.emalive.hello);
      if (hello.source.kind !== c.kind) throw new Error(`hello.source.kind is ${hello.source.kind}`);
      if (!hello.rig) throw new Error('no rig in hello');
      const seqs = await page.evaluate(() => window.emalive.recentSeqs());
      for (let i = 1; i < seqs.length; i++) if (!(seqs[i] > seqs[i - 1])) throw new Error(`seq ${seqs[i]} after ${seqs[i - 1]}`);
      const s = await page.evaluate(() => ({ ...window.emalive.stats }));
      if (s.decodeErrors) throw new Error(`${s.decodeErrors} decode errors`);
      await page.waitForFunction(() => window.emalive.stats.meshFrames > 10, null, { timeout: 20000, polling: 100 });
      const a = await page.evaluate(() => window.emalive.tongueVertexChecksum());
      let b = a;
      for (let k = 0; k < 20 && b === a; k++) { await sleep(250); b = await page.evaluate(() => window.emalive.tongueVertexChecksum()); }
      if (b === a) throw new Error('the tongue did not move in 5 s');
      await page.screenshot({ path: join(artifacts, `network-${c.kind}.png`) });
      console.log(`ok - ${name} (${Date.now() - t0} ms; ${s.frames} frames, ${hello.sensors.length} sensors, rig ${hello.rig.name})`);
      results.passed++;
    } catch (e) {
      console.log(`not ok - ${name}: ${e.message}; see ${logPath}`);
      results.failed++;
    } finally {
      if (browser) await browser.close().catch(() => {});
      if (server) await server.stop().catch(() => {});
      if (fake && fake.proc.exitCode === null) fake.proc.kill('SIGTERM');
    }
  }
  return results;
}

// ServerProcess.start with an explicit command line (its default one replays a file), through
// the EMALIVE_E2E_SERVE_ARGS override it honours.
async function startWithArgs(server, args) {
  const saved = process.env.EMALIVE_E2E_SERVE_ARGS;
  process.env.EMALIVE_E2E_SERVE_ARGS = args.join(' ');
  try { await server.start(); } finally {
    if (saved === undefined) delete process.env.EMALIVE_E2E_SERVE_ARGS; else process.env.EMALIVE_E2E_SERVE_ARGS = saved;
  }
}

export const networkSourceTestCount = cases().length;
