// The study site's data paths beyond the happy one, in real Chromium with a short study config:
// the completion code held back until the collector acknowledges everything; the download
// fallback when the collector stays unreachable at the end; sendBeacon on pagehide delivering
// what the queue could not, and the later re-send answered idempotently; the DataPipe/OSF
// adapter against a faithful fake of DataPipe's API on loopback; the JATOS adapter against a
// stub jatos.js served where JATOS serves it (and a reload mid-study); the local download
// endpoint. Screenshots go to tests/e2e/artifacts/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { isDeepStrictEqual } from 'node:util';
import { launchBrowser, tempDir, seriousA11yViolations, startStaticServer, WEB } from './harness.mjs';
import {
  freePort, startCollectorAt, exportJson, until, waitScreen, shot, watchErrors,
  shortStudy, trackScreens, recordSummary, serverStudy } from './study-helpers.mjs';

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
const LATIN_SQUARE_ROW_1 = ['non-adaptive', 'adaptive', 'non-learner'];
let browser; let collector; let site;
before(async () => {
  browser = await launchBrowser();
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'db.sqlite'), study: serverStudy({ config: shortStudy(DEFAULT) }) });
  site = await startStaticServer(WEB); // a plain static host (GitHub Pages, a university server)
});
after(async () => { await browser?.close(); await collector?.stop(); await site?.close(); });

async function contextWithConfig(config, { stopSimAt = [] } = {}) {
  // bypassCSP lets axe-core be injected into the page the collector serves with a strict CSP.
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, bypassCSP: true, acceptDownloads: true });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  await trackScreens(context, { stopSimAt });
  return context;
}

const screen = (page) => page.evaluate(() => document.querySelector('#app').dataset.screen);
const screensSeen = (page) => page.evaluate(() => window.__screens);
const sessionFor = (exported, pid) => exported.sessions.find((s) => s.participant.id === pid);

/** True for a records batch that holds the last mission's summary (the end of the study's data). */
const holdsLastSummary = (body) => {
  try { return JSON.parse(body).records.some((r) => r.kind === 'mission_summary' && r.data.mission === 2); } catch { return false; }
};

/** A whole short study's records: every kind there, in one 0..n stream. */
function assertWholeShortStudy(records, what) {
  const { kinds, contiguous } = recordSummary(records);
  assert.ok(contiguous, `${what}: seqs 0..n, each once`);
  assert.equal(kinds.session_meta, 1, `${what}: session_meta`);
  assert.equal(kinds.trial, 9, `${what}: 3 missions x 3 trials`);
  assert.equal(kinds.questionnaire, 13, `${what}: demographics, 3 pre-study, 3 x 3 post-mission`);
  assert.equal(kinds.mission_summary, 3, `${what}: 3 mission summaries`);
  for (const r of records.filter((x) => x.kind === 'trial')) {
    for (const f of ['mission', 'site', 'reading', 'threat', 'recommendation', 'action', 'followed', 'trust_rating', 'agent']) {
      assert.ok(f in r.data, `${what}: trial ${r.seq} has ${f}`);
    }
  }
}

test('the completion code waits until the collector has acknowledged every record', async () => {
  const context = await contextWithConfig(shortStudy(DEFAULT));
  let holding = false; let release; const released = new Promise((r) => { release = r; });
  const hold = async (route) => {
    if (!holding && holdsLastSummary(route.request().postData() ?? '')) holding = true;
    if (holding) await released;
    await route.continue();
  };
  await context.route('**/api/v1/sessions/*/records', hold);
  await context.route('**/api/v1/sessions/*/complete', hold);
  const page = await context.newPage();
  const errors = watchErrors(page);
  const pid = `ack-${Date.now()}`;
  await page.goto(`${collector.url}/?simulate=1&speed=100&sim_seed=21&PROLIFIC_PID=${pid}`);
  await waitScreen(page, 'finishing');
  // The page has sent the batch with the last mission's summary (held here, unanswered): all
  // it could do before the acknowledgement is done.
  await until(() => holding, { what: 'the last records sent and held' });
  assert.equal(await screen(page), 'finishing', 'still waiting for the acknowledgement');
  assert.equal(await page.$('#completion-code'), null, 'no code before the acknowledgement');
  assert.ok(await page.evaluate(() => window.trustaware.queue.pending) > 0, 'records wait for their acknowledgement');
  await shot(page, 'finishing-waiting');
  release();
  await waitScreen(page, 'completion');
  assert.equal(await page.textContent('#completion-code'), 'SHORT-CODE');
  const seen = await screensSeen(page);
  assert.deepEqual(seen.slice(-3).map((s) => s.screen), ['debrief', 'finishing', 'completion']);
  assert.ok(seen.slice(0, -1).every((s) => !s.code), 'the code appears on the completion screen only');
  const s = sessionFor(await exportJson(collector), pid);
  assert.equal(s.completed, true);
  assertWholeShortStudy(s.records, 'export');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the collector unreachable at the end: after saving.fallback_after_s a download holds every record, and no code the collector did not give', async () => {
  const c = shortStudy(DEFAULT);
  c.saving = { fallback_after_s: 30 };
  const context = await contextWithConfig(c, { stopSimAt: ['download'] });
  let phase = 'up'; // 'up' -> 'down' (from the batch with the last mission's summary) -> 'back'
  const outage = async (route) => {
    if (phase === 'up' && holdsLastSummary(route.request().postData() ?? '')) phase = 'down';
    if (phase === 'down') await route.abort('connectionrefused'); else await route.continue();
  };
  await context.route('**/api/v1/sessions/*/records', outage);
  await context.route('**/api/v1/sessions/*/complete', outage);
  const page = await context.newPage();
  const pid = `fallback-${Date.now()}`;
  await page.goto(`${collector.url}/?simulate=1&speed=50&sim_seed=22&PROLIFIC_PID=${pid}`);
  await waitScreen(page, 'finishing');
  await until(async () => /Still trying to save/.test(await page.textContent('#fin-status')), { what: 'the still-trying status' });
  await shot(page, 'finishing-retrying');
  await waitScreen(page, 'download', 20000);
  const seen = await screensSeen(page);
  assert.deepEqual(seen.slice(-3).map((x) => x.screen), ['debrief', 'finishing', 'download']);
  assert.ok(seen.every((x) => !x.code), 'no completion code before the download');
  assert.match(await page.textContent('main'), /study-team@example\.org/, 'says whom to send the file to');
  assert.match(await page.textContent('main'), /research team will confirm/, 'and promises no code');
  await shot(page, 'download-fallback');
  const v = await seriousA11yViolations(page);
  assert.deepEqual(v.map((x) => x.id), [], 'axe on the download screen');

  const inBrowser = await page.evaluate(() => window.trustaware.queue.all());
  const stored = sessionFor(await exportJson(collector), pid);
  assert.ok(stored.records.length < inBrowser.length, 'the collector lacks some records: the download is needed');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-data')]);
  const session = await page.evaluate(() => window.trustaware.flow.state.session.sessionId);
  assert.equal(download.suggestedFilename(), `trustaware-${c.study_id}-${session}.json`);
  const file = JSON.parse(readFileSync(await download.path(), 'utf8'));
  assert.equal(file.study_id, c.study_id);
  assert.equal(file.session_id, session);
  assert.deepEqual(file.participant, { platform: 'prolific', id: pid });
  assert.deepEqual(file.records, inBrowser, 'the file holds every record of the session, as queued');
  assertWholeShortStudy(file.records, 'download');
  await waitScreen(page, 'completion');
  // The code is the collector's to give, once the records are complete; the page's config
  // holds none for a collector study, so none is shown.
  assert.equal(await page.$('#completion-code'), null, 'no code after the download');
  await shot(page, 'fallback-completion');

  // The queue keeps trying: once the collector is reachable again, it has everything too.
  phase = 'back';
  await until(async () => {
    const s = sessionFor(await exportJson(collector), pid);
    return s.records.length >= inBrowser.length;
  }, { ms: 15000, what: 'the queue to deliver after the outage' });
  const s = sessionFor(await exportJson(collector), pid);
  assertWholeShortStudy(s.records.filter((r) => r.seq < inBrowser.length), 'export after the outage');
  await context.close();
});

test('sendBeacon on pagehide delivers records the queue could not send; the re-send later is idempotent', async () => {
  const context = await contextWithConfig(shortStudy(DEFAULT));
  let blockFetch = false;
  // Only the page's fetches are cut. A beacon (resource type "ping") sent while the page closes
  // is delivered by the browser without consulting the route (or reporting a request event), so
  // what reaches the collector after the close with every fetch refused came by the beacon.
  await context.route('**/api/v1/sessions/*/records', (route) => (
    blockFetch && route.request().resourceType() === 'fetch' ? route.abort('timedout') : route.continue()));
  const page = await context.newPage();
  const pid = `beacon-${Date.now()}`;
  const url = `${collector.url}/?simulate=1&speed=20&sim_seed=23&PROLIFIC_PID=${pid}`;
  await page.goto(url);
  await until(async () => (sessionFor(await exportJson(collector), pid)?.records ?? []).some((r) => r.kind === 'trial'), { what: 'a first trial stored' });
  blockFetch = true;
  await until(() => page.evaluate(() => window.trustaware.queue.pending >= 4), { what: '4 records queued while sending fails' });
  await page.evaluate(() => window.trustaware.sim.stop());
  // No send in flight and the last one failed: nothing pending can be stored behind our back.
  await until(() => page.evaluate(() => !window.trustaware.queue.flushing && window.trustaware.queue.lastError !== ''), { what: 'the queue idle after a failed send' });
  const pending = await page.evaluate(() => window.trustaware.queue.records.map((r) => r.seq));
  const before = sessionFor(await exportJson(collector), pid).records.map((r) => r.seq);
  assert.ok(pending.every((q) => !before.includes(q)), 'the pending records are not stored yet');
  await page.close({ runBeforeUnload: true });

  await until(async () => {
    const have = new Set(sessionFor(await exportJson(collector), pid).records.map((r) => r.seq));
    return pending.every((q) => have.has(q));
  }, { ms: 10000, what: 'the beacon\'s records in the export' });
  const afterBeacon = sessionFor(await exportJson(collector), pid);
  const { contiguous } = recordSummary(afterBeacon.records);
  assert.ok(contiguous, 'stored records are one 0..n stream');
  const delivered = afterBeacon.records.filter((r) => pending.includes(r.seq));
  // Every fetch was refused from before they were queued, so they came by the beacon; on the
  // collector's own clock they arrived after everything stored before the close.
  const lastBefore = Math.max(...afterBeacon.records.filter((r) => before.includes(r.seq)).map((r) => r.received_at_ms));
  assert.equal(delivered.length, pending.length, 'every pending record delivered');
  assert.ok(delivered.every((r) => r.received_at_ms >= lastBefore), 'they arrived after the records stored before the close');
  // The collector answers a body that is not Content-Type: application/json with 415, so their
  // arrival is also the check that the beacon's Blob type is accepted.
  assert.ok(afterBeacon.records.some((r) => r.kind === 'event' && r.data.name === 'visibility_hidden' && r.seq > Math.max(...pending)), 'the hide itself is recorded, and sent by the beacon too');

  // The participant comes back: the queue still holds those records (a beacon is never an
  // acknowledgement) and sends them again; the collector answers 200 with the same content.
  blockFetch = false;
  const again = await context.newPage();
  const errors = watchErrors(again);
  const resent = []; const statuses = [];
  again.on('request', (r) => { if (r.url().endsWith('/records') && r.resourceType() === 'fetch') resent.push(...JSON.parse(r.postData()).records.map((x) => x.seq)); });
  again.on('response', (r) => { if (r.url().endsWith('/records')) statuses.push(r.status()); });
  await again.goto(url);
  await waitScreen(again, 'completion', 30000);
  assert.ok(pending.every((q) => resent.includes(q)), 'the queue re-sent what the beacon delivered');
  assert.ok(statuses.length > 0 && statuses.every((st) => st === 200), `every records POST answered 200 (got ${statuses})`);
  const s = sessionFor(await exportJson(collector), pid);
  assert.equal(s.completed, true);
  assertWholeShortStudy(s.records, 'export after beacon and re-send');
  // Chromium refuses a beacon over 64 KiB (sendBeacon returns false, nothing is sent): after a
  // long outage the beacon carries the oldest records that fit, so the collector's contiguous
  // acked_through still moves.
  const cut = await again.evaluate(async () => {
    const { beaconBody, BEACON_MAX_BYTES } = await import('/app/endpoints/collector.js');
    const many = Array.from({ length: 300 }, (_, seq) => ({ seq, kind: 'event', data: { name: 'x', pad: 'y'.repeat(1000) } }));
    const body = beaconBody(many);
    return { bytes: new TextEncoder().encode(body).length, max: BEACON_MAX_BYTES, seqs: JSON.parse(body).records.map((r) => r.seq) };
  });
  assert.ok(cut.bytes <= cut.max && cut.max <= 65536, `${cut.bytes} bytes`);
  assert.deepEqual(cut.seqs, cut.seqs.map((_, i) => i), 'a prefix of the queue');
  assert.ok(cut.seqs.length > 50);
  assert.deepEqual(errors, []);
  await context.close();
});

/**
 * A fake of DataPipe's API (jspsych/datapipe functions/api-data.js, api-condition.js) on
 * loopback: CORS for any origin, JSON bodies only, `POST /api/data/` -> 201 {message} or 400
 * {error, message} (missing parameter, unknown experiment, a file name that exists),
 * `POST /api/condition/` -> 200 {message, condition} cycling through `nConditions`. `dropOnce`
 * picks one upload whose file is stored but whose answer is lost (the connection is cut).
 */
function startFakeDataPipe({ experimentId, nConditions = 3, firstCondition = 0, dropOnce = () => false }) {
  const files = new Map(); const log = [];
  let condition = firstCondition; let dropped = false;
  const server = createServer((req, res) => {
    const cors = { 'access-control-allow-origin': req.headers.origin ?? '*', vary: 'Origin' };
    if (req.method === 'OPTIONS') {
      res.writeHead(204, { ...cors, 'access-control-allow-methods': 'GET,HEAD,PUT,PATCH,POST,DELETE', 'access-control-allow-headers': req.headers['access-control-request-headers'] ?? '' });
      res.end(); return;
    }
    let raw = '';
    req.on('data', (d) => { raw += d; });
    req.on('end', () => {
      const reply = (status, body) => { log.push({ path: req.url, status, error: body.error }); res.writeHead(status, { ...cors, 'content-type': 'application/json' }); res.end(JSON.stringify(body)); };
      let body = {};
      if (/^application\/json/.test(req.headers['content-type'] ?? '')) { try { body = JSON.parse(raw); } catch { body = {}; } }
      const path = new URL(req.url, 'http://x').pathname.replace(/\/$/, '');
      if (req.method !== 'POST') return reply(404, { error: 'NOT_FOUND' });
      if (path === '/api/condition') {
        if (!body.experimentID) return reply(400, { error: 'MISSING_PARAMETER', message: 'One or more required parameters are missing.' });
        if (body.experimentID !== experimentId) return reply(400, { error: 'EXPERIMENT_NOT_FOUND', message: 'The experiment ID does not match an experiment' });
        const n = condition; condition = (condition + 1) % nConditions;
        return reply(200, { message: 'Success', condition: n });
      }
      if (path === '/api/data') {
        const { experimentID, data, filename } = body;
        if (!experimentID || !data || !filename) return reply(400, { error: 'MISSING_PARAMETER', message: 'One or more required parameters are missing.' });
        if (experimentID !== experimentId) return reply(400, { error: 'EXPERIMENT_NOT_FOUND', message: 'The experiment ID does not match an experiment' });
        if (files.has(filename)) return reply(400, { error: 'OSF_FILE_EXISTS', message: 'The OSF file already exists. File names must be unique.' });
        files.set(filename, data);
        if (!dropped && dropOnce(data)) { dropped = true; log.push({ path: req.url, status: 'dropped' }); req.socket.destroy(); return undefined; }
        return reply(201, { message: 'Success' });
      }
      return reply(404, { error: 'NOT_FOUND' });
    });
  });
  return new Promise((done) => server.listen(0, '127.0.0.1', () => done({
    url: `http://127.0.0.1:${server.address().port}`, files, log, close: () => new Promise((r) => server.close(r)),
  })));
}

test('DataPipe/OSF: every record arrives in well-formed files at a fake DataPipe, a lost answer is not a lost batch', async () => {
  const experimentId = 'tEsT3xp1d0k2';
  const fake = await startFakeDataPipe({ experimentId, firstCondition: 1, dropOnce: (data) => holdsLastSummary(data) });
  try {
    const c = shortStudy(DEFAULT);
    c.endpoint = { type: 'datapipe', experiment_id: experimentId, api: `${fake.url}/api` };
    const context = await contextWithConfig(c);
    const page = await context.newPage();
    const errors = watchErrors(page);
    const pid = `dp-${Date.now()}`;
    await page.goto(`${site.url}/?simulate=1&speed=200&sim_seed=24&PROLIFIC_PID=${pid}`);
    await waitScreen(page, 'completion', 30000);
    assert.equal(await page.textContent('#completion-code'), 'SHORT-CODE');
    assert.equal(await page.textContent('#save-status'), 'All responses saved');

    const session = await page.evaluate(() => window.trustaware.flow.state.session.sessionId);
    const bySeq = new Map();
    for (const [name, data] of fake.files) {
      const m = name.match(/^prolific-(.+)_([0-9a-f]{32})_(\d{6})-(\d{6})\.json$/);
      assert.ok(m, `file name ${name}`);
      assert.equal(m[1], pid); assert.equal(m[2], session);
      const body = JSON.parse(data);
      assert.equal(body.session_id, session);
      assert.deepEqual(body.records.map((r) => r.seq), Array.from({ length: Number(m[4]) - Number(m[3]) + 1 }, (_, i) => Number(m[3]) + i), `${name}: its seq range`);
      for (const r of body.records) {
        if (bySeq.has(r.seq)) assert.deepEqual(r, bySeq.get(r.seq), `a repeated seq ${r.seq} repeats the same record`);
        bySeq.set(r.seq, r);
      }
    }
    const records = [...bySeq.values()].sort((a, b) => a.seq - b.seq);
    assertWholeShortStudy(records, 'DataPipe files');
    assert.deepEqual(records.find((r) => r.kind === 'session_meta').data.condition_order, LATIN_SQUARE_ROW_1, 'the order from DataPipe\'s condition 1');
    assert.ok(fake.log.some((l) => l.status === 'dropped'), 'one answer was lost');
    assert.ok(fake.log.some((l) => l.error === 'OSF_FILE_EXISTS'), 'the retry met the file already there, and counted it as stored');
    assert.ok(fake.log.every((l) => l.status === 'dropped' || l.status === 201 || l.status === 200 || l.error === 'OSF_FILE_EXISTS'), JSON.stringify(fake.log));
    assert.deepEqual(errors.filter((e) => !/Failed to load resource|ERR_/.test(e)), []);
    await context.close();
  } finally {
    await fake.close();
  }
});

/**
 * A stub of jatos.js with the API the adapter uses, talking to "JATOS" the way jatos.js does:
 * result data appended by POST (text/plain) to `resultData?srid=`, the end by GET `../end?srid=`;
 * `onLoad` fires once initialised (asynchronously); a study run that has ended refuses data.
 */
const JATOS_STUB = `
window.jatos = (function () {
  var jatos = { version: 'stub', studyId: 3, componentId: 5, studyResultId: '7001', workerId: '4242',
    urlQueryParameters: { PROLIFIC_PID: 'prolific-via-jatos' } };
  var ready = false, onLoad = null, ended = false;
  setTimeout(function () { ready = true; if (onLoad) onLoad(); }, 30);
  jatos.onLoad = function (cb) { onLoad = cb; if (ready) cb(); };
  jatos.appendResultData = function (data) {
    if (ended) return Promise.reject("Can't send result data. This study run is invalid.");
    if (data === Object(data)) data = JSON.stringify(data);
    return fetch('resultData?srid=' + jatos.studyResultId, { method: 'POST', headers: { 'content-type': 'text/plain; charset=UTF-8' }, body: data })
      .then(function (r) { if (!r.ok) throw new Error('HTTP ' + r.status); });
  };
  jatos.endStudyWithoutRedirect = function (successful, message) {
    return fetch('../end?srid=' + jatos.studyResultId + '&successful=' + successful + '&message=' + encodeURIComponent(message || ''))
      .then(function (r) { if (!r.ok) throw new Error('HTTP ' + r.status); ended = true; });
  };
  jatos.endStudyAjax = jatos.endStudyWithoutRedirect;
  return jatos;
})();`;

test('JATOS: a stub jatos.js receives every record as JSON lines, across a reload mid-study, and the study ends', async () => {
  const c = shortStudy(DEFAULT);
  c.endpoint = { type: 'jatos' };
  const context = await contextWithConfig(c);
  const appended = []; const ends = [];
  await context.route((u) => u.pathname === '/jatos.js', (route) => route.fulfill({ status: 200, contentType: 'text/javascript', body: JATOS_STUB }));
  await context.route((u) => u.pathname.endsWith('/resultData'), (route) => {
    const req = route.request();
    assert.equal(new URL(req.url()).searchParams.get('srid'), '7001');
    appended.push({ contentType: req.headers()['content-type'], body: req.postData() });
    return route.fulfill({ status: 200, body: '' });
  });
  await context.route((u) => u.pathname === '/end', (route) => { ends.push(Object.fromEntries(new URL(route.request().url()).searchParams)); return route.fulfill({ status: 200, body: '' }); });
  const page = await context.newPage();
  const errors = watchErrors(page);
  const url = `${site.url}/?simulate=1&speed=50&sim_seed=25`;
  await page.goto(url);
  await until(() => appended.some((a) => a.body.includes('"kind":"trial"')), { what: 'a trial appended' });
  await page.reload();
  await waitScreen(page, 'completion', 30000);
  assert.equal(await page.textContent('#completion-code'), 'SHORT-CODE');

  assert.ok(appended.every((a) => a.contentType.startsWith('text/plain')));
  const bySeq = new Map();
  for (const a of appended) {
    assert.ok(a.body.endsWith('\n'), 'each append ends a line, so appends concatenate into JSON lines');
    for (const line of a.body.split('\n').filter(Boolean)) {
      const r = JSON.parse(line);
      if (bySeq.has(r.seq)) assert.deepEqual(r, bySeq.get(r.seq), `a repeated seq ${r.seq} repeats the same record`);
      bySeq.set(r.seq, r);
    }
  }
  const records = [...bySeq.values()].sort((a, b) => a.seq - b.seq);
  assertWholeShortStudy(records, 'JATOS result data');
  assert.deepEqual(records.find((r) => r.kind === 'session_meta').data.platform_ids, { PROLIFIC_PID: 'prolific-via-jatos' }, 'the study link\'s Prolific id, from jatos.urlQueryParameters');
  assert.deepEqual(ends, [{ srid: '7001', successful: 'true', message: 'completed' }], 'the study run ended once, successfully');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the local download endpoint: a whole study ends with a download holding every record, then the code', async () => {
  const c = shortStudy(DEFAULT);
  c.endpoint = { type: 'download' };
  const context = await contextWithConfig(c);
  const page = await context.newPage();
  const errors = watchErrors(page);
  const downloaded = page.waitForEvent('download', { timeout: 30000 });
  await page.goto(`${site.url}/?simulate=1&speed=200&sim_seed=26&participant=lab-07`);
  const download = await downloaded;
  const file = JSON.parse(readFileSync(await download.path(), 'utf8'));
  assert.match(download.suggestedFilename(), new RegExp(`^trustaware-${c.study_id}-[0-9a-f]{32}\\.json$`));
  assert.deepEqual(file.participant, { platform: 'lab', id: 'lab-07' });
  assertWholeShortStudy(file.records, 'download');
  assert.deepEqual(file.records.find((r) => r.kind === 'session_meta').data.platform_ids, { participant: 'lab-07' });
  await waitScreen(page, 'completion');
  assert.equal(await page.textContent('#completion-code'), 'SHORT-CODE');
  const seen = await screensSeen(page);
  assert.deepEqual(seen.slice(-3).map((x) => x.screen), ['finishing', 'download', 'completion']);
  assert.ok(seen.slice(0, -1).every((x) => !x.code), 'the code only after the download');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the same participant in a second browser gets a new attempt: neither can alter the other, only the first to finish completes', async () => {
  const pid = `two-browsers-${Date.now()}`;
  const url = (seed) => `${collector.url}/?simulate=1&speed=200&sim_seed=${seed}&PROLIFIC_PID=${pid}`;
  const conflicts = { a: 0, b: 0 };
  const open = async (name) => {
    const context = await contextWithConfig(shortStudy(DEFAULT));
    const page = await context.newPage();
    page.on('response', (r) => { if (r.status() === 409 && !r.url().endsWith('/complete')) conflicts[name] += 1; });
    return { context, page, errors: watchErrors(page) };
  };
  const sessionsOf = async () => (await exportJson(collector)).sessions.filter((s) => s.participant.id === pid);
  // Browser A: the first mission's first trial is stored, then A stops (left open, frozen).
  const a = await open('a');
  await a.page.goto(url(31));
  await until(async () => ((await sessionsOf())[0]?.records ?? []).some((r) => r.kind === 'trial'), { what: 'a trial from browser A', every: 20 });
  await a.page.evaluate(() => { window.trustaware.sim.stop(); window.trustaware.timers.cancelAll(); });
  const [first] = await sessionsOf();

  // Browser B has no token for A's session: the collector opens a new attempt, a session of
  // its own numbered from 0, in the same condition order; B completes it.
  const b = await open('b');
  await b.page.goto(url(32));
  await until(async () => (await screen(b.page)) === 'completion', { ms: 60000, what: 'completion in browser B' });
  assert.equal(await b.page.textContent('#completion-code'), 'SHORT-CODE');
  const bRecords = await b.page.evaluate(() => window.trustaware.queue.all());
  assert.equal(bRecords.find((r) => r.data.name === 'new_attempt')?.data.attempt, 1, 'B recorded its new attempt');
  assert.ok(!bRecords.some((r) => r.data.name === 'restarted_without_local_state'));
  await shot(b.page, 'second-browser-completion');
  const afterB = await sessionsOf();
  assert.equal(afterB.length, 2);
  const second = afterB.find((s) => s.session_id !== first.session_id);
  assert.deepEqual([second.attempt, second.attempt_of], [1, first.session_id]);
  assert.deepEqual(second.condition_order, first.condition_order, 'the same Latin-square row');
  // (A's own session may still grow: its page, frozen but open, logs visibility events. That
  // every record in it is A's own is checked below.)

  // A comes back (a reload, with its token): it continues its own session without a single
  // collision; at the end the collector says another attempt completed, and A is told so.
  await a.page.goto(url(31));
  await until(async () => (await screen(a.page)) === 'already-completed', { ms: 60000, what: 'browser A told the study is completed' });
  const aRecords = await a.page.evaluate(() => window.trustaware.queue.all());
  assert.deepEqual(conflicts, { a: 0, b: 0 }, 'no 409 on records: two sessions never collide');

  const both = await sessionsOf();
  for (const [name, list, sid] of [['A', aRecords, first.session_id], ['B', bRecords, second.session_id]]) {
    const s = both.find((x) => x.session_id === sid);
    const bySeq = new Map(s.records.map((r) => [r.seq, r]));
    assert.equal(bySeq.size, list.length, `${name}: every record once, nothing else`);
    for (const r of list) {
      const stored = bySeq.get(r.seq);
      assert.ok(stored && stored.kind === r.kind && isDeepStrictEqual(stored.data, JSON.parse(JSON.stringify(r.data))), `${name}'s record ${r.seq} (${r.kind}) is in its session as sent`);
    }
  }
  assert.deepEqual(both.map((s) => [s.attempt, s.completed]).sort(), [[0, false], [1, true]], 'only the first to finish completed');
  assert.deepEqual([...a.errors, ...b.errors].filter((e) => !/409/.test(e)), []);
  await a.context.close(); await b.context.close();
});
