// Starts and stops the server under test: `emalive serve` (default) or, with EMALIVE_E2E_MOCK=1,
// web-client/dev/mock-server.mjs (only to develop these tests; it is not the system under test).
import { spawn, spawnSync } from 'node:child_process';
import { existsSync, createWriteStream, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { createServer } from 'node:net';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const ROOT = resolve(join(dirname(fileURLToPath(import.meta.url)), '..', '..'));
export const DIST = join(ROOT, 'web-client', 'dist');
export const useMock = process.env.EMALIVE_E2E_MOCK === '1';

export function emaliveBinary() {
  return process.env.EMALIVE_BIN || join(ROOT, 'build', 'release', 'server', 'cli', 'emalive');
}

// null when `serve` can run, else the reason to skip.
export function serveUnavailable() {
  if (useMock) return null;
  const bin = emaliveBinary();
  if (!existsSync(bin)) return `${bin} not built (set EMALIVE_BIN or build build/release)`;
  const r = spawnSync(bin, ['serve', '--help'], { encoding: 'utf8', timeout: 10000 });
  const text = `${r.stdout}${r.stderr}`;
  if (r.status !== 0 || /not available yet|reserved/i.test(text)) return `'emalive serve' is not implemented yet (${bin})`;
  return null;
}

export function freePort() {
  return new Promise((res, rej) => {
    const s = createServer();
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => res(port)); });
    s.on('error', rej);
  });
}

// A 30 s simulated mngu0 session (`emalive simulate`, fixed seed), made once per test run: the
// replay the viewer is tested on, with tongue coils the demo rig follows.
let sessionAmp = '';
function simulatedSession() {
  if (sessionAmp) return sessionAmp;
  const dir = mkdtempSync(join(tmpdir(), 'emalive-e2e-session-'));
  const r = spawnSync(emaliveBinary(), ['simulate', dir, '--seconds', '30', '--seed', '7'], { encoding: 'utf8', timeout: 60000 });
  if (r.status !== 0) throw new Error(`emalive simulate failed (${r.status}): ${r.stderr}`);
  process.on('exit', () => rmSync(dir, { recursive: true, force: true }));
  sessionAmp = join(dir, '0001.amp');
  return sessionAmp;
}

// The command line for `serve`. EMALIVE_E2E_SERVE_ARGS overrides it entirely ({port}, {dist}
// placeholders); otherwise --port, a replay --source (EMALIVE_E2E_SOURCE, else a simulated
// session) and, if `serve --help`
// lists one of the usual flags for it, the viewer directory.
export function serveArgs(port) {
  if (process.env.EMALIVE_E2E_SERVE_ARGS) {
    return process.env.EMALIVE_E2E_SERVE_ARGS.split(/\s+/).filter(Boolean).map((a) => a.replace('{port}', String(port)).replace('{dist}', DIST));
  }
  const args = ['serve', '--port', String(port)];
  const source = process.env.EMALIVE_E2E_SOURCE || `replay:${simulatedSession()}?loop=1`;
  if (source) args.push('--source', source);
  const help = spawnSync(emaliveBinary(), ['serve', '--help'], { encoding: 'utf8' }).stdout || '';
  const webFlag = ['--web-root', '--web-dir', '--static-root', '--static', '--www', '--viewer-dir', '--viewer'].find((f) => new RegExp(`${f}\\b`).test(help));
  if (webFlag) args.push(webFlag, DIST);
  return args;
}

export class ServerProcess {
  constructor(port, logPath, extraArgs = []) { this.port = port; this.logPath = logPath; this.extraArgs = extraArgs; this.proc = null; }
  // query: appended to the readiness probe (a viewer token)
  async start(query = '') {
    const log = createWriteStream(this.logPath, { flags: 'a' });
    let cmd, args;
    if (useMock) { cmd = process.execPath; args = [join(ROOT, 'web-client', 'dev', 'mock-server.mjs'), '--port', String(this.port), '--dist', DIST]; }
    else { cmd = emaliveBinary(); args = [...serveArgs(this.port), ...this.extraArgs]; }
    log.write(`$ ${cmd} ${args.join(' ')}\n`);
    this.command = `${cmd} ${args.join(' ')}`;
    this.proc = spawn(cmd, args, { cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'] });
    this.proc.stdout.pipe(log, { end: false }); this.proc.stderr.pipe(log, { end: false });
    this.exited = new Promise((res) => this.proc.on('exit', (code, sig) => res({ code, sig })));
    const deadline = Date.now() + 30000;
    for (;;) {
      const early = await Promise.race([this.exited, new Promise((r) => setTimeout(() => r(null), 200))]);
      if (early) throw new Error(`server exited during start-up (code ${early.code}, signal ${early.sig}); see ${this.logPath}; command: ${this.command}`);
      try {
        const r = await fetch(`http://127.0.0.1:${this.port}/api/session${query}`);
        if (r.ok) return;
      } catch { /* not listening yet */ }
      if (Date.now() > deadline) throw new Error(`server did not answer /api/session within 30 s; see ${this.logPath}`);
    }
  }
  async stop() {
    if (!this.proc || this.proc.exitCode !== null) return;
    this.proc.kill('SIGTERM');
    const r = await Promise.race([this.exited, new Promise((res) => setTimeout(() => res(null), 10000))]);
    if (!r) { this.proc.kill('SIGKILL'); await this.exited; throw new Error('server did not exit within 10 s of SIGTERM'); }
    return r;
  }
}
