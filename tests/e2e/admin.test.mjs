// The researcher's console (web/admin.html at /admin on `trustaware serve`) in Chromium against
// the real collector: without a valid token it shows nothing and says why; with it, while
// participants take part (real ones through the API, simulated ones through the study page), its
// counts, Latin-square rows and problems follow them live; the record stream, a download, the
// results report (the analysis module) and an exclusion that changes the report and the next
// assignment. axe-clean; screenshots in tests/e2e/artifacts/.
//
// Needs target/release/trustaware and web/pkg-analysis (`bash scripts/build`), or TRUSTAWARE_BIN.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, AXE_PATH, WEB, launchBrowser, tempDir } from './harness.mjs';
import { freePort, shortStudy, shot, startCollectorAt, until, watchErrors } from './study-helpers.mjs';

const STUDY = 'value-alignment-trust';
const SHORT = JSON.stringify({ ...shortStudy(JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'))), allow_simulation: true });
let browser;
let collector;

before(async () => {
  browser = await launchBrowser();
  // The default study with a completion rule of the three mission summaries only, so a real
  // participant sent through the API can complete; its page config is the default one without
  // the missions, so the collector does not replay them (docs/collector.md, "The replay": it
  // warns of such a study) and made-up summaries pass, which is what this console test needs.
  const dir = tempDir();
  const page = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
  for (const k of ['mission', 'practice', 'agent']) delete page[k];
  writeFileSync(join(dir, 'page.json'), JSON.stringify(page));
  writeFileSync(join(dir, 'study.json'), JSON.stringify({
    study_id: STUDY, completion_code: 'SHORT-CODE', pilot_completion_code: 'PILOT', allow_simulation: true,
    page_config: join(dir, 'page.json'), completion_rule: { mission_summaries: 3 },
  }));
  collector = await startCollectorAt(await freePort(), { db: join(dir, 'console.sqlite'), study: ['--study', join(dir, 'study.json')] });
});
after(async () => { await browser?.close(); await collector?.stop(); });

/** POSTs `body` to the collector's `path` (with `token` as a Bearer header if given). */
async function post(path, body, token) {
  const headers = { 'content-type': 'application/json', ...(token ? { authorization: `Bearer ${token}` } : {}) };
  const res = await fetch(`${collector.url}${path}`, { method: 'POST', headers, body: JSON.stringify(body) });
  return { status: res.status, body: await res.json() };
}

/** A real (not simulated) participant's new session, through the API. */
async function participant(id) {
  const r = await post('/api/v1/sessions', { study_id: STUDY, participant: { platform: 'prolific', id } });
  assert.equal(r.status, 201, JSON.stringify(r.body));
  return r.body;
}

/** Appends records to a session. */
async function records(s, list) {
  const r = await post(`/api/v1/sessions/${s.session_id}/records`, { records: list.map(([kind, data], seq) => ({ seq, kind, data })) }, s.session_token);
  assert.equal(r.status, 200, JSON.stringify(r.body));
}

/** The console in a fresh context (its own memory: no token). */
async function openConsole() {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, acceptDownloads: true });
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${collector.url}/admin`);
  assert.equal(new URL(page.url()).pathname, '/admin.html', '/admin leads to the console');
  return { context, page, errors };
}

/** Enters `token` in the console's form. */
async function login(page, token) {
  await page.fill('#token', token);
  await page.click('#login button[type=submit]');
}

/**
 * axe-core's serious and critical violations, axe loaded from the page's own origin (a routed
 * URL), so the collector's CSP stays on and would report anything the console itself broke.
 */
async function a11y(page) {
  await page.route('**/__axe.js', (route) => route.fulfill({ path: AXE_PATH, contentType: 'text/javascript' }));
  await page.addScriptTag({ url: '/__axe.js' });
  const result = await page.evaluate(async () => window.axe.run(document, { resultTypes: ['violations'] }));
  return result.violations.filter((v) => v.impact === 'serious' || v.impact === 'critical').map((v) => `${v.id}: ${v.nodes.map((n) => n.target).join(' ')}`);
}

/** A cell of the counts table, by its row heading. */
const count = (page, name) => page.locator('#counts tr', { hasText: name }).locator('td').innerText();

test('without a valid token the console shows nothing and says why', async () => {
  await participant('someone');
  const { context, page, errors } = await openConsole();
  assert.equal(await page.locator('#console').isHidden(), true);
  await login(page, 'not-the-admin-token-at-all');
  await until(() => page.locator('#status.error').count(), { what: 'the refusal' });
  assert.equal(await page.locator('#status').innerText(), 'The collector refused the token (HTTP 403): wrong admin token. Nothing is shown without a valid token.');
  assert.equal(await page.locator('#console').isHidden(), true);
  assert.equal(await page.locator('#sessions tbody tr').count(), 0);
  assert.equal(await page.evaluate(() => JSON.stringify({ ...localStorage }) + JSON.stringify({ ...sessionStorage })), '{}{}', 'nothing stored');
  assert.equal(new URL(page.url()).search, '', 'nothing in the URL');
  assert.deepEqual(await a11y(page), []);
  await shot(page, 'admin-refused');
  assert.deepEqual(errors.filter((e) => !e.includes('403')), []);
  await context.close();
});

test('the console follows participants live; an exclusion changes the analysis and the next assignment', async () => {
  const { context, page, errors } = await openConsole();
  await login(page, collector.token);
  await page.waitForSelector('#console:not([hidden])');
  assert.equal(await page.locator('#login').isHidden(), true, 'the token form goes once the token is taken');
  const startedBefore = Number(await count(page, 'Started'));

  // Six real participants: two per row. The first completes; the second's page met a conflict.
  const real = [];
  for (let i = 0; i < 6; i++) real.push(await participant(`real-${i}`));
  assert.deepEqual(real.map((s) => s.order_row), [0, 1, 2, 0, 1, 2].map((r) => (r + startedBefore) % 3));
  const summaries = ['non-learner', 'non-adaptive', 'adaptive'].map((strategy, mission) => ['mission_summary', {
    mission, strategy, reported_health_weight: 0.5, agreements: 1, sites: 3, health_left_pct: 90, time_spent_pct: 10, performance: 90, elapsed_s: 60 * (mission + 1),
  }]);
  await records(real[1], [['event', { name: 'seq_conflict', refused_first_seq: 4 }]]);
  await until(async () => Number(await count(page, 'Started')) === startedBefore + 6, { what: 'six more started, without a reload' });
  await until(() => page.locator('#problem-counts tr', { hasText: 'seq_conflict' }).locator('td').innerText().then((t) => t === '1'), { what: 'the conflict counted' });
  assert.match(await page.locator('#events tbody').innerText(), /seq_conflict\treal-1/);
  assert.match(await page.locator('#updated').innerText(), /^Updated \d+ s ago/);

  // Two simulated participants play the (short) study in the page meanwhile.
  const players = [];
  for (let i = 0; i < 2; i++) {
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    await ctx.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: SHORT }));
    const p = await ctx.newPage();
    await p.goto(`${collector.url}/?simulate=1&speed=200&sim_seed=${i + 1}&PROLIFIC_PID=sim-${i}&STUDY_ID=st&SESSION_ID=se`);
    players.push(ctx);
  }
  await until(async () => (await count(page, 'Simulated (apart)')) === '2', { ms: 30000, what: 'the simulated participants counted apart' });
  await until(async () => (await page.locator('#sessions tbody tr', { hasText: 'sim-' }).filter({ hasText: 'completed' }).count()) === 2, { ms: 120000, every: 500, what: 'both simulated participants completed, seen live' });
  // The short config is not the study file's page config: each simulated session is flagged.
  assert.equal(await page.locator('#problem-counts tr', { hasText: 'config_hash_mismatch' }).locator('td').innerText(), '2');
  for (const ctx of players) await ctx.close();

  await records(real[0], summaries);
  const done = await post(`/api/v1/sessions/${real[0].session_id}/complete`, {}, real[0].session_token);
  assert.equal(done.status, 200, JSON.stringify(done.body));
  await until(async () => (await count(page, 'Completed')) === '1', { what: 'the completion' });
  assert.match(await page.locator('#durations').innerText(), /Median mission duration: 120\.0 s; median time per site: 40\.0 s/);

  // The record stream of the session a problem names, from the problems table.
  await page.locator('#events tbody a').first().click();
  await until(() => page.locator('#records').innerText().then((t) => t.includes('"seq_conflict"')), { what: 'the record stream' });

  // The results so far, simulated sessions included (a pilot), in the page.
  await page.check('#include-simulated');
  await page.click('#analyze');
  const frame = page.frameLocator('#report');
  await until(() => frame.locator('section[aria-labelledby="h-sample"] table').first().innerText().then((t) => /Analyzed \(one participant per session\)\s+3/.test(t)).catch(() => false), { ms: 30000, what: 'the report' });

  // Exclude a simulated session and both sessions of real-0's row, with reasons, in the page.
  const exclude = async (who, reason) => {
    await page.getByRole('button', { name: `Exclude ${who}`, exact: true }).click();
    await page.fill('#exclude-reason', reason);
    await shot(page, 'admin-exclude-dialog');
    await page.click('#exclude-confirm');
    await page.locator(`#sessions tbody tr.excluded`, { hasText: who }).waitFor();
  };
  await exclude('sim-0', 'a pilot run');
  await until(() => frame.locator('section[aria-labelledby="h-sample"] table').first().innerText().then((t) => /Skipped: excluded by the researcher\s+1/.test(t) && /Analyzed \(one participant per session\)\s+2/.test(t)).catch(() => false), { ms: 30000, what: 'the report without the excluded session' });
  assert.match(await frame.locator('body').innerText(), /a pilot run/);
  await exclude('real-0', 'answered at random');
  await exclude('real-3', 'duplicate account');
  const row = real[0].order_row;
  await until(async () => (await page.locator('#rows tbody tr').nth(row).locator('td').nth(4).innerText()) === '0', { what: 'the row freed' });
  assert.ok(await page.locator('#rows tbody tr.uneven').count() > 0, 'the emptied row is highlighted');
  await page.screenshot({ path: join(ARTIFACTS, 'admin-console-full.png'), fullPage: true });
  await page.screenshot({ path: join(ARTIFACTS, 'admin-console-top.png'), fullPage: true, clip: { x: 0, y: 0, width: 1280, height: 1150 } });
  assert.deepEqual(await a11y(page), []);
  const next = await participant('real-next');
  assert.equal(next.order_row, row, 'the next participant gets the row the exclusions freed');

  // The completion codes to approve, as a CSV of participant ids.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('button[data-file="approvals.csv"]')]);
  const csv = readFileSync(await download.path(), 'utf8').trim().split('\n');
  assert.equal(csv[0], 'participant_id,platform,study_id,session_id,completion_code,completed_at_ms,excluded,exclusion_reason');
  assert.match(csv[1], new RegExp(`^real-0,prolific,${STUDY},${real[0].session_id},SHORT-CODE,\\d+,true,answered at random$`));
  assert.equal(csv.length, 2, 'simulated sessions are not paid');

  // The wide table of the chosen study, and the codebook that describes its columns.
  const [wide] = await Promise.all([page.waitForEvent('download'), page.click('button[data-file="wide.csv"]')]);
  const wideRows = readFileSync(await wide.path(), 'utf8').trim().split('\n');
  const wideHeader = wideRows[0].split(',');
  for (const c of ['participant_id', 'session_excluded', 'average_trust_adaptive', 'performance_non_learner']) assert.ok(wideHeader.includes(c), c);
  assert.ok(wideRows.slice(1).some((r) => r.includes('real-0')), 'the study filter keeps its participants');
  const [book] = await Promise.all([page.waitForEvent('download'), page.click('button[data-file="codebook.md"]')]);
  assert.match(readFileSync(await book.path(), 'utf8'), /\| `average_trust_adaptive` \|/);

  // Lifted again from the page.
  await page.getByRole('button', { name: 'Lift exclusion of real-3', exact: true }).click();
  await page.locator('#sessions tbody tr:not(.excluded)', { hasText: 'real-3' }).waitFor();
  assert.deepEqual(errors, []);
  await context.close();
});

test('a withdrawal from the console deletes the participant\'s data, after the id is typed, and the audit keeps no id', async () => {
  const gone = await participant('gone-0');
  await records(gone, [['event', { name: 'interface', choice_keys: ['y', 'n'] }], ['event', { name: 'practice_done', sites: 3, time_spent_s: 40 }]]);
  const stays = await participant('stays-0');
  const { context, page, errors } = await openConsole();
  await login(page, collector.token);
  await page.locator('#sessions tbody tr', { hasText: 'gone-0' }).waitFor();
  assert.equal(await page.locator('#audit-none').isVisible(), true, 'no withdrawal yet');

  await page.getByRole('button', { name: 'Withdraw gone-0: delete their data', exact: true }).click();
  assert.match(await page.locator('#withdraw-who').innerText(), /Participant gone-0 \(prolific\) withdraws from study value-alignment-trust/);
  assert.deepEqual(await a11y(page), []);
  // A wrong id deletes nothing: the dialog stays, says what to type.
  await page.fill('#withdraw-confirm-id', 'gone-1');
  await page.click('#withdraw-confirm');
  assert.equal(await page.locator('#withdraw-dialog').isVisible(), true);
  assert.equal(await page.locator('#withdraw-confirm-id').evaluate((i) => i.validationMessage), 'Type gone-0 exactly to delete this participant\'s data.');
  await shot(page, 'admin-withdraw-dialog');
  await page.fill('#withdraw-confirm-id', 'gone-0');
  await page.click('#withdraw-confirm');
  await until(() => page.locator('#withdraw-result').innerText().then((t) => t !== ''), { what: 'the withdrawal done' });
  assert.equal(await page.locator('#withdraw-result').innerText(), 'Participant gone-0\'s data are deleted: 1 session(s) and 2 record(s) of study value-alignment-trust.');
  await until(async () => (await page.locator('#sessions tbody tr', { hasText: 'gone-0' }).count()) === 0, { what: 'the row gone' });
  assert.equal(await page.locator('#sessions tbody tr', { hasText: 'stays-0' }).count(), 1, 'another participant stays');
  const audit = await page.locator('#audit tbody tr').last().innerText();
  assert.match(audit, /withdrawal\tvalue-alignment-trust\t1\t2$/);
  assert.equal(audit.includes('gone-0') || audit.includes(gone.session_id), false, 'the audit names nobody');

  // The collector agrees: the session is gone from the export, the other one is there.
  const exported = await (await fetch(`${collector.url}/api/v1/export?format=json&study=${STUDY}`, { headers: { authorization: `Bearer ${collector.token}` } })).text();
  assert.equal(exported.includes(gone.session_id), false);
  assert.equal(exported.includes(stays.session_id), true);
  await shot(page, 'admin-withdrawn');
  assert.deepEqual(errors, []);
  await context.close();
});
