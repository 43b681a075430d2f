// End-to-end: the simulation page (web/sim.html) in real headless Chromium, served as a static
// site. A small sweep runs to completion in the page's workers and matches the native CLI
// number for number; the page's CSV header is the CLI's and a bad axis shows the CLI's parser
// message (the page takes both from the wasm module); the plots have the expected cells and
// lines; CSV (with the CLI's provenance lines), SVG and 300 dpi PNG export work; the size choice
// redraws the figures; the URL re-runs the same sweep; cancel stops every worker; a
// screenshot of each figure is written
// to tests/e2e/artifacts/ (looked at by hand when the plots change).
//
// Needs `bash scripts/build` first (web/pkg-analysis and target/release/trustaware).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, BIN, WEB, assertCancelled, seriousA11yViolations, staticSiteSuite } from './harness.mjs';

const openSite = staticSiteSuite(join('pkg-analysis', 'analysis_bg.wasm'));
const open = (query) => openSite(`/sim.html${query}`, { width: 1200, height: 900 });

async function waitDone(page, timeout = 60000) {
  await page.waitForFunction(() => ['done', 'error', 'cancelled'].includes(document.getElementById('status').dataset.state), null, { timeout });
  const state = await page.locator('#status').getAttribute('data-state');
  assert.equal(state, 'done', await page.locator('#status').textContent());
}

async function downloadText(page, click) {
  const [download] = await Promise.all([page.waitForEvent('download'), click()]);
  return { name: download.suggestedFilename(), text: readFileSync(await download.path(), 'utf8') };
}

/**
 * The page's CSV lines against the CLI's: `#` lines and the header (the core's, both ways) equal
 * as text, every other field equal as a number (JavaScript and Rust may print a number
 * differently, never a different one), or as text if not a number.
 */
function assertSameTable(lines, native) {
  assert.equal(lines.length, native.length);
  const header = lines.find((l) => !l.startsWith('#')).split(',');
  lines.forEach((line, i) => {
    if (line.startsWith('#') || !/^[a-z-]+,[\d.-]/.test(line)) { assert.equal(line, native[i], `line ${i}`); return; }
    const a = line.split(',');
    const b = native[i].split(',');
    header.forEach((col, k) => {
      const [x, y] = [Number(a[k]), Number(b[k])];
      if (Number.isNaN(x) || Number.isNaN(y)) assert.equal(a[k], b[k], `row ${i} ${col}`);
      else assert.equal(x, y, `row ${i} ${col}: ${x} vs native ${y}`);
    });
  });
}

const SMALL = '?preset=custom&wr=0,0.5,1&wh=0:0.25:1&d=0.3,0.7&sims=3&sites=12&seed=7';
const SMALL_CLI = ['simulate', '--quiet', '--strategy', 'non-adaptive', '--robot-health-weight', '0,0.5,1',
  '--human-health-weight', '0:0.25:1', '--threat-level', '0.3,0.7', '--sims', '3', '--sites', '12', '--seed', '7'];

test('a small sweep runs to completion, plots every cell, exports CSV and SVG, equals the CLI', async () => {
  const { page, context, errors } = await open(SMALL);
  assert.deepEqual(await seriousA11yViolations(page), []);
  await page.click('#run');
  await waitDone(page);
  // 3 robot weights x 5 human weights, two threat levels: two panels of 15 cells.
  const heat = page.locator('figure[data-figure="heatmap"]');
  assert.equal(await heat.locator('g.heatmap-cells').count(), 2);
  assert.equal(await heat.locator('rect.cell').count(), 30);
  assert.equal(await heat.locator('g.colour-bar').count(), 1);
  assert.deepEqual(await seriousA11yViolations(page), [], 'the page with its results');
  // Two threat levels but 15 weight pairs: too many lines for a trust-vs-d plot; one robot
  // weight is not given, so no strategy plot either.
  assert.equal(await page.locator('figure.plot').count(), 1);

  const csv = await downloadText(page, () => page.click('#csv'));
  assert.equal(csv.name, 'trustaware-sweep.csv');
  const all = csv.text.trim().split('\n');
  assert.ok(existsSync(BIN), `${BIN} is missing: run scripts/build first`);
  const nativeAll = execFileSync(BIN, SMALL_CLI, { encoding: 'utf8' }).trim().split('\n');
  // The provenance: the core's `#` lines, the CLI's own, before the header.
  const comments = (ls) => ls.filter((l) => l.startsWith('#'));
  assert.deepEqual(comments(all), comments(nativeAll));
  assert.ok(all.includes('# seed: 7') && all.includes('# sites: 12') && all.includes('# robot_health_weights: 0,0.5,1'));
  const lines = all.slice(comments(all).length);
  assert.equal(lines.length, 31);
  // The page's workers and the native CLI: same cells, same seeds, same humans and threats,
  // and the same numbers bit for bit (the core computes everything with libm, natively and in
  // wasm), so every column must print the same value.
  const native = nativeAll.slice(comments(nativeAll).length);
  assert.equal(native.length, lines.length);
  assertSameTable(lines, native);

  const svg = await downloadText(page, () => heat.locator('button.download-svg').click());
  assert.equal(svg.name, 'trustaware-heatmap-end_trust-screen.svg');
  assert.match(svg.text, /^<\?xml version="1.0"/);
  assert.equal((svg.text.match(/<rect class="cell"/g) ?? []).length, 30);
  assert.match(svg.text, /class="x-label"[^>]*>Robot&#39;s health weight w<tspan/);
  assert.match(svg.text, /class="y-label"[^>]*>Human&#39;s health weight w<tspan/);

  // The single-column size: the figure is drawn again 3.4 in wide, and its PNG is 3.4 x 300
  // pixels wide, as tall as the SVG's aspect says, and not blank.
  await page.selectOption('#size', 'single');
  await page.waitForFunction(() => document.querySelector('figure[data-figure="heatmap"] svg')?.dataset.size === 'single');
  const single = await downloadText(page, () => heat.locator('button.download-svg').click());
  assert.equal(single.name, 'trustaware-heatmap-end_trust-single.svg');
  const [, wIn, hIn] = single.text.match(/width="([\d.]+)in" height="([\d.]+)in"/);
  assert.equal(Number(wIn), 3.4);
  const [png] = await Promise.all([page.waitForEvent('download'), heat.locator('button.download-png').click()]);
  assert.equal(png.suggestedFilename(), 'trustaware-heatmap-end_trust-single.png');
  const bytes = readFileSync(await png.path());
  const info = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.naturalWidth;
    c.height = img.naturalHeight;
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    let ink = 0;
    for (let i = 0; i < px.length; i += 4 * 97) {
      colours.add(`${px[i]},${px[i + 1]},${px[i + 2]}`);
      if (px[i] < 200 || px[i + 1] < 200 || px[i + 2] < 200) ink++;
    }
    return { width: img.naturalWidth, height: img.naturalHeight, colours: colours.size, ink };
  }, bytes.toString('base64'));
  assert.equal(info.width, 1020, '3.4 in at 300 dpi');
  assert.equal(info.height, Math.round(Number(hIn) * 300));
  assert.ok(info.colours > 20 && info.ink > 100, `the PNG has a picture: ${JSON.stringify(info)}`);

  // The URL holds the settings: opening it with run=1 re-runs the same sweep by itself.
  const share = await page.locator('#share').getAttribute('href');
  assert.match(share, /wr=0%2C0.5%2C1/);
  assert.match(share, /run=1/);
  const again = await context.newPage();
  await again.goto(share);
  await waitDone(again);
  const csv2 = await downloadText(again, () => again.click('#csv'));
  assert.equal(csv2.text, csv.text);
  assert.deepEqual(errors, []);
  await context.close();
});

test('per-human rows on request: the page\'s second CSV is `simulate --per-human`\'s', async () => {
  const plain = await open(`${SMALL}&run=1`);
  await waitDone(plain.page);
  assert.equal(await plain.page.locator('#csv-humans').isHidden(), true, 'offered only when asked for');
  await plain.context.close();
  const { page, context, errors } = await open(`${SMALL}&per_human=true&run=1`);
  await waitDone(page);
  assert.equal(await page.locator('#per_human').isChecked(), true);
  const csv = await downloadText(page, () => page.click('#csv-humans'));
  assert.equal(csv.name, 'trustaware-sweep-humans.csv');
  const lines = csv.text.trim().split('\n');
  const native = execFileSync(BIN, [...SMALL_CLI, '--per-human'], { encoding: 'utf8' }).trim().split('\n');
  assert.equal(lines.length, native.length);
  // 30 cells x 3 humans, after the provenance lines and the header.
  assert.equal(lines.filter((l) => !l.startsWith('#')).length, 1 + 30 * 3);
  assertSameTable(lines, native);
  assert.deepEqual(errors, []);
  await context.close();
});

test('bad settings are reported naming the field, and nothing runs', async () => {
  const { page, context } = await open('?preset=custom&wr=0,1.5&wh=0.5&d=0.7');
  await page.click('#run');
  await page.waitForFunction(() => document.getElementById('form-error').textContent !== '');
  assert.match(await page.locator('#form-error').textContent(), /^wr: 1\.5 is not in \[0, 1\]/);
  assert.equal(await page.locator('#wr').getAttribute('aria-invalid'), 'true');
  assert.equal(await page.locator('#status').getAttribute('data-state'), 'idle');
  assert.equal(page.workers().length, 0);
  await context.close();
  // No strategy ticked: the first of the (generated) checkboxes is marked.
  const none = await open('?preset=custom&strategies=');
  await none.page.click('#run');
  await none.page.waitForFunction(() => document.getElementById('form-error').textContent !== '');
  assert.match(await none.page.locator('#form-error').textContent(), /^strategies: /);
  assert.equal(await none.page.locator('input[name="strategy"]').first().getAttribute('aria-invalid'), 'true');
  await none.context.close();
});

test('the page CSV header is the CLI\'s, whatever the strategies', async () => {
  // Every strategy the form offers (the checkboxes come from the core's list), one tiny cell each.
  const { page, context, errors } = await open('?preset=custom&strategies=non-learner,non-adaptive,adaptive&wr=0.5&wh=0.5&d=0.7&sims=1&sites=3&run=1');
  await waitDone(page);
  const boxes = await page.locator('input[name="strategy"]').evaluateAll((els) => els.map((e) => [e.value, e.checked]));
  assert.deepEqual(boxes, [['non-learner', true], ['non-adaptive', true], ['adaptive', true]]);
  const csv = await downloadText(page, () => page.click('#csv'));
  const native = execFileSync(BIN, ['simulate', '--quiet', '--strategy', 'non-learner,non-adaptive,adaptive',
    '--robot-health-weight', '0.5', '--human-health-weight', '0.5', '--threat-level', '0.7', '--sims', '1',
    '--sites', '3', '--seed', '0'], { encoding: 'utf8' });
  const [pageHeader, ...pageRows] = csv.text.trim().split('\n');
  const [cliHeader, ...cliRows] = native.trim().split('\n');
  assert.equal(pageHeader, cliHeader);
  assert.deepEqual(pageRows.map((r) => r.split(',')[0]), cliRows.map((r) => r.split(',')[0]));
  assert.deepEqual(errors, []);
  await context.close();
});

test('a bad axis is reported with the core parser\'s message, the CLI\'s', async () => {
  // `0b1` is a number to JavaScript's Number() (1) but not to Rust's f64 parser.
  for (const [axis, flag] of [['0b1', '--robot-health-weight'], ['0:0:1', '--robot-health-weight']]) {
    const { page, context } = await open(`?preset=custom&wr=${encodeURIComponent(axis)}&wh=0.5&d=0.7`);
    await page.click('#run');
    await page.waitForFunction(() => document.getElementById('form-error').textContent !== '');
    const shown = await page.locator('#form-error').textContent();
    assert.match(shown, /^wr: /);
    let cli = null;
    try {
      execFileSync(BIN, ['simulate', '--quiet', flag, axis], { encoding: 'utf8', stdio: 'pipe' });
    } catch (e) {
      cli = e;
    }
    assert.equal(cli?.status, 2, `the CLI rejects ${axis}`);
    assert.ok(cli.stderr.includes(`': ${shown.slice('wr: '.length)}\n`), `CLI said ${cli.stderr}, the page ${shown}`);
    assert.equal(await page.locator('#wr').getAttribute('aria-invalid'), 'true');
    assert.equal(page.workers().length, 0);
    await context.close();
  }
});

test('cancel stops every worker and the page stays responsive while running', async () => {
  // The paper's whole weight sweep: long enough to cancel half-way.
  const { page, context, errors } = await open('?preset=heatmap&sims=10');
  await page.click('#run');
  await page.waitForFunction(() => document.getElementById('progress').value > 0, null, { timeout: 30000 });
  assert.ok(page.workers().length >= 1, 'workers should be running');
  // The main thread only relays progress, so it keeps rendering and handling input while the
  // workers compute: a frame is painted and the status shows the time left; then the Cancel
  // click below is handled mid-run. (No timing threshold: tests do not time.)
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r())));
  assert.match(await page.locator('#status').textContent(), /left/);
  await page.click('#cancel');
  await page.waitForFunction(() => document.getElementById('status').dataset.state === 'cancelled');
  await assertCancelled(page, '#run', '#results');
  assert.deepEqual(errors, []);
  await context.close();
});

// Each of the paper's figures with its preset (fewer humans per cell, so this stays quick), to
// look at: tests/e2e/artifacts/sim-<figure>.png.
const FIGURES = [
  { query: '?preset=heatmap&sims=3', figure: 'heatmap', check: async (f) => assert.equal(await f.locator('rect.cell').count(), 2 * 21 * 21) },
  { query: '?preset=threat&sims=6', figure: 'threat', check: async (f) => assert.equal(await f.locator('g.panel g.series').count(), 2 * 3) },
  { query: '?preset=adaptive&sims=6', figure: 'strategies', check: async (f) => assert.equal(await f.locator('g.panel g.series').count(), 2 * 2) },
  { query: '?preset=adaptive-threat&sims=6', figure: 'threat', name: 'adaptive-threat', check: async (f) => assert.equal(await f.locator('g.panel g.series').count(), 2 * 2) },
];

for (const { query, figure, name, check } of FIGURES) {
  test(`preset ${name ?? figure}: the figure renders, with axes and a legend or colour scale`, async () => {
    const { page, context, errors } = await open(`${query}&run=1`);
    await waitDone(page, 120000);
    const f = page.locator(`figure[data-figure="${figure}"]`);
    assert.equal(await f.count(), 1);
    // The preset's figure and no other: no panels for axes the paper's figure does not have.
    assert.equal(await page.locator('figure.plot').count(), 1);
    assert.equal(await f.locator('g.panel').count(), 2, 'two panels, as the paper');
    await check(f);
    assert.ok(await f.locator('text').count() > 10, 'axis labels and ticks');
    await f.screenshot({ path: join(ARTIFACTS, `sim-${name ?? figure}.png`) });
    assert.deepEqual(errors, []);
    await context.close();
  });
}
