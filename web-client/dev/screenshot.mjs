// Screenshots of the viewer against a running server (mock or real), for looking at the page.
//   node dev/screenshot.mjs [URL] [OUT_DIR] [WIDTHxHEIGHT]
import { launch } from '../../tests/e2e/browser.mjs';
import { mkdirSync } from 'node:fs';

const url = process.argv[2] || 'http://127.0.0.1:8090/';
const out = process.argv[3] || '/tmp/emalive-shots';
const [w, h] = (process.argv[4] || '1280x720').split('x').map(Number);
mkdirSync(out, { recursive: true });
const browser = await launch({ webgl: !url.includes('webgl=0') });
const page = await browser.newPage({ viewport: { width: w, height: h } });
page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') console.log(`[${m.type()}] ${m.text()}`); });
page.on('pageerror', (e) => console.log(`[pageerror] ${e.message}`));
await page.goto(url);
await page.waitForFunction(() => window.emalive && window.emalive.stats.frames > 30, null, { timeout: 15000 });
await page.waitForTimeout(2500);
await page.screenshot({ path: `${out}/page-${w}x${h}.png` });
console.log(JSON.stringify(await page.evaluate(() => window.emalive.stats)));
await browser.close();
console.log(`saved ${out}/page-${w}x${h}.png`);
