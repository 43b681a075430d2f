// End-to-end: the design check panel of the simulation page's "Plan a study" view
// (web/sim.html?view=plan, web/sim/plan.js) in real headless Chromium, served as a static site.
// A small check runs in the page's workers (the analysis module's CheckPlan) and the panel shows
// `trustaware check`'s report line for line and its warnings, field and sentence, for the same
// settings and seed; a config file's own hypotheses are the ones checked, one that runs the other
// way warned by its entry; a bad hypothesis names its entry and starts no worker; the panel starts
// from `trustaware check --help`'s defaults.
//
// Needs `bash scripts/build` first (web/pkg-analysis and target/release/trustaware).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, BIN, WEB, seriousA11yViolations, staticSiteSuite } from './harness.mjs';

const openSite = staticSiteSuite(join('pkg-analysis', 'analysis_bg.wasm'));
const open = (query) => openSite(`/sim.html${query}`, { width: 1300, height: 900 });

async function waitCheck(page, states, timeout = 180000) {
  await page.waitForFunction((s) => s.includes(document.getElementById('check-status').dataset.state), states, { timeout });
  return page.locator('#check-status').getAttribute('data-state');
}

const SMALL = { check_participants: '9', check_grid: '9,15', check_replications: '4', check_seed: '2' };
/** `trustaware check` of `study` (a path under web/, as the page names it) with SMALL's settings. */
const cli = (study, format) => execFileSync(BIN, ['check', '--study', study, '--participants', SMALL.check_participants,
  '--grid', SMALL.check_grid, '--replications', SMALL.check_replications, '--seed', SMALL.check_seed, '--format', format],
{ encoding: 'utf8', cwd: WEB, stdio: ['ignore', 'pipe', 'pipe'] });

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));

test('a small check shows the CLI\'s report line for line and its warnings', async () => {
  const { page, context, errors } = await open(`?view=plan&${new URLSearchParams(SMALL)}&check=1`);
  assert.equal(await waitCheck(page, ['done', 'error', 'cancelled']), 'done', await page.locator('#check-status').textContent());
  assert.equal(await page.locator('#check-report').textContent(), cli('studies/default.json', 'text').replace(/\n$/, ''));
  const native = JSON.parse(cli('studies/default.json', 'json'));
  assert.ok(native.warnings.length > 0, 'four simulated studies of 15 people reach no 80%: warnings to show');
  const items = page.locator('#check-warnings li');
  assert.deepEqual(await items.allTextContents(), native.warnings.map((w) => `${w.field}: ${w.message}`));
  assert.deepEqual(await items.evaluateAll((lis) => lis.map((li) => li.dataset.field)), native.warnings.map((w) => w.field));
  assert.match(await page.locator('#check-status').textContent(), new RegExp(`${native.warnings.length} problems found`));
  assert.match(await page.locator('#check-cli').textContent(),
    /^trustaware check --study web\/studies\/default\.json --participants 9 --grid 9,15 --replications 4 --alpha 0\.05 --target 0\.8 --seed 2 --health-weight uniform --trust-memory 0$/);
  assert.deepEqual(await seriousA11yViolations(page), []);
  await page.locator('#check-panel').screenshot({ path: join(ARTIFACTS, 'sim-check.png') });
  assert.deepEqual(errors, []);
  await context.close();
});

test('a config file\'s hypotheses are the ones checked; one running the other way is warned by its entry', async () => {
  const mine = structuredClone(DEFAULT);
  mine.hypotheses = ['end_trust: adaptive > non-adaptive', 'performance: non-learner > adaptive'];
  const { page, context, errors } = await open(`?view=plan&study=file&${new URLSearchParams(SMALL)}`);
  await waitCheck(page, ['idle']);
  await page.setInputFiles('#plan-file', { name: 'mine.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(mine)) });
  await page.click('#check-run');
  assert.equal(await waitCheck(page, ['done', 'error', 'cancelled']), 'done', await page.locator('#check-status').textContent());
  const report = await page.locator('#check-report').textContent();
  assert.match(report, /^Design check of mine\.json /);
  assert.match(report, /Hypotheses \(the study config's;/);
  assert.match(report, /\n {2}performance: non-learner > adaptive {2}the simulated effect runs the other way/);
  assert.doesNotMatch(report, /\n {2}average_trust: adaptive/);
  const other = page.locator('#check-warnings li[data-field="hypotheses[1]"]');
  assert.equal(await other.count(), 1);
  assert.match(await other.textContent(), /^hypotheses\[1\]: `performance: non-learner > adaptive`: the simulated effect runs the other way/);
  // A hypothesis on an unknown measure: named by its entry, the study marked, no worker started.
  mine.hypotheses = ['end_trust: adaptive > non-adaptive', 'trust: adaptive > non-learner'];
  await page.setInputFiles('#plan-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(mine)) });
  const workers = page.workers().length;
  await page.click('#check-run');
  await page.waitForFunction(() => document.getElementById('check-error').textContent !== '');
  assert.match(await page.locator('#check-error').textContent(), /hypotheses\[1\].*unknown measure `trust`/);
  assert.equal(await page.getAttribute('#plan-study', 'aria-invalid'), 'true');
  assert.equal(await page.locator('#check-results').isHidden(), true);
  assert.equal(page.workers().length, workers, 'no new worker');
  assert.deepEqual(errors, []);
  await context.close();
});

test('without settings in the URL the panel starts from the CLI\'s own defaults (trustaware check --help)', async () => {
  const help = execFileSync(BIN, ['check', '--help'], { encoding: 'utf8' });
  const flagDefault = (flag) => {
    const m = help.match(new RegExp(`--${flag} <[^>]+>[\\s\\S]*?\\[default: ([^\\]]+)\\]`));
    assert.ok(m, `--${flag} has a default in --help`);
    return m[1];
  };
  const { page, context, errors } = await open('?view=plan');
  await waitCheck(page, ['idle']);
  for (const flag of ['participants', 'grid', 'replications', 'target', 'seed']) {
    assert.equal(await page.inputValue(`#check-${flag}`), flagDefault(flag), flag);
  }
  assert.deepEqual(errors, []);
  await context.close();
});
