// Decode benchmark: µs per mesh frame for the demo tongue (~3 k vertices) and a 10 k-vertex
// mesh, in Node and in Chromium (headless, via playwright-core) when available.
//   node bench/decode.bench.mjs        (or: npm run bench)
// Chromium's performance.now() is coarsened to 0.1 ms, so each figure there is a mean over
// ≥150 ms of back-to-back decodes; the median of 7 such rounds is printed.
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { join, dirname, extname, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { performance } from 'node:perf_hooks';
import { runDecodeBench } from './decode_core.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const print = (where, rows) => {
  console.log(`\n${where}`);
  for (const r of rows) console.log(`  ${r.case.padEnd(52)} ${r.us.toFixed(2).padStart(9)} µs/message${r.bytes ? `  (${r.bytes} bytes)` : ''}`);
};

print(`Node ${process.version}`, runDecodeBench(() => performance.now()));

let launch, chromiumMissing;
try { ({ launch, chromiumMissing } = await import('../../tests/e2e/browser.mjs')); } catch { /* tests/ not present */ }
const why = chromiumMissing ? chromiumMissing() : 'tests/e2e/browser.mjs not found';
if (why) { console.log(`\nChromium: skipped (${why})`); process.exit(0); }

const server = createServer(async (req, res) => {
  const p = normalize(decodeURIComponent(new URL(req.url, 'http://x').pathname));
  const file = join(root, p);
  if (!file.startsWith(root)) { res.writeHead(404); return res.end(); }
  try {
    const body = await readFile(file);
    res.writeHead(200, { 'content-type': /\.(m?js)$/.test(extname(file)) ? 'text/javascript' : 'text/html' });
    res.end(body);
  } catch { res.writeHead(404); res.end(); }
});
await new Promise((r) => server.listen(0, '127.0.0.1', r));
const browser = await launch({ webgl: false });
try {
  const page = await browser.newPage();
  await page.goto(`http://127.0.0.1:${server.address().port}/bench/browser.html`);
  await page.waitForFunction(() => window.__bench, null, { timeout: 120000 });
  const version = browser.version();
  print(`Chromium ${version} (headless)`, await page.evaluate(() => window.__bench));
} finally { await browser.close(); server.close(); }
