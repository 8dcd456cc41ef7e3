// Launches Debian's Chromium through playwright-core (Playwright's own browser download cannot
// work on these machines): headless, no sandbox (root in CI containers), a fresh profile,
// SwiftShader for WebGL without a GPU. Used by the e2e tests and web-client's dev scripts.
import { createRequire } from 'node:module';
import { existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const webClient = join(dirname(fileURLToPath(import.meta.url)), '..', '..', 'web-client');
const require = createRequire(join(webClient, 'package.json'));

export const CHROMIUM = process.env.EMALIVE_CHROMIUM || '/usr/bin/chromium';

export function chromiumMissing() {
  if (!existsSync(CHROMIUM)) return `${CHROMIUM} not found (apt-get install chromium, or set EMALIVE_CHROMIUM)`;
  try { require.resolve('playwright-core'); } catch { return 'playwright-core is not installed (npm ci in web-client/)'; }
  return null;
}

export async function launch({ webgl = true, extraArgs = [] } = {}) {
  const { chromium } = require('playwright-core');
  // Playwright itself gives every launch() a fresh temporary --user-data-dir (it refuses the flag).
  const args = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--no-first-run', '--disable-dev-shm-usage',
    ...(webgl ? ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'] : ['--disable-3d-apis']), ...extraArgs];
  return chromium.launch({ executablePath: CHROMIUM, headless: true, args });
}
