// The study page's guards, in real Chromium against `trustaware serve`: URL switches a real
// participant's link must not carry into the study (?speed=, ?study=), config mistakes the
// researcher sees in the error list (unknown fields, the agent's own checks, endpoint URLs and
// postMessage origins), browser storage refused (the study runs from memory and says so), and
// the module or the wasm failing to load (a clear message, not "Loading the study…" forever).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { launchBrowser, tempDir, WEB } from './harness.mjs';
import { freePort, startCollectorAt, exportJson, until, waitScreen, shot, watchErrors, shortStudy, serverStudy } from './study-helpers.mjs';

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
let browser; let collector;
before(async () => {
  browser = await launchBrowser();
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'db.sqlite'), study: serverStudy({ config: shortStudy(DEFAULT) }) });
});
after(async () => { await browser?.close(); await collector?.stop(); });

async function pageWithConfig(config) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  if (config) await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  const page = await context.newPage();
  return { context, page, errors: watchErrors(page) };
}

const screen = (page) => page.evaluate(() => document.querySelector('#app').dataset.screen);
const sessionFor = (exported, pid) => exported.sessions.find((s) => s.participant.id === pid);
const problemRows = (page) => page.$$eval('.problems tbody tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));

test('?speed= without simulate=1 is ignored for a real participant, and recorded as ignored', async () => {
  const { page, context } = await pageWithConfig(shortStudy(DEFAULT));
  const pid = `speed-${Date.now()}`;
  await page.goto(`${collector.url}/?PROLIFIC_PID=${pid}&speed=500`);
  await waitScreen(page, 'consent');
  assert.equal(await page.evaluate(() => window.trustaware.timers.speed), 1, 'the clocks run at real time');
  await page.click('#consent-agree');
  await waitScreen(page, 'questionnaire');
  const records = await until(async () => {
    const s = sessionFor(await exportJson(collector), pid);
    return s?.records.some((r) => r.data.name === 'speed_ignored') && s.records;
  }, { what: 'the speed_ignored event' });
  assert.equal(records.find((r) => r.data.name === 'speed_ignored').data.requested, '500');
  assert.equal(records.find((r) => r.kind === 'session_meta').data.speed, 1);
  // A piloting config may allow it.
  const c = shortStudy(DEFAULT); c.allow_speed = true;
  const pilot = await pageWithConfig(c);
  await pilot.page.goto(`${collector.url}/?PROLIFIC_PID=${pid}-pilot&speed=500`);
  await waitScreen(pilot.page, 'consent');
  assert.equal(await pilot.page.evaluate(() => window.trustaware.timers.speed), 500);
  await context.close(); await pilot.context.close();
});

test('?simulate=1 on a deployed study is ignored and recorded; the collector would not give a pilot the live code anyway', async () => {
  const deployed = shortStudy(DEFAULT); delete deployed.allow_simulation;
  deployed.consent.paragraphs[0] = 'The consent text the ethics board approved.'; // ready to go live
  const { page, context } = await pageWithConfig(deployed);
  const pid = `simoff-${Date.now()}`;
  await page.goto(`${collector.url}/?PROLIFIC_PID=${pid}&simulate=1&speed=500`);
  await waitScreen(page, 'consent');
  assert.equal(await page.evaluate(() => window.trustaware.sim), null, 'no simulated participant runs');
  assert.equal(await page.evaluate(() => window.trustaware.timers.speed), 1, 'nor does its speed');
  await page.waitForTimeout(500);
  assert.equal(await screen(page), 'consent', 'the study waits for a person');
  await page.click('#consent-agree');
  await waitScreen(page, 'questionnaire');
  const records = await until(async () => {
    const s = sessionFor(await exportJson(collector), pid);
    return s?.records.some((r) => r.data.name === 'simulate_ignored') && s.records;
  }, { what: 'the simulate_ignored event' });
  assert.equal(records.find((r) => r.kind === 'session_meta').data.simulated, false);
  const s = sessionFor(await exportJson(collector), pid);
  assert.equal(s.pilot, false);
  assert.equal(s.participant.simulated, undefined);
  await context.close();
});

test('?study= other than a relative path under studies/ shows the link\'s problem naming study', async () => {
  const { page, context } = await pageWithConfig(null);
  for (const bad of ['https://evil.example/study.json', '//evil.example/study.json', 'studies/../index.html', 'studies/%2e%2e/x.json']) {
    await page.goto(`${collector.url}/?study=${encodeURIComponent(bad)}`);
    await waitScreen(page, 'link-problems');
    const rows = await problemRows(page);
    assert.deepEqual(rows.map((r) => r[0]), ['study'], `${bad}: ${JSON.stringify(rows)}`);
    assert.equal(await page.$('#consent-agree'), null);
  }
  await shot(page, 'link-problems-study');
  // A path under studies/ is loaded (here one that does not exist: the file error, not `study`).
  await page.goto(`${collector.url}/?study=studies/missing.json`);
  await waitScreen(page, 'config-errors');
  assert.deepEqual((await problemRows(page)).map((r) => r[0]), ['(file)']);
  await page.goto(`${collector.url}/?study=studies/default.json`);
  await waitScreen(page, 'consent');
  await context.close();
});

test('config mistakes in the error list: unknown fields, the agent\'s own checks, endpoint URL schemes, a "*" origin', async () => {
  const cases = [
    [(c) => { c.mission.time_limit = 60; }, 'mission.time_limit', /unknown field/],
    [(c) => { c.agent.grid_step = 0.07; }, 'agent.grid_step', /divide 1/],
    [(c) => { c.mission.drone_concentration = 1; }, 'mission.drone_concentration', /\[2\.5, 1000\], got 1/],
    [(c) => { c.agent.threat_belief = 'bayes'; }, 'agent.threat_belief', /unknown variant `bayes`/],
    [(c) => { c.agent.fit_options = { max_iterations: 5, gradient_tolerance: 1e-6, step: 1 }; }, 'agent.fit_options.step', /unknown field/],
    [(c) => { c.endpoint.url = 'javascript:alert(1)'; }, 'endpoint.url', /http\(s\)/],
    [(c) => { c.endpoint = { type: 'postmessage', target_origin: '*' }; }, 'endpoint.target_origin', /not "\*"/],
    [(c) => { c.completion.parent_origin = '*'; }, 'completion.parent_origin', /not "\*"/],
  ];
  for (const [patch, field, reason] of cases) {
    const c = shortStudy(DEFAULT);
    patch(c);
    const { page, context } = await pageWithConfig(c);
    await page.goto(`${collector.url}/`);
    await waitScreen(page, 'config-errors');
    const rows = await problemRows(page);
    assert.deepEqual(rows.map((r) => r[0]), [field], JSON.stringify(rows));
    assert.match(rows[0][1], reason);
    if (field === 'agent.grid_step') await shot(page, 'config-errors-agent');
    await context.close();
  }
});

test('localStorage unavailable: the study runs from memory, the participant is told not to reload, the data say so', async () => {
  const c = shortStudy(DEFAULT);
  const { page, context, errors } = await pageWithConfig(c);
  // As in a third-party iframe with storage blocked: touching localStorage throws.
  await context.addInitScript(() => {
    Object.defineProperty(window, 'localStorage', { configurable: true, get() { throw new DOMException('The operation is insecure.', 'SecurityError'); } });
  });
  const pid = `nostorage-${Date.now()}`;
  await page.goto(`${collector.url}/?simulate=1&speed=200&sim_seed=41&PROLIFIC_PID=${pid}`);
  await page.waitForSelector('#notice:not([hidden])');
  const notice = await page.textContent('#notice');
  assert.match(notice, /do not reload/i);
  assert.doesNotMatch(notice, /kept/i, 'no promise that answers are kept');
  await shot(page, 'storage-unavailable');
  await until(async () => (await screen(page)) === 'completion', { ms: 60000, what: 'completion without storage' });
  const s = sessionFor(await exportJson(collector), pid);
  assert.equal(s.completed, true);
  const ev = s.records.find((r) => r.data.name === 'storage_unavailable');
  assert.ok(ev, 'the storage_unavailable event is recorded');
  assert.match(ev.data.reason, /SecurityError/);
  assert.equal(s.records.filter((r) => r.kind === 'trial').length, 9, 'every trial stored');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the wasm module or the page\'s modules failing to load: a clear message, not "Loading" forever', async () => {
  // The wasm blocked (a proxy, an extension, no WebAssembly): the module's error is caught.
  const a = await pageWithConfig(null);
  await a.page.route('**/pkg/trustaware_bg.wasm', (route) => route.abort('blockedbyclient'));
  await a.page.goto(`${collector.url}/?PROLIFIC_PID=nowasm`);
  await waitScreen(a.page, 'load-failed', 20000);
  assert.match(await a.page.textContent('main'), /could not start in this browser/);
  await shot(a.page, 'load-failed-wasm');
  await a.context.close();
  // The module graph never runs (an old browser, a blocked script): the classic boot check.
  const b = await pageWithConfig(null);
  await b.page.route('**/app/main.js', (route) => route.abort('blockedbyclient'));
  await b.page.goto(`${collector.url}/?PROLIFIC_PID=nomodule`);
  await waitScreen(b.page, 'load-failed', 20000);
  assert.match(await b.page.textContent('main'), /could not start in this browser/);
  assert.match(await b.page.textContent('main'), /up-to-date Chrome, Edge, Firefox or Safari/);
  await shot(b.page, 'load-failed-module');
  await b.context.close();
});
