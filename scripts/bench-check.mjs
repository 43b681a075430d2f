#!/usr/bin/env node
// Benchmark: the design check of the default study (`trustaware check --study
// web/studies/default.json`, its defaults: one pilot of 240 people, 150 simulated studies of
// each N from 6 to 96), natively and in headless Chromium (the plan view's design check panel,
// web/sim.html?view=plan&check=1, from a static server, timed from the page's start of the check
// to its report: worker start-up, the module's instantiation and the pilot on the page included).
// Alternating in the same run, round by round: the calibration sweep of docs/benchmarks.md (the
// paper's 8,820-mission weight sweep, so a reader on another day can scale the figures), the
// previous commit's check (`--prev BIN`: the binary of the commit before, built apart), this
// build's, and the page's; this machine's speed varies 4x from day to day, so the ratios within a
// round are the figures to read. Each round checks that the page's report is the CLI's, line for
// line.
//
//   bash scripts/build && node scripts/bench-check.mjs --prev /tmp/prev/target/release/trustaware [--rounds 3]
// Budgets (docs/benchmarks.md, "The design check"): under 10 s natively, under 30 s in Chromium.
import { spawnSync } from 'node:child_process';
import { cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { BIN, WEB, launchBrowser, startStaticServer } from '../tests/e2e/harness.mjs';

const arg = (name, fallback) => { const i = process.argv.indexOf(name); return i < 0 ? fallback : process.argv[i + 1]; };
const rounds = Number(arg('--rounds', 3));
const prev = arg('--prev', null);
const STUDY = join(WEB, 'studies', 'default.json');

/** `bin args` under /usr/bin/time: wall and user CPU seconds, and stdout. */
function timed(bin, args) {
  const r = spawnSync('/usr/bin/time', ['-f', '%e %U', bin, ...args], { encoding: 'utf8', maxBuffer: 1 << 28, cwd: WEB });
  if (r.status !== 0) throw new Error(`${bin} ${args.join(' ')} failed: ${r.stderr}`);
  const [wall, cpu] = r.stderr.trim().split('\n').at(-1).split(' ').map(Number);
  return { wall, cpu, out: r.stdout };
}
const sweep = () => timed(BIN, ['simulate', '--quiet', '--strategy', 'non-adaptive', '--robot-health-weight', '0:0.05:1',
  '--human-health-weight', '0:0.05:1', '--threat-level', '0.3,0.7', '--sims', '10']);
const check = (bin) => timed(bin, ['check', '--study', 'studies/default.json']);

/** The check in the page: seconds from its start to its report, and the report's text. */
async function browserRun(browser, url) {
  const page = await (await browser.newContext()).newPage();
  await page.goto(`${url}/sim.html?view=plan&check=1`);
  await page.waitForFunction(() => ['done', 'error', 'cancelled'].includes(document.getElementById('check-status').dataset.state),
    null, { timeout: 600000, polling: 50 });
  const state = await page.locator('#check-status').getAttribute('data-state');
  if (state !== 'done') throw new Error(`the page did not finish: ${await page.locator('#check-status').textContent()}`);
  const s = Number(await page.locator('#check-status').getAttribute('data-elapsed-ms')) / 1000;
  const text = await page.locator('#check-report').textContent();
  const workers = await page.evaluate(() => navigator.hardwareConcurrency);
  await page.context().close();
  return { s, text, workers };
}

const server = await startStaticServer(WEB);
const browser = await launchBrowser();
const rows = [];
try {
  for (let r = 1; r <= rounds; r++) {
    const cal = sweep();
    const old = prev ? check(prev) : null;
    const now = check(BIN);
    const page = await browserRun(browser, server.url);
    if (page.text !== now.out.replace(/\n$/, '')) throw new Error('the page\'s report is not the CLI\'s');
    rows.push({ cal, old, now, page });
    console.log(`round ${r}: sweep ${cal.wall.toFixed(2)} s wall ${cal.cpu.toFixed(2)} s CPU; `
      + (old ? `previous check ${old.wall.toFixed(2)} s wall ${old.cpu.toFixed(2)} s CPU; ` : '')
      + `this check ${now.wall.toFixed(2)} s wall ${now.cpu.toFixed(2)} s CPU`
      + (old ? ` (x${(now.wall / old.wall).toFixed(2)} wall, x${(now.cpu / old.cpu).toFixed(2)} CPU)` : '')
      + `; Chromium ${page.s.toFixed(2)} s on ${page.workers} workers (x${(page.s / now.wall).toFixed(2)} of native), same report`);
  }
} finally {
  await browser.close();
  await server.close();
}
const list = (f) => rows.map(f).map((x) => x.toFixed(2)).join(', ');
console.log('\n| measure | per round | budget |\n|---|---|---|');
console.log(`| calibration sweep, wall / CPU | ${list((r) => r.cal.wall)} s / ${list((r) => r.cal.cpu)} s | — |`);
if (prev) console.log(`| previous commit's check, wall / CPU | ${list((r) => r.old.wall)} s / ${list((r) => r.old.cpu)} s | — |`);
console.log(`| this check, wall / CPU | ${list((r) => r.now.wall)} s / ${list((r) => r.now.cpu)} s | 10 s wall |`);
if (prev) console.log(`| ratio to the previous commit, wall / CPU | x${list((r) => r.now.wall / r.old.wall)} / x${list((r) => r.now.cpu / r.old.cpu)} | — |`);
console.log(`| this check in Chromium (${rows[0].page.workers} workers) | ${list((r) => r.page.s)} s | 30 s |`);
console.log(`| Chromium / native wall | x${list((r) => r.page.s / r.now.wall)} | — |`);
console.log(`\nmachine: ${cpus().length} cores, ${cpus()[0]?.model ?? 'unknown CPU'}, load ${loadavg().map((x) => x.toFixed(1)).join(' ')}; ${new Date().toISOString()}`);
