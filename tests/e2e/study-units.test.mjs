// Unit tests of the study page's plain-logic modules (no browser): the record queue against the
// collector adapter over a fake collector, the URL switches, the config validation, the storage
// fallback. The fakes keep to the contracts the modules rely on (docs/api.md for the collector).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { RecordQueue, MAX_CONFLICTS, retryAfterMs } from '../../web/app/queue.js';
import { BEACON_MAX_BYTES, beaconBody, collectorEndpoint } from '../../web/app/endpoints/collector.js';

/** A Storage stand-in over a Map. */
function memoryStorage() {
  const m = new Map();
  return { getItem: (k) => (m.has(k) ? m.get(k) : null), setItem: (k, v) => m.set(k, String(v)), removeItem: (k) => m.delete(k), map: m };
}

/** Timers whose delays run only when the test says so. */
function manualTimers() {
  const due = [];
  return {
    due,
    now: () => 0,
    after(ms, fn) { const t = { ms, fn, cancelled: false }; due.push(t); return () => { t.cancelled = true; }; },
    runAll() { for (const t of due.splice(0)) if (!t.cancelled) t.fn(); },
  };
}

/**
 * The collector's records endpoint as docs/api.md states it: the session's token required
 * (401 without), idempotent on (session, seq), 409 for a stored seq with other content (the
 * whole batch refused), 200 {acked_through} = the highest n with 0..n all stored; an empty
 * batch answers the current acked_through.
 */
function fakeCollector() {
  const stored = new Map();
  const posts = [];
  const acked = () => { let n = -1; while (stored.has(n + 1)) n += 1; return n; };
  const json = (status, body) => ({ ok: status < 300, status, json: async () => body });
  const fetchImpl = async (url, init) => {
    const body = JSON.parse(init.body);
    if (/\/api\/v1\/sessions$/.test(url)) return json(201, { session_id: 's1', session_token: 'tok-s1', attempt: 0, condition_order: ['adaptive', 'non-learner', 'non-adaptive'], acked_through: acked(), next_seq: stored.size ? Math.max(...stored.keys()) + 1 : 0 });
    if (init.headers.authorization !== 'Bearer tok-s1') return json(401, { error: 'session token required' });
    posts.push(body.records.map((r) => r.seq));
    for (const [i, r] of body.records.entries()) {
      const have = stored.get(r.seq);
      if (have !== undefined && have !== JSON.stringify([r.kind, r.data])) return json(409, { error: `records[${i}].seq: seq ${r.seq} is already stored with different content` });
    }
    for (const r of body.records) stored.set(r.seq, JSON.stringify([r.kind, r.data]));
    return json(200, { acked_through: acked() });
  };
  return { stored, posts, fetchImpl, kinds: () => [...stored.entries()].sort((a, b) => a[0] - b[0]).map(([s, v]) => [s, ...JSON.parse(v)]) };
}

const settle = () => new Promise((r) => setTimeout(r, 0));
async function settled(queue) { for (let i = 0; i < 20; i++) { await settle(); if (!queue.flushing && queue.pending === 0) return; } }

async function attached(server, { storage = memoryStorage() } = {}) {
  const endpoint = collectorEndpoint({}, { fetchImpl: server.fetchImpl });
  const started = await endpoint.start({ studyId: 'x', participant: { platform: 'p', id: '1' } });
  const timers = manualTimers();
  const statuses = [];
  const queue = new RecordQueue({ storage, key: 'q', timers, onStatus: (s) => statuses.push(s.state), random: () => 0.5 });
  return { endpoint, started, timers, queue, statuses };
}

test('a 429 with Retry-After is retried no sooner than asked, then sent', async () => {
  const server = fakeCollector();
  let refuse = true;
  const inner = server.fetchImpl;
  server.fetchImpl = async (url, init) => {
    if (refuse && /records$/.test(url)) {
      refuse = false;
      return { ok: false, status: 429, json: async () => ({ error: 'too many requests from this address; retry after 20 s', retry_after_s: 20 }) };
    }
    return inner(url, init);
  };
  const { endpoint, timers, queue } = await attached(server);
  queue.push('event', { name: 'a' });
  queue.attach(endpoint, -1);
  await settled(queue);
  assert.equal(timers.due.length, 1, 'one retry scheduled');
  assert.ok(timers.due[0].ms >= 20000, `waited ${timers.due[0].ms} ms, asked 20000`);
  timers.runAll();
  await settled(queue);
  assert.equal(queue.pending, 0);
  assert.equal(retryAfterMs({ status: 500, body: { retry_after_s: 9 } }), 0, 'only 429/503 ask to wait');
  assert.equal(retryAfterMs({ retryAfterMs: 1500 }), 1500);
});

test('a push right after attach is sent without waiting for another record', async () => {
  const server = fakeCollector();
  const { endpoint, queue } = await attached(server);
  // attach() flushes an empty queue, which finishes synchronously; the push lands while that
  // flush's promise is still settling.
  queue.attach(endpoint, -1);
  queue.push('event', { name: 'a' });
  await settled(queue);
  assert.equal(queue.pending, 0, 'the record was sent');
  assert.deepEqual(server.posts, [[0]]);
  // And flush() called during a flush resolves only once the later records are sent too.
  queue.push('event', { name: 'b' });
  queue.push('event', { name: 'c' });
  assert.equal(await queue.flush(), true);
  assert.equal(queue.pending, 0);
  assert.deepEqual(server.kinds().map((r) => r[0]), [0, 1, 2]);
});

test('rebase: a browser without local state numbers its records after what the collector holds', async () => {
  const server = fakeCollector();
  for (let s = 0; s < 5; s++) server.stored.set(s, JSON.stringify(['event', { name: `old-${s}` }]));
  const { endpoint, started, queue } = await attached(server);
  assert.equal(started.nextSeq, 5);
  assert.equal(queue.rebase(started.nextSeq), 0);
  queue.attach(endpoint, started.ackedThrough);
  queue.push('session_meta', { n: 1 });
  queue.push('event', { name: 'new' });
  await settled(queue);
  assert.deepEqual(server.kinds().map((r) => r[0]), [0, 1, 2, 3, 4, 5, 6]);
  assert.deepEqual(server.posts.flat(), [5, 6], 'no 409, nothing resent');
  // Records queued (unsent) below the floor are renumbered from it, in order, the log too.
  const q2 = new RecordQueue({ storage: memoryStorage(), key: 'q', timers: manualTimers() });
  q2.push('event', { name: 'x' }); q2.push('event', { name: 'y' });
  assert.equal(q2.rebase(10), 2);
  assert.deepEqual(q2.records.map((r) => [r.seq, r.data.name]), [[10, 'x'], [11, 'y']]);
  assert.deepEqual(q2.all().map((r) => r.seq), [10, 11]);
  assert.equal(q2.push('event', { name: 'z' }), 12);
});

test('a 409 is recorded as an event and the records are renumbered, not resent forever', async () => {
  const server = fakeCollector();
  const { endpoint, queue, timers } = await attached(server);
  queue.attach(endpoint, -1);
  for (let i = 0; i < 3; i++) queue.push('event', { name: `mine-${i}` });
  await settled(queue);
  // Another browser of the same session stored seqs 3..9 meanwhile (this one did not know).
  for (let s = 3; s < 10; s++) server.stored.set(s, JSON.stringify(['event', { name: `theirs-${s}` }]));
  queue.push('event', { name: 'mine-3' });
  queue.push('event', { name: 'mine-4' });
  await settled(queue);
  assert.equal(queue.pending, 0, 'everything stored in the end');
  assert.equal(timers.due.length, 0, 'no backoff retry was needed');
  const rows = server.kinds();
  assert.deepEqual(rows.map((r) => r[0]), [...Array(rows.length).keys()], 'contiguous, nothing overwritten');
  assert.deepEqual(rows.filter((r) => r[2].name?.startsWith('theirs')).length, 7, 'the other browser\'s records untouched');
  assert.deepEqual(rows.filter((r) => r[2].name?.startsWith('mine')).map((r) => r[2].name), ['mine-0', 'mine-1', 'mine-2', 'mine-3', 'mine-4']);
  const conflict = rows.find((r) => r[2].name === 'seq_conflict');
  assert.ok(conflict, 'the conflict is recorded');
  assert.equal(conflict[2].refused_first_seq, 3);
  assert.equal(conflict[2].server_next_seq, 10);
  const batches = server.posts.map((p) => JSON.stringify(p));
  assert.equal(new Set(batches).size, batches.length, 'no batch was sent twice');
  assert.deepEqual(queue.all().map((r) => r.seq).sort((a, b) => a - b), rows.filter((r) => !r[2].name?.startsWith('theirs')).map((r) => r[0]), 'the download log holds the numbers the collector has');
});

test('a collector that refuses every batch with 409 is given up on after a few renumberings', async () => {
  let calls = 0;
  const fetchImpl = async (url, init) => {
    const body = JSON.parse(init.body);
    if (/sessions$/.test(url)) return { ok: true, status: 201, json: async () => ({ session_id: 's', acked_through: -1, next_seq: 0 }) };
    calls += 1;
    if (body.records.length === 0) return { ok: true, status: 200, json: async () => ({ acked_through: -1 }) };
    return { ok: false, status: 409, json: async () => ({ error: 'conflict' }) };
  };
  const endpoint = collectorEndpoint({}, { fetchImpl });
  await endpoint.start({ studyId: 'x', participant: { platform: 'p', id: '1' } });
  const timers = manualTimers();
  const statuses = [];
  const queue = new RecordQueue({ storage: memoryStorage(), key: 'q', timers, onStatus: (s) => statuses.push(s.state) });
  queue.attach(endpoint, -1);
  queue.push('event', { name: 'a' });
  for (let i = 0; i < 50 && queue.flushing; i++) await settle();
  await queue.flushing;
  assert.equal(queue.gaveUp, true);
  assert.equal(statuses.at(-1), 'error');
  assert.equal(timers.due.length, 0, 'no retry scheduled');
  assert.ok(calls <= 2 * MAX_CONFLICTS, `bounded: ${calls} requests`);
  const before = calls;
  queue.push('event', { name: 'b' });
  queue.beacon();
  await settle();
  assert.equal(await queue.flush(), false);
  assert.equal(calls, before, 'nothing more is sent after giving up (the download fallback takes over)');
  assert.ok(queue.all().filter((r) => r.data.name === 'seq_conflict').length >= 1, 'the conflicts are in the download log');
  assert.ok(queue.all().some((r) => r.data.name === 'a') && queue.all().some((r) => r.data.name === 'b'), 'nothing lost from the log');
});

// ---- URL switches ----------------------------------------------------------------------------
import { buildRedirect, identify, parseParams, redirectProblem, resolveSimulate, resolveSpeed, studyPath } from '../../web/app/params.js';
import { parentFields } from '../../web/app/parent-fields.js';

test('?speed= applies only with simulate=1 or allow_speed; otherwise ignored and reported', () => {
  assert.deepEqual(resolveSpeed(parseParams('?speed=50&simulate=1'), {}), { speed: 50, ignored: null });
  assert.deepEqual(resolveSpeed(parseParams('?speed=50'), {}), { speed: 1, ignored: '50' });
  assert.deepEqual(resolveSpeed(parseParams('?speed=50'), { allow_speed: true }), { speed: 50, ignored: null });
  assert.deepEqual(resolveSpeed(parseParams('?PROLIFIC_PID=x'), {}), { speed: 1, ignored: null });
  assert.deepEqual(resolveSpeed(parseParams('?speed=50&simulate=0'), { allow_speed: false }), { speed: 1, ignored: '50' });
});

test('?simulate=1 applies only with allow_simulation; otherwise ignored and reported, and its speed too', () => {
  assert.deepEqual(resolveSimulate(parseParams('?simulate=1'), {}), { simulate: false, ignored: '1' });
  assert.deepEqual(resolveSimulate(parseParams('?simulate=1'), { allow_simulation: 'yes' }), { simulate: false, ignored: '1' });
  assert.deepEqual(resolveSimulate(parseParams('?simulate=1'), { allow_simulation: true }), { simulate: true, ignored: null });
  assert.deepEqual(resolveSimulate(parseParams('?PROLIFIC_PID=x'), { allow_simulation: true }), { simulate: false, ignored: null });
  const p = parseParams('?simulate=1&speed=50');
  assert.deepEqual(resolveSpeed({ ...p, simulate: resolveSimulate(p, {}).simulate }, {}), { speed: 1, ignored: '50' });
});

test('the collector adapter keeps the session token: header on requests, body field on beacons, resume on start', async () => {
  const seen = [];
  const fetchImpl = async (url, init) => {
    seen.push({ url, headers: init.headers, body: JSON.parse(init.body) });
    if (/sessions$/.test(url)) return { ok: true, status: 200, json: async () => ({ session_id: 'old', resumed: true, attempt: 0, acked_through: 4, next_seq: 5 }) };
    return { ok: true, status: 200, json: async () => ({ acked_through: 4, completed: true, completion_code: 'C' }) };
  };
  const endpoint = collectorEndpoint({}, { fetchImpl });
  const started = await endpoint.start({ studyId: 'x', participant: { platform: 'p', id: '1' }, resume: { sessionId: 'old', sessionToken: 'kept' } });
  assert.deepEqual(seen[0].body.resume, { session_id: 'old', session_token: 'kept' });
  assert.equal(started.sessionToken, 'kept', 'a resumed session keeps the token this browser has');
  await endpoint.send([{ seq: 5, kind: 'event', data: { name: 'a' } }]);
  await endpoint.complete();
  assert.deepEqual(seen.slice(1).map((r) => r.headers.authorization), ['Bearer kept', 'Bearer kept']);
  assert.equal(JSON.parse(beaconBody([{ seq: 5 }], BEACON_MAX_BYTES, 'kept')).session_token, 'kept');
  const big = Array.from({ length: 100 }, (_, i) => ({ seq: i, pad: 'x'.repeat(1000) }));
  assert.ok(new TextEncoder().encode(beaconBody(big, 20000, 'k'.repeat(64))).length <= 20000, 'the token counts toward the cap');
});

test('?study= accepts only a relative path under studies/', () => {
  assert.deepEqual(studyPath(null), { url: 'studies/default.json', problem: null });
  for (const ok of ['studies/mine.json', 'studies/pilot/v2.json', 'studies/a-b_c.1.json']) assert.equal(studyPath(ok).url, ok, ok);
  for (const bad of ['https://evil.example/c.json', '//evil.example/c.json', 'studies/../secret.json', '../studies/x.json',
    'studies//x.json', '/studies/x.json', 'studies/%2e%2e/x.json', 'studies/.hidden', 'javascript:alert(1)', 'data:application/json,{}',
    'studies\\..\\x.json', 'other/x.json', 'studies/', 'studies/x.json?y=1', 'studies/x.json#a']) {
    const r = studyPath(bad);
    assert.equal(r.url, null, bad);
    assert.equal(r.problem.field, 'study', bad);
  }
  assert.equal(parseParams('?study=https%3A%2F%2Fevil.example%2Fc.json').studyProblem.field, 'study');
});

test('the survey platforms\' ids name the participant; the recruitment platform\'s id comes first', () => {
  const who = (search) => identify(parseParams(search).platformIds, null, () => 'anon-x');
  assert.deepEqual(who('?ls_token=tok1&ls_savedid=55'), { platform: 'limesurvey', id: 'tok1' });
  assert.deepEqual(who('?ls_savedid=55&ls_sid=111111'), { platform: 'limesurvey', id: '55' }, 'a survey without a participant list: the response id');
  assert.deepEqual(who('?sosci_case=c4se&sosci_ref=panel-7'), { platform: 'sosci', id: 'c4se' });
  assert.deepEqual(who('?redcap_record=17'), { platform: 'redcap', id: '17' });
  assert.deepEqual(who('?PROLIFIC_PID=p9&sosci_case=c4se'), { platform: 'prolific', id: 'p9' }, 'Prolific through SoSci: Prolific pays');
  assert.deepEqual(who('?participant=L1&redcap_record=17'), { platform: 'redcap', id: '17' }, 'the platform\'s own id before the generic one');
  assert.deepEqual(who('?lang=en'), { platform: 'anonymous', id: 'anon-x' });
  assert.deepEqual(parseParams('?sosci_case=c4se&sosci_ref=panel-7').platformIds, { sosci_case: 'c4se', sosci_ref: 'panel-7' }, 'both recorded');
});

test('a hostile platform id (too long, control characters) is refused by name, never cut to fit', () => {
  const long = parseParams(`?ls_token=${'x'.repeat(257)}`);
  assert.deepEqual(long.platformIds, {}, 'not used at all');
  assert.equal(long.platformProblems[0].field, 'ls_token');
  assert.match(long.platformProblems[0].reason, /257 characters long; a platform id may have at most 256/);
  assert.deepEqual(parseParams(`?ls_token=${'x'.repeat(256)}`).platformIds.ls_token.length, 256, '256 is allowed');
  assert.deepEqual(parseParams(`?PROLIFIC_PID=${'é'.repeat(256)}`).platformProblems, [], 'characters, not bytes, are counted');
  for (const bad of ['a%0Ab', 'a%09b', 'a%00b', 'a%7Fb', 'a%C2%85b']) {
    const p = parseParams(`?redcap_record=${bad}`);
    assert.equal(p.platformProblems[0]?.field, 'redcap_record', bad);
    assert.match(p.platformProblems[0].reason, /control character/, bad);
  }
  assert.deepEqual(parseParams('?PROLIFIC_PID=a%0Ab&sosci_case=ok').platformIds, { sosci_case: 'ok' });
});

test('the completion redirect: placeholders URL-encoded; a handed-over link back only at completion.redirect_origin', () => {
  const all = (search) => parseParams(search).all;
  assert.equal(buildRedirect('https://ls.example/index.php/222222?token={ls_token}&lang={lang}&trustaware_code={code}', all('?ls_token=a b&lang=de'), 'C&1'),
    'https://ls.example/index.php/222222?token=a%20b&lang=de&trustaware_code=C%261');
  const redcap = 'https://redcap.example.edu';
  const template = '{redcap_return}&trustaware_code={code}';
  for (const [link, ok] of [[`${redcap}/surveys/?s=RET17`, true], [`${redcap}/surveys/?sq=Q17`, true],
    ['https://evil.example/surveys/?s=RET17', false], [`${redcap}.evil.example/surveys/?s=1`, false], ['javascript:alert(1)', false],
    ['/surveys/?s=RET17', false], [null, false]]) {
    const params = link === null ? {} : { redcap_return: link };
    assert.equal(buildRedirect(template, params, 'C1', redcap), ok ? `${link}&trustaware_code=C1` : '', String(link));
    assert.equal(redirectProblem(template, params, redcap)?.field, ok ? undefined : 'completion.redirect_url', String(link));
  }
  // REDCap pipes the link as it is, not URL-encoded: the page's address still yields it whole.
  assert.equal(buildRedirect(template, all(`?redcap_record=17&redcap_return=${redcap}/surveys/?s=RET17`), 'C1', redcap), `${redcap}/surveys/?s=RET17&trustaware_code=C1`);
  assert.match(redirectProblem(template, { redcap_return: 'https://evil.example/x' }, redcap).reason, /must be a link at https:\/\/redcap\.example\.edu .*got one at https:\/\/evil\.example/);
  assert.equal(buildRedirect('{code}', {}, 'C1'), 'C1', '{code} first is not a handed-over link');
});

// The kinds of this test's records (the page passes the engine's list, recordKinds()).
const KINDS = ['session_meta', 'trial', 'mission_summary'];

test('parent fields: each within the limit, a field over it left out and named, never cut; the summary holds the missions', () => {
  const records = [
    { seq: 0, kind: 'session_meta', data: { a: 1 } },
    ...Array.from({ length: 40 }, (_, i) => ({ seq: i + 1, kind: 'trial', data: { site: i, pad: 'x'.repeat(50) } })),
    { seq: 41, kind: 'mission_summary', data: { mission: 0, performance: 61.5 } },
  ];
  const f = parentFields({ records, sessionId: 's1', code: 'C1', fullData: 'here', withRecords: true, kinds: KINDS, limit: 1000 });
  assert.equal(f.trustaware_over_limit, 'trustaware_trial');
  assert.equal('trustaware_trial' in f, false);
  assert.deepEqual(JSON.parse(f.trustaware_mission_summary), [records[41]]);
  assert.deepEqual(JSON.parse(f.trustaware_summary), { session_id: 's1', completion_code: 'C1', records: 42, full_data: 'here', missions: [{ mission: 0, performance: 61.5 }] });
  const exact = JSON.stringify(records.filter((r) => r.kind === 'trial')).length;
  assert.equal(parentFields({ records, sessionId: 's1', code: 'C1', fullData: 'here', withRecords: true, kinds: KINDS, limit: exact }).trustaware_over_limit, '', 'a field exactly at the limit is sent');
  const collector = parentFields({ records, sessionId: 's1', code: null, fullData: 'the collector endpoint, session s1', withRecords: false, kinds: KINDS });
  assert.deepEqual(Object.keys(collector).sort(), ['trustaware_code', 'trustaware_over_limit', 'trustaware_session', 'trustaware_summary']);
  assert.equal(collector.trustaware_code, '');
  assert.equal(parentFields({ records, sessionId: 's1', code: 'C1', fullData: 'here', withRecords: false, kinds: KINDS, limit: 20 }).trustaware_over_limit, 'trustaware_summary', 'even the summary is flagged, not cut');
});

// ---- config validation -----------------------------------------------------------------------
import { readFileSync } from 'node:fs';
import { validateConfig } from '../../web/app/config.js';
import init, { Study, SimulatedHuman, studyDesign } from '../../web/pkg/trustaware.js';

// The missions, practice and agent are checked by the wasm Study (validateConfig takes it).
await init({ module_or_path: readFileSync(new URL('../../web/pkg/trustaware_bg.wasm', import.meta.url)) });
const WASM = { Study, design: studyDesign() };
const DEFAULT = JSON.parse(readFileSync(new URL('../../web/studies/default.json', import.meta.url), 'utf8'));
const check = (c) => validateConfig(c, WASM);
const fieldsOf = (c) => check(c).map((p) => p.field);
/** The {field, reason} the wasm Study throws for `settings`, or null when it accepts them. */
const studyProblem = (c) => {
  try { new Study({ mission: c.mission, practice: c.practice, agent: c.agent }).free(); return null; } catch (e) { return { field: e.field, reason: e.reason }; }
};

test('unknown keys are reported in every config object, with their path', () => {
  assert.deepEqual(check(DEFAULT), [], 'the default config is valid');
  const c = structuredClone(DEFAULT);
  c.titel = 'typo';
  c.endpoint.urll = '';
  c.completion.cod = 'X';
  c.consent.agree = 'Yes';
  c.conditions.order = 'x';
  c.preference.label = 'x';
  c.trust_rating.lefft_label = 'x';
  c.debrief.text = 'x';
  c.saving.after = 3;
  c.min_screen.w = 3;
  c.instructions.body = 'x';
  c.demographics.itmes = [];
  c.demographics.scale = { labels: ['a', 'b'], colour: 'red' };
  c.pre_questionnaires[0].items[0].txt = 'x';
  c.demographics.items[1].options[0].labell = 'x';
  const problems = check(c);
  for (const f of ['titel', 'endpoint.urll', 'completion.cod', 'consent.agree', 'conditions.order', 'preference.label', 'trust_rating.lefft_label', 'debrief.text', 'saving.after', 'min_screen.w',
    'instructions.body', 'demographics.itmes', 'demographics.scale.colour', 'pre_questionnaires[0].items[0].txt', 'demographics.items[1].options[0].labell']) {
    const p = problems.find((x) => x.field === f);
    assert.ok(p, `${f} reported: ${JSON.stringify(problems)}`);
    assert.equal(p.reason, 'unknown field');
  }
  // The missions, practice and agent are one check, the wasm Study's, which reports the first
  // problem it meets: each misspelt key on its own.
  for (const [obj, patch, f] of [['mission', { num_site: 3 }, 'mission.num_site'], ['agent', { kapa: 0.3 }, 'agent.kapa'],
    ['agent', { costs: { health: 5, time: 15, money: 1 } }, 'agent.costs.money'], ['practice', { sites: 2 }, 'practice.sites']]) {
    const x = structuredClone(DEFAULT);
    Object.assign(x[obj], patch);
    assert.deepEqual(check(x), [{ field: f, reason: 'unknown field' }], f);
  }
  const d = structuredClone(DEFAULT);
  d.agent.num_sites = 10;
  assert.ok(fieldsOf(d).includes('agent.num_sites'), 'a field the page sets is refused in agent');
  const e = structuredClone(DEFAULT);
  e.endpoint = { type: 'datapipe', experiment_id: 'x', url: 'https://x' };
  assert.deepEqual(fieldsOf(e), ['endpoint.url'], 'endpoint keys depend on its type');
});

test('the form fields: page sizes, "other" options and attention checks are checked, each naming its field', () => {
  const example = JSON.parse(readFileSync(new URL('../../web/examples/questionnaire-forms.json', import.meta.url), 'utf8'));
  const ok = structuredClone(DEFAULT);
  ok.pre_questionnaires.push(example);
  ok.questionnaire_page_size = 10;
  assert.deepEqual(check(ok), [], 'the example questionnaire (web/examples/questionnaire-forms.json) is valid');
  const at = 'pre_questionnaires[3]';
  const problems = (patch) => {
    const c = structuredClone(ok);
    patch(c, c.pre_questionnaires[3]);
    return check(c);
  };
  const cases = [
    [(c) => { c.questionnaire_page_size = 0; }, 'questionnaire_page_size', /from 1 to 500/],
    [(c) => { c.questionnaire_page_size = 2.5; }, 'questionnaire_page_size', /whole number/],
    [(c, q) => { q.page_size = 'two'; }, `${at}.page_size`, /must be a number/],
    [(c, q) => { q.items[2].options[0].other = 'yes'; }, `${at}.items[2].options[0].other`, /true or false/],
    [(c, q) => { q.items[2].options[0].other = true; }, `${at}.items[2].options[3].other`, /only one option/],
    [(c, q) => { q.items[2].options[3].others = true; }, `${at}.items[2].options[3].others`, /unknown field/],
    [(c, q) => { q.items[1].attention = { expected: 6 }; }, `${at}.items[1].attention.expected`, /1 to 5, got 6/],
    [(c, q) => { q.items[1].attention = { expected: 'Disagree' }; }, `${at}.items[1].attention.expected`, /points/],
    [(c, q) => { q.items[1].attention = 2; }, `${at}.items[1].attention`, /\{expected\}/],
    [(c, q) => { q.items[1].attention = { expected: 2, points: 1 }; }, `${at}.items[1].attention.points`, /unknown field/],
    [(c, q) => { q.items[1].required = false; }, `${at}.items[1].required`, /must be required/],
    [(c, q) => { q.items[2].attention = { expected: 'phone' }; }, `${at}.items[2].attention.expected`, /"laptop", "desktop", "tablet", "other"/],
    [(c, q) => { q.items[4].attention = { expected: 50 }; }, `${at}.items[4].attention`, /only likert and choice/],
    [(c, q) => { q.scale.attention = { expected: 2 }; }, `${at}.scale.attention`, /unknown field/],
    [(c, q) => { q.items[3].step = 0; }, `${at}.items[3].step`, /above 0/],
    [(c, q) => { q.items[3].min = 120; }, `${at}.items[3].max`, /not be below min/],
  ];
  for (const [patch, field, reason] of cases) {
    const got = problems(patch);
    const p = got.find((x) => x.field === field);
    assert.ok(p, `${field} reported: ${JSON.stringify(got)}`);
    assert.match(p.reason, reason, field);
  }
});

test('endpoint.url must be http(s); postMessage origins must be named, never "*"', () => {
  for (const [url, ok] of [['', true], ['https://collector.example.org', true], ['http://127.0.0.1:8080', true],
    ['javascript:alert(1)', false], ['ftp://x.example', false], ['//evil.example', false], ['data:text/plain,x', false], ['collector', false]]) {
    const c = structuredClone(DEFAULT);
    c.endpoint.url = url;
    assert.equal(fieldsOf(c).includes('endpoint.url'), !ok, url);
  }
  for (const [origin, ok] of [['https://yourschool.qualtrics.com', true], ['http://127.0.0.1:9000', true], ['*', false],
    ['', false], ['https://x.qualtrics.com/path', false], [undefined, false]]) {
    const c = structuredClone(DEFAULT);
    c.endpoint = { type: 'postmessage', target_origin: origin };
    assert.equal(fieldsOf(c).includes('endpoint.target_origin'), !ok, String(origin));
  }
  const star = structuredClone(DEFAULT);
  star.endpoint = { type: 'postmessage', target_origin: '*' };
  assert.match(check(star)[0].reason, /not "\*"/);
  const parent = structuredClone(DEFAULT);
  parent.completion.parent_origin = '*';
  assert.deepEqual(fieldsOf(parent), ['completion.parent_origin']);
});

test('completion: a redirect that starts with a handed-over link needs redirect_origin; parent_field_chars is a whole number', () => {
  const with_ = (completion) => { const c = structuredClone(DEFAULT); Object.assign(c.completion, completion); return fieldsOf(c); };
  assert.deepEqual(with_({ redirect_url: '{redcap_return}&trustaware_code={code}', redirect_origin: 'https://redcap.example.edu' }), []);
  assert.deepEqual(with_({ redirect_url: '{redcap_return}&trustaware_code={code}' }), ['completion.redirect_origin']);
  assert.deepEqual(with_({ redirect_url: '{redcap_return}', redirect_origin: 'https://redcap.example.edu/surveys' }), ['completion.redirect_origin']);
  assert.deepEqual(with_({ redirect_url: '{redcap_return}', redirect_origin: '*' }), ['completion.redirect_origin']);
  assert.deepEqual(with_({ redirect_url: 'https://ls.example/index.php/2?token={ls_token}', redirect_origin: 'https://ls.example' }), ['completion.redirect_origin'], 'only for a handed-over link');
  assert.deepEqual(with_({ redirect_url: '{code}' }), ['completion.redirect_url'], '{code} is not a link');
  assert.deepEqual(with_({ parent_field_chars: 15000 }), []);
  for (const bad of [499, 600.5, '15000', 2e6]) assert.deepEqual(with_({ parent_field_chars: bad }), ['completion.parent_field_chars'], String(bad));
});

test('every AgentConfig field is passed to the agent, and its errors name agent.<field>', () => {
  const c = structuredClone(DEFAULT);
  const given = {
    initial_trust: { alpha0: 20, beta0: 10, ws: 5, wf: 7 },
    fit_bounds: { alpha0: [1, 200], beta0: [1, 200], ws: [1, 100], wf: [1, 100] },
    fit_options: { max_iterations: 7, gradient_tolerance: 1e-5 },
    health_weight_prior: Array(21).fill(1 / 21),
  };
  Object.assign(c.agent, given);
  assert.deepEqual(check(c), []);
  assert.equal(studyProblem(c), null);
  // The agent of every mission the study makes uses them: its config holds each agent field
  // given (the costs too), and the strategy and mission length the study sets.
  const study = new Study({ mission: c.mission, practice: c.practice, agent: c.agent });
  for (const strategy of DEFAULT.conditions.strategies) {
    const engine = study.mission(0, strategy, 11);
    const cfg = engine.agentConfig();
    for (const [k, v] of Object.entries(c.agent)) if (v !== null && v !== undefined) assert.deepEqual(cfg[k], v, `${strategy}: ${k} passed through`);
    assert.equal(cfg.strategy, strategy);
    assert.equal(cfg.num_sites, c.mission.num_sites);
    engine.free();
  }
  study.free();
  const bad = (patch) => { const x = structuredClone(DEFAULT); Object.assign(x.agent, patch); return [studyProblem(x), check(x)]; };
  const expect = (patch, field, reason) => {
    const [thrown, problems] = bad(patch);
    assert.ok(thrown, `${JSON.stringify(patch)} refused by the Study`);
    assert.equal(thrown.field, field, JSON.stringify(patch));
    if (reason) assert.match(thrown.reason, reason);
    assert.deepEqual(problems, [thrown], 'validateConfig reports what the Study threw');
  };
  expect({ grid_step: 0.07 }, 'agent.grid_step', /divide 1/);
  expect({ health_weight_prior: [1, 2] }, 'agent.health_weight_prior');
  expect({ fit_options: { max_iterations: 7 } }, 'agent.fit_options');
  expect({ fit_options: { max_iterations: 7, gradient_tolerance: 1e-5, speed: 2 } }, 'agent.fit_options.speed', /unknown field/);
  const [fb] = bad({ fit_bounds: { alpha0: [5, 1], beta0: [1, 2], ws: [1, 2], wf: [1, 2] } });
  assert.equal(fb.field.split('.').slice(0, 2).join('.'), 'agent.fit_bounds');
});

// ---- storage fallback ------------------------------------------------------------------------
import { SafeStorage } from '../../web/app/storage.js';

test('storage: localStorage refused (or failing later) falls back to memory, once reported', () => {
  const reasons = [];
  const blocked = new SafeStorage(() => { throw Object.assign(new Error('The operation is insecure.'), { name: 'SecurityError' }); }, (r) => reasons.push(r));
  assert.equal(blocked.persistent, false);
  assert.deepEqual(reasons, ['SecurityError: The operation is insecure.']);
  blocked.setItem('a', 1);
  assert.equal(blocked.getItem('a'), '1');
  assert.equal(blocked.getItem('b'), null);
  // A working storage whose quota runs out mid-study: the write is kept in memory.
  const local = memoryStorage();
  let full = false;
  const quota = { getItem: local.getItem, removeItem: local.removeItem, setItem: (k, v) => { if (full) throw Object.assign(new Error('quota'), { name: 'QuotaExceededError' }); local.setItem(k, v); } };
  const later = [];
  const s = new SafeStorage(() => quota, (r) => later.push(r));
  assert.equal(s.persistent, true);
  s.setItem('q', 'one');
  full = true;
  s.setItem('q', 'two');
  s.setItem('r', 'x');
  assert.equal(s.getItem('q'), 'two');
  assert.equal(s.persistent, false);
  assert.equal(later.length, 1, 'reported once');
  // A queue over it keeps working.
  const queue = new RecordQueue({ storage: blocked, key: 'q', timers: manualTimers() });
  queue.push('event', { name: 'x' });
  assert.equal(new RecordQueue({ storage: blocked, key: 'q', timers: manualTimers() }).pending, 1);
});

// ---- the simulated participant ---------------------------------------------------------------
import { personSeed } from '../../web/app/simulate.js';

test('the simulated participant is one person of its seed: theta and w_h in every mission, a fresh trust per mission', () => {
  // The seed is kept: a reload is the same person.
  const kept = new Map();
  const storage = { getItem: (k) => kept.get(k) ?? null, setItem: (k, v) => kept.set(k, v) };
  assert.equal(personSeed(storage, 'k:sim', 7), 7);
  assert.equal(personSeed(storage, 'k:sim', 8), 7, 'the stored seed, not the fresh one');
  const c = DEFAULT;
  const study = new Study({ mission: c.mission, practice: c.practice, agent: c.agent });
  const humans = ['practice', 0, 1, 2].map((slot) => {
    const h = new SimulatedHuman(study, 7, slot);
    const seen = { params: h.params(), w: h.healthWeight, trust: h.trust };
    for (let i = 0; i < 5; i++) h.experience(1, i % 2 === 0, 0.8); // trust moves within a mission
    return seen;
  });
  for (const h of humans.slice(1)) {
    assert.deepEqual(h.params, humans[0].params, 'the same theta in every mission');
    assert.equal(h.w, humans[0].w, 'the same w_h');
    assert.equal(h.trust, humans[0].trust, 'trust starts afresh each mission');
  }
  // The slider reports w_h within the noise (trustaware::sim::PREFERENCE_NOISE = 0.05, half a
  // slider step of rounding).
  for (const m of [0, 1, 2]) {
    const v = SimulatedHuman.reportedPreference(7, m) / 100;
    assert.ok(Math.abs(v - humans[0].w) <= 0.055, `${v} ~ ${humans[0].w}`);
  }
  assert.throws(() => new SimulatedHuman(study, 7, 3), /position 0, 1 or 2/);
});
