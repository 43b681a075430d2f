// The survey-platform recipes of docs/embedding.md, in real Chromium, each against a small
// local fake of the platform's side that does what the platform's documentation says it does:
// LimeSurvey's end URL ({TOKEN}, {SID}, {LANG}) out and a second survey's start URL
// (index.php/SID?token=..&lang=..) with a panel-integration parameter back; SoSci Survey's
// redirect() with %caseToken% / %reference% out and the interview link ?i= back; REDCap's
// "Redirect to a URL" with [record-name] and a piped [survey-url:instrument] out and that link
// back; Qualtrics by postMessage, with the embedded-data fields each within the field limit
// (over it: left out and flagged, the summary with the session id instead). The simulated
// participant plays the short study; the collector records the session under the platform's
// participant id. Screenshots go to tests/e2e/artifacts/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { launchBrowser, tempDir, startStaticServer, WEB } from './harness.mjs';
import { freePort, startCollectorAt, exportJson, until, shot, watchErrors, shortStudy, waitScreen, serverStudy } from './study-helpers.mjs';

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
/** What the test adds to the study link: the simulated participant, fast (a pilot config allows it). */
const PILOT = 'simulate=1&speed=200';
let browser; let collector; let parent;
before(async () => {
  browser = await launchBrowser();
  parent = await startStaticServer(WEB); // the Qualtrics-style parent page's host
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'db.sqlite'), study: serverStudy({ config: shortStudy(DEFAULT) }), args: ['--frame-ancestor', parent.url] });
});
after(async () => { await browser?.close(); await collector?.stop(); await parent?.close(); });

/**
 * A fake platform: `routes` maps a path to `(url) => ({redirect})` or `({body})`; every request
 * is kept in `seen` (URL objects), so a test asserts what arrived where.
 */
async function fakePlatform(routes) {
  const seen = [];
  const server = createServer((req, res) => {
    const url = new URL(req.url, 'http://fake');
    seen.push(url);
    const route = routes[url.pathname];
    if (!route) { res.writeHead(404).end('not found'); return; }
    const r = route(url);
    if (r.redirect) res.writeHead(302, { location: r.redirect }).end();
    else res.writeHead(200, { 'content-type': 'text/html; charset=utf-8' }).end(`<!doctype html><title>${r.body}</title><p id="arrived">${r.body}</p>`);
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  return { url: `http://127.0.0.1:${server.address().port}`, seen, close: () => new Promise((r) => server.close(r)) };
}

/** A context whose study config is `config` (the page asks for studies/default.json). */
async function contextWith(config) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  return context;
}

/** The short study with the completion redirect `redirectUrl` (no delay). */
function studyWithRedirect(redirectUrl, extra = {}) {
  const c = shortStudy(DEFAULT);
  Object.assign(c.completion, { redirect_url: redirectUrl, redirect_delay_s: 0 }, extra);
  return c;
}

/** Fills a platform's placeholders (`{TOKEN}`, `%caseToken%`, `[record-name]`) as the platform does. */
const pipe = (template, values) => Object.entries(values).reduce((s, [k, v]) => s.split(k).join(v), template);

/**
 * Starts at the platform's `entry`, lets the simulated participant play the study the platform
 * sent it to, and waits until the platform's `back` path has been asked for. Returns that
 * request's URL and the collector's session for `platform`/`id`.
 */
async function roundTrip({ platform, config, entry, back, participant }) {
  const context = await contextWith(config);
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(entry);
  await until(() => platform.seen.find((u) => u.pathname === back.pathname && back.test(u)), { ms: 90000, what: `the participant back at ${back.pathname}` });
  await page.waitForSelector('#arrived');
  await shot(page, `embedding-${participant.platform}-back`);
  const arrived = platform.seen.find((u) => u.pathname === back.pathname && back.test(u));
  const session = (await exportJson(collector)).sessions.find((s) => s.participant.platform === participant.platform && s.participant.id === participant.id);
  assert.deepEqual(errors, []);
  await context.close();
  return { arrived, session };
}

test('LimeSurvey: the end URL hands over {TOKEN}, the next survey receives the token, the language and the completion code', async () => {
  const lime = await fakePlatform({
    // Survey 111111 ends; its end URL (docs/embedding.md), filled as LimeSurvey fills it.
    '/index.php/111111': (u) => ({ redirect: pipe(`${collector.url}/?ls_token={TOKEN}&ls_sid={SID}&lang={LANG}&${PILOT}&sim_seed=31`, { '{TOKEN}': u.searchParams.get('token'), '{SID}': '111111', '{LANG}': u.searchParams.get('lang') }) }),
    '/index.php/222222': () => ({ body: 'LimeSurvey survey 222222' }),
  });
  try {
    const config = studyWithRedirect(`${lime.url}/index.php/222222?token={ls_token}&lang={lang}&newtest=Y&trustaware_code={code}`);
    const { arrived, session } = await roundTrip({
      platform: lime, config, entry: `${lime.url}/index.php/111111?token=tok-ABC123&lang=en`,
      back: { pathname: '/index.php/222222', test: (u) => u.searchParams.has('trustaware_code') },
      participant: { platform: 'limesurvey', id: 'tok-ABC123' },
    });
    assert.equal(arrived.searchParams.get('token'), 'tok-ABC123', 'the participant token, as LimeSurvey expects it');
    assert.equal(arrived.searchParams.get('lang'), 'en');
    assert.equal(arrived.searchParams.get('trustaware_code'), 'SHORT-CODE', 'the code the collector gave, for the panel-integration parameter');
    assert.ok(session, 'the collector holds the session under the LimeSurvey token');
    assert.equal(session.completed, true);
    const meta = session.records.find((r) => r.kind === 'session_meta').data;
    assert.deepEqual({ token: meta.platform_ids.ls_token, sid: meta.platform_ids.ls_sid }, { token: 'tok-ABC123', sid: '111111' });
  } finally { await lime.close(); }
});

test('SoSci Survey: redirect() hands over %caseToken% and %reference%, the interview link ?i= brings the participant back with the code', async () => {
  const sosci = await fakePlatform({
    '/project/': (u) => {
      if (u.searchParams.has('i')) return { body: `SoSci interview ${u.searchParams.get('i')} resumed` };
      // A new interview (the panel's ?r=), and the page before the study: redirect(...) as docs/embedding.md gives it.
      return { redirect: pipe(`${collector.url}/?sosci_case=%caseToken%&sosci_ref=%reference%&${PILOT}&sim_seed=32`, { '%caseToken%': 'c4se70ken', '%reference%': u.searchParams.get('r') }) };
    },
  });
  try {
    const config = studyWithRedirect(`${sosci.url}/project/?i={sosci_case}&trustaware_code={code}`);
    const { arrived, session } = await roundTrip({
      platform: sosci, config, entry: `${sosci.url}/project/?r=panel-77`,
      back: { pathname: '/project/', test: (u) => u.searchParams.has('i') },
      participant: { platform: 'sosci', id: 'c4se70ken' },
    });
    assert.equal(arrived.searchParams.get('i'), 'c4se70ken', 'the same interview resumes');
    assert.equal(arrived.searchParams.get('trustaware_code'), 'SHORT-CODE');
    assert.ok(session, 'the collector holds the session under the SoSci case token');
    assert.equal(session.completed, true);
    assert.equal(session.records.find((r) => r.kind === 'session_meta').data.platform_ids.sosci_ref, 'panel-77', 'the panel reference is recorded');
  } finally { await sosci.close(); }
});

test('REDCap: "Redirect to a URL" pipes [record-name] and the record\'s survey link, which brings the participant back with the code', async () => {
  const redcap = await fakePlatform({
    '/surveys/': (u) => {
      const s = u.searchParams.get('s');
      if (s === 'PUBLIC1') {
        // The first survey submitted: record 17; its termination option, piped as REDCap pipes
        // it (the survey link inserted as it is, not URL-encoded: the page must cope with that).
        return { redirect: pipe(`${collector.url}/?redcap_record=[record-name]&redcap_return=[survey-url:trustaware_return]&${PILOT}&sim_seed=33`, { '[record-name]': '17', '[survey-url:trustaware_return]': `${redcap.url}/surveys/?s=RET17HASH` }) };
      }
      return { body: `REDCap survey ${s}` };
    },
  });
  try {
    const config = studyWithRedirect('{redcap_return}&trustaware_code={code}', { redirect_origin: redcap.url });
    const { arrived, session } = await roundTrip({
      platform: redcap, config, entry: `${redcap.url}/surveys/?s=PUBLIC1`,
      back: { pathname: '/surveys/', test: (u) => u.searchParams.get('s') === 'RET17HASH' },
      participant: { platform: 'redcap', id: '17' },
    });
    assert.equal(arrived.searchParams.get('trustaware_code'), 'SHORT-CODE', 'the code pre-fills the return survey\'s field');
    assert.ok(session, 'the collector holds the session under the REDCap record');
    assert.equal(session.completed, true);
  } finally { await redcap.close(); }
});

test('REDCap: a link back at another origin is not followed; the code is shown and the refusal recorded', async () => {
  const config = studyWithRedirect('{redcap_return}&trustaware_code={code}', { redirect_origin: 'https://redcap.example.edu' });
  const context = await contextWith(config);
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${collector.url}/?redcap_record=18&redcap_return=${encodeURIComponent('https://evil.example/surveys/?s=X')}&${PILOT}&sim_seed=37`);
  await waitScreen(page, 'completion', 90000);
  assert.equal(await page.textContent('#completion-code'), 'SHORT-CODE', 'the participant still gets the code');
  await page.waitForTimeout(500); // redirect_delay_s is 0: a redirect would have happened
  assert.ok(page.url().startsWith(collector.url), 'still on the study page');
  const session = (await exportJson(collector)).sessions.find((s) => s.participant.platform === 'redcap' && s.participant.id === '18');
  const refused = session.records.find((r) => r.kind === 'event' && r.data.name === 'redirect_refused');
  assert.match(refused?.data.reason ?? '', /must be a link at https:\/\/redcap\.example\.edu .*https:\/\/evil\.example/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a hostile platform id in the link (a control character, too long) stops the page, naming the parameter', async () => {
  const context = await contextWith(shortStudy(DEFAULT));
  const page = await context.newPage();
  for (const [query, reason] of [['ls_token=tok%0Aevil', /control character/], [`redcap_record=${'7'.repeat(300)}`, /300 characters long; a platform id may have at most 256/]]) {
    await page.goto(`${collector.url}/?${query}`);
    await waitScreen(page, 'link-problems');
    assert.match(await page.textContent('h1'), /This study link does not work/, 'told to the participant who came by it');
    const row = await page.textContent('table.problems tbody');
    assert.match(row, new RegExp(query.split('=')[0]), query);
    assert.match(row, reason, query);
  }
  await shot(page, 'embedding-hostile-id');
  await context.close();
});

/** The Qualtrics-style parent page framing the study at `studyUrl`; resolves to the fields it got. */
async function parentFieldsFor(config, studyUrl, studyParams) {
  const context = await contextWith(config);
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${parent.url}/examples/qualtrics-parent.html?study_url=${encodeURIComponent(studyUrl)}&study_params=${encodeURIComponent(studyParams)}`);
  const fields = await until(() => page.evaluate(() => window.trustawareParent.fields), { ms: 90000, what: 'the finished message with its fields' });
  const records = await page.evaluate(() => window.trustawareParent.records());
  const parentSession = await page.evaluate(() => window.trustawareParent.sessionId);
  assert.deepEqual(errors, []);
  await context.close();
  return { fields, records, parentSession };
}

test('Qualtrics by postMessage: embedded-data fields within the limit, each record kind whole, and a summary with the session id', async () => {
  const child = await startStaticServer(WEB);
  try {
    const c = shortStudy(DEFAULT);
    c.endpoint = { type: 'postmessage', target_origin: parent.url };
    const { fields, records, parentSession } = await parentFieldsFor(c, `${child.url}/index.html`, `${PILOT}&sim_seed=34&participant=q-1`);
    assert.equal(fields.trustaware_over_limit, '', 'nothing over the default 15000 characters');
    assert.equal(fields.trustaware_session, parentSession, 'the session the parent gave');
    assert.equal(fields.trustaware_code, 'SHORT-CODE');
    for (const kind of ['session_meta', 'trial', 'questionnaire', 'mission_summary', 'event']) {
      assert.deepEqual(JSON.parse(fields[`trustaware_${kind}`]), records.filter((r) => r.kind === kind), `${kind}: every record the parent received`);
    }
    const summary = JSON.parse(fields.trustaware_summary);
    assert.equal(summary.session_id, parentSession);
    assert.deepEqual(summary.missions, records.filter((r) => r.kind === 'mission_summary').map((r) => r.data), 'the per-mission measures');
    assert.equal(summary.records, records.length);
  } finally { await child.close(); }
});

test('Qualtrics: a record kind over parent_field_chars is left out and flagged, never cut; the summary says where the data are', async () => {
  const child = await startStaticServer(WEB);
  try {
    const c = shortStudy(DEFAULT);
    c.endpoint = { type: 'postmessage', target_origin: parent.url };
    c.completion.parent_field_chars = 3000;
    const { fields, records } = await parentFieldsFor(c, `${child.url}/index.html`, `${PILOT}&sim_seed=35&participant=q-2`);
    const over = fields.trustaware_over_limit.split(',').filter(Boolean);
    const expectOver = ['session_meta', 'trial', 'questionnaire', 'mission_summary', 'event']
      .filter((k) => JSON.stringify(records.filter((r) => r.kind === k)).length > 3000).map((k) => `trustaware_${k}`);
    assert.ok(expectOver.includes('trustaware_trial'), 'the test stream is over the limit (the trials alone)');
    assert.deepEqual(over, expectOver, 'exactly the kinds over the limit are flagged');
    for (const name of over) assert.equal(name in fields, false, `${name} is not sent at all`);
    for (const [name, value] of Object.entries(fields)) {
      assert.ok(value.length <= 3000, `${name} within the limit`);
      if (/^trustaware_(summary|session_meta|trial|questionnaire|mission_summary|event)$/.test(name)) assert.doesNotThrow(() => JSON.parse(value), `${name} is whole JSON`);
    }
    const summary = JSON.parse(fields.trustaware_summary);
    assert.equal(summary.session_id, fields.trustaware_session);
    assert.equal(summary.missions.length, 3);
    assert.match(summary.full_data, /parent page/);
  } finally { await child.close(); }
});

test('Qualtrics with the collector: the parent gets the summary and the collector\'s session id, the records stay in the collector', async () => {
  const c = shortStudy(DEFAULT);
  c.completion.parent_origin = parent.url;
  const { fields } = await parentFieldsFor(c, `${collector.url}/`, `${PILOT}&sim_seed=36&participant=q-collector`);
  const session = (await exportJson(collector)).sessions.find((s) => s.participant.id === 'q-collector');
  assert.ok(session?.completed, 'the collector holds the whole session');
  assert.equal(fields.trustaware_session, session.session_id, 'the parent points to the collector\'s session');
  assert.equal(fields.trustaware_code, 'SHORT-CODE');
  assert.equal(fields.trustaware_over_limit, '');
  assert.equal('trustaware_trial' in fields, false, 'no records go to the parent');
  const summary = JSON.parse(fields.trustaware_summary);
  assert.match(summary.full_data, new RegExp(`collector endpoint, session ${session.session_id}`));
  assert.deepEqual(summary.missions, session.records.filter((r) => r.kind === 'mission_summary').map((r) => r.data));
});
