#!/usr/bin/env node
// Benchmark: a power analysis in headless Chromium, as a researcher plans a study: the
// simulation page's "Plan a study" view (web/sim.html?view=plan, web/sim/plan.js) from a static
// server, run in its workers (one per core), timed from clicking Run to the status saying it is
// done (worker start-up and the module's instantiation included). Beside it, alternating in the
// same run, the baseline: `trustaware power` natively with the same settings (wall and CPU time,
// /usr/bin/time), since this machine's speed varies 4x from day to day and the ratio is the
// figure to read. Each run's CSV from the page is checked against the CLI's, byte for byte.
//
//   bash scripts/build && node scripts/bench-plan.mjs [--runs 2] [--participants 24]
//     [--replications 1000] [--web DIR]
// --web serves another copy of web/ (say, with another build's pkg-analysis) to compare builds
// in one session; TRUSTAWARE_BIN chooses the native binary. Budgets (docs/benchmarks.md, "Power
// analysis"): 1,000 replications of 24 participants in at most 6 s natively, 20 s in Chromium.
import { spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { BIN, WEB, launchBrowser, startStaticServer } from '../tests/e2e/harness.mjs';

const arg = (name, fallback) => { const i = process.argv.indexOf(name); return i < 0 ? fallback : process.argv[i + 1]; };
const runs = Number(arg('--runs', 2));
const settings = { participants: arg('--participants', '24'), replications: arg('--replications', '1000'), seed: '0' };
const web = arg('--web', WEB);
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

/** One native run: wall and user CPU seconds, max RSS bytes, and the CSV. */
function native() {
  const r = spawnSync('/usr/bin/time', ['-f', '%e %U %M', BIN, 'power', '--study', join(web, 'studies', 'default.json'),
    '--participants', settings.participants, '--replications', settings.replications, '--seed', settings.seed,
    '--quiet', '--format', 'csv'], { encoding: 'utf8', maxBuffer: 1 << 28 });
  if (r.status !== 0) throw new Error(`trustaware power failed: ${r.stderr}`);
  const [wall, cpu, kb] = r.stderr.trim().split('\n').at(-1).split(' ').map(Number);
  return { wall, cpu, rss: kb * 1024, csv: r.stdout };
}

/** One run in the page: seconds from Run to done, the workers it used, and its CSV. */
async function browserRun(browser, url) {
  const page = await (await browser.newContext({ acceptDownloads: true })).newPage();
  await page.goto(`${url}/sim.html?view=plan&${new URLSearchParams(settings)}`);
  await page.waitForSelector('#plan-run:not([disabled])', { state: 'visible' });
  const t0 = Date.now();
  await page.click('#plan-run');
  await page.waitForFunction(() => ['done', 'error', 'cancelled'].includes(document.getElementById('plan-status').dataset.state),
    null, { timeout: 600000, polling: 50 });
  const s = (Date.now() - t0) / 1000;
  const status = await page.locator('#plan-status').textContent();
  if (await page.locator('#plan-status').getAttribute('data-state') !== 'done') throw new Error(`the page did not finish: ${status}`);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#plan-csv')]);
  const csv = readFileSync(await download.path(), 'utf8');
  const workers = await page.evaluate(() => navigator.hardwareConcurrency);
  await page.context().close();
  return { s, csv, workers };
}

const server = await startStaticServer(web);
const browser = await launchBrowser();
const results = []; // { n: native run, w: page run }, alternating so a change of load touches both
try {
  while (results.length < runs) {
    const n = native();
    const w = await browserRun(browser, server.url);
    if (w.csv !== n.csv) throw new Error('the page\'s CSV is not the CLI\'s');
    results.push({ n, w });
    console.log(`run ${results.length}: native ${n.wall.toFixed(2)} s wall, ${n.cpu.toFixed(2)} s CPU, max RSS ${(n.rss / 1e6).toFixed(1)} MB; Chromium ${w.s.toFixed(2)} s (${w.workers} workers); same CSV`);
  }
} finally {
  await browser.close();
  await server.close();
}
const [ns, ws] = [median(results.map((r) => r.n.wall)), median(results.map((r) => r.w.s))];
console.log(JSON.stringify({
  ...settings, runs, web, bin: BIN,
  native_wall_s: ns, native_cpu_s: median(results.map((r) => r.n.cpu)), native_max_rss_bytes: Math.max(...results.map((r) => r.n.rss)),
  chromium_s: ws, chromium_to_native: Number((ws / ns).toFixed(2)),
  machine: `${cpus().length} cores, ${cpus()[0]?.model ?? 'unknown CPU'}, load ${loadavg().map((x) => x.toFixed(1)).join(' ')}`,
}, null, 2));
