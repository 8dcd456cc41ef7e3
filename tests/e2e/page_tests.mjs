// Runs a list of browser tests in order on one page, as the targets and template suites do:
// one TAP-like line each ("ok - NAME: test (ms)", "not ok - ...", "# SKIP why"); a failure keeps
// a screenshot in the artefacts; a failure of one of the first two tests (the set-up the others
// build on) skips the rest, as does a Skip thrown by any test.
import { join } from 'node:path';

export class Skip extends Error {}

export async function runOnPage(suite, tests, page, artifacts, results) {
  let skipRest = '';
  for (const t of tests) {
    if (skipRest) { console.log(`ok - ${suite}: ${t.name} # SKIP ${skipRest}`); results.skipped++; continue; }
    const t0 = Date.now();
    try {
      await t.fn();
      console.log(`ok - ${suite}: ${t.name} (${Date.now() - t0} ms)`); results.passed++;
    } catch (e) {
      if (e instanceof Skip) { console.log(`ok - ${suite}: ${t.name} # SKIP ${e.message}`); results.skipped++; skipRest = e.message; continue; }
      console.log(`not ok - ${suite}: ${t.name}: ${e.message}`); results.failed++;
      await page.screenshot({ path: join(artifacts, `failed-${suite}-${tests.indexOf(t)}.png`) }).catch(() => {});
      if (t === tests[0] || t === tests[1]) skipRest = `an earlier ${suite} test failed`;
    }
  }
}

// `node tests/e2e/SUITE.mjs` on its own (run.mjs runs the suites together): skips with a message
// when serve or chromium is missing (a failure with EMALIVE_E2E_STRICT=1), else runs `run` with
// the artefacts folder and exits 1 on a failure.
export async function runStandalone(suite, testCount, run) {
  const { mkdirSync } = await import('node:fs');
  const { ROOT, serveUnavailable } = await import('./server.mjs');
  const { chromiumMissing } = await import('./browser.mjs');
  const artifacts = process.env.EMALIVE_E2E_ARTIFACTS || join(ROOT, 'build', 'e2e-artifacts');
  const strict = process.env.EMALIVE_E2E_STRICT === '1';
  const why = serveUnavailable() || chromiumMissing();
  if (why) {
    console.log(`SKIP ${suite} e2e: ${why}`);
    console.log(`0 passed, ${strict ? 1 : 0} failed, ${testCount} skipped`);
    process.exit(strict ? 1 : 0);
  }
  mkdirSync(artifacts, { recursive: true });
  const r = await run(artifacts);
  console.log(`${r.passed} passed, ${r.failed} failed, ${r.skipped} skipped`);
  process.exit(r.failed ? 1 : 0);
}
