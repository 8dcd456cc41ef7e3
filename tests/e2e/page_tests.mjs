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
