// End-to-end: the simulation page's "Plan a study" view (web/sim.html?view=plan, web/sim/plan.js)
// in real headless Chromium, served as a static site. A small power analysis runs in the page's
// workers and its CSV and SVG are `trustaware power`'s byte for byte for the same settings and
// seed (the page's PowerPlan merges the workers' counts and writes both with the CLI's own
// library writers); the tables show the same powers; the URL restores every setting; cancel
// stops every worker; a bad grid names the field; axe finds nothing serious; a screenshot goes
// to tests/e2e/artifacts/sim-plan.png (looked at by hand when the view changes).
//
// Needs `bash scripts/build` first (web/pkg-analysis and target/release/trustaware).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, BIN, WEB, assertCancelled, seriousA11yViolations, staticSiteSuite } from './harness.mjs';

const openSite = staticSiteSuite(join('pkg-analysis', 'analysis_bg.wasm'));
const open = (query) => openSite(`/sim.html${query}`, { width: 1300, height: 900 });

async function waitState(page, states, timeout = 120000) {
  await page.waitForFunction((s) => s.includes(document.getElementById('plan-status').dataset.state), states, { timeout });
  return page.locator('#plan-status').getAttribute('data-state');
}

async function downloadText(page, selector) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  return { name: download.suggestedFilename(), text: readFileSync(await download.path(), 'utf8') };
}

const SMALL = { participants: '6:6:12', replications: '20', seed: '5' };
const cli = (format) => execFileSync(BIN, ['power', '--study', join(WEB, 'studies', 'default.json'),
  '--participants', SMALL.participants, '--replications', SMALL.replications, '--seed', SMALL.seed,
  '--quiet', '--format', format], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

test('a small grid gives the CLI\'s CSV and SVG byte for byte, and the tables its numbers', async () => {
  const { page, context, errors } = await open(`?view=plan&${new URLSearchParams(SMALL)}&run=1`);
  assert.equal(await waitState(page, ['done', 'error', 'cancelled']), 'done', await page.locator('#plan-status').textContent());
  const csv = await downloadText(page, '#plan-csv');
  assert.equal(csv.name, 'trustaware-power.csv');
  const native = cli('csv');
  assert.equal(native.split('\n').length, 1 + 2 * 4 * 4 + 1, 'a row per N x measure x test');
  assert.equal(csv.text, native);
  const svg = await downloadText(page, '#plan-svg');
  assert.equal(svg.text, cli('svg'));
  assert.equal(await page.locator('#plan-curves svg polyline').count(), 4 * 4);
  // The table's cells are the CSV's powers to three decimals.
  const row = native.split('\n')[1].split(',');
  assert.deepEqual(row.slice(0, 3), ['6', 'average_trust', 'omnibus']);
  const cells = page.locator('table[data-measure="average_trust"] tbody tr').first().locator('td');
  assert.equal(await cells.first().textContent(), `${Number(row[4]).toFixed(3)} ± ${Number(row[5]).toFixed(3)}`);
  // A pair a hypothesis names: its power in the hypothesis' direction, the sign errors in brackets.
  const pair = native.split('\n')[3].split(',');
  assert.deepEqual(pair.slice(0, 4), ['6', 'average_trust', 'non-learner_vs_adaptive', 'average_trust: adaptive > non-learner']);
  assert.equal(await cells.nth(2).textContent(), `${Number(pair[4]).toFixed(3)} ± ${Number(pair[5]).toFixed(3)} [${Number(pair[6]).toFixed(3)}]`);
  // The hypotheses' verdicts are the CLI's, one line each, the paper's fourteen.
  const { estimate } = JSON.parse(cli('json'));
  const items = page.locator('#plan-hypotheses li');
  assert.equal(await items.count(), 14);
  assert.deepEqual(await items.allTextContents(), estimate.hypotheses.map((h) => `${h.hypothesis}: ${h.verdict}`));
  assert.equal(await page.locator('#plan-hypotheses li[data-state="not-simulated"]').count(), 6);
  assert.equal(await page.locator('table.power').count(), 4);
  assert.deepEqual(await seriousA11yViolations(page), []);
  await page.screenshot({ path: join(ARTIFACTS, 'sim-plan.png'), fullPage: true });
  assert.deepEqual(errors, []);
  await context.close();
});

test('the URL restores the settings, and the share link carries them', async () => {
  const q = { participants: '9,18', replications: '40', alpha: '0.01', targets: '0.7,0.95', seed: '11',
    health_weight: 'beta:2,3', preference_noise: '0.1', null: 'adaptive', study: 'paper' };
  const { page, context, errors } = await open(`?view=plan&${new URLSearchParams(q)}`);
  await waitState(page, ['idle']);
  for (const [k, v] of Object.entries(q)) assert.equal(await page.inputValue(`#plan-${k}`), v, k);
  assert.equal(await page.isHidden('#sweep-view'), true);
  const share = new URL(await page.getAttribute('#plan-share', 'href'));
  for (const [k, v] of Object.entries(q)) assert.equal(share.searchParams.get(k), v, k);
  assert.equal(share.searchParams.get('run'), '1');
  const command = await page.locator('#plan-cli').textContent();
  assert.match(command, /--participants 9,18 --replications 40 --alpha 0.01 --target 0.7,0.95 --seed 11/);
  assert.match(command, /--null adaptive/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a bad grid names the field and starts no worker', async () => {
  const { page, context, errors } = await open('?view=plan&participants=2:1:4');
  await waitState(page, ['idle']);
  await page.click('#plan-run');
  await page.waitForFunction(() => document.getElementById('plan-error').textContent !== '');
  assert.match(await page.locator('#plan-error').textContent(), /participants/);
  assert.equal(await page.getAttribute('#plan-participants', 'aria-invalid'), 'true');
  assert.equal(page.workers().length, 0);
  assert.deepEqual(errors, []);
  await context.close();
});

test('cancel stops every worker', async () => {
  const { page, context, errors } = await open('?view=plan&participants=6:6:30&replications=400');
  await waitState(page, ['idle']);
  await page.click('#plan-run');
  await page.waitForFunction(() => document.getElementById('plan-progress').value > 0, null, { timeout: 60000 });
  assert.ok(page.workers().length >= 1, 'workers should be running');
  await page.click('#plan-cancel');
  assert.equal(await waitState(page, ['cancelled']), 'cancelled');
  await assertCancelled(page, '#plan-run', '#plan-results');
  assert.deepEqual(errors, []);
  await context.close();
});

test('without settings in the URL the form starts from the CLI\'s own defaults (trustaware power --help)', async () => {
  const help = execFileSync(BIN, ['power', '--help'], { encoding: 'utf8' });
  /** The `[default: ...]` of `--flag` in the help text. */
  const flagDefault = (flag) => {
    const m = help.match(new RegExp(`--${flag} <[^>]+>[\\s\\S]*?\\[default: ([^\\]]+)\\]`));
    assert.ok(m, `--${flag} has a default in --help`);
    return m[1];
  };
  const { page, context, errors } = await open('?view=plan');
  await waitState(page, ['idle']);
  for (const [field, flag] of [['participants', 'participants'], ['replications', 'replications'], ['alpha', 'alpha'],
    ['targets', 'target'], ['seed', 'seed'], ['health_weight', 'health-weight'], ['preference_noise', 'preference-noise']]) {
    assert.equal(await page.inputValue(`#plan-${field}`), flagDefault(flag), field);
  }
  assert.deepEqual(errors, []);
  await context.close();
});
