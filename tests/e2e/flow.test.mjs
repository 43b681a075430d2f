// StudyFlow (web/app/flow.js) against a fake UI, store, queue, endpoint and timers, in node: no
// browser. The flow drives the wasm Mission engine; these check that what it records is
// exactly the engine's, that a reload mid-mission continues at the same site, and that the
// mission clock running out ends a mission by the clock.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import init, { Mission, Study, fallbackOrder, randomSeed, studyDesign } from '../../web/pkg/trustaware.js';
import { StudyFlow } from '../../web/app/flow.js';
import { Stopwatch } from '../../web/app/timers.js';
import { validateConfig } from '../../web/app/config.js';
import { shortStudy } from './study-helpers.mjs';

await init({ module_or_path: readFileSync(new URL('../../web/pkg/trustaware_bg.wasm', import.meta.url)) });
const DEFAULT = JSON.parse(readFileSync(new URL('../../web/studies/default.json', import.meta.url), 'utf8'));
const design = studyDesign();

const ACTIONS = [1, 0, 0, 1];
const RATINGS = [70, 40, 55, 90];
const DECIDING_MS = [1500, 2500, 4000, 700];
const SLIDER = 60;

/** Timers whose clock moves only by hand; `after` callbacks wait for `fire()`. */
function fakeTimers() {
  const t = {
    speed: 1, t: 0, afters: new Set(),
    now: () => t.t, realNow: () => t.t,
    after(ms, fn) { const a = { at: t.t + ms, fn }; t.afters.add(a); return () => t.afters.delete(a); },
    every() { return () => {}; },
    // A sleep moves the clock (a search's playback waits until its time has passed).
    sleep(ms) { t.t += ms; return Promise.resolve(); },
    /** Runs every pending `after`, the clock moved to its time. */
    fire() { for (const a of [...t.afters]) { t.afters.delete(a); t.t = Math.max(t.t, a.at); a.fn(); } },
  };
  return t;
}

/**
 * A fake UI: sliders at SLIDER, questionnaires answered, the mission view recording its calls.
 * At each site `waitChoice()` moves the clock by the scripted deciding time and resolves with
 * the scripted action, unless `hang(mission, site)` says to never answer (a reload or the clock
 * comes first); then `onHang` is called.
 */
function fakeUi(timers, { hang = () => false, onHang = () => {} } = {}) {
  const calls = [];
  let n = 0; let current = null; let missionIndex = -1;
  const mission = {
    open: (o) => { calls.push(['open', o]); if (o.title !== 'Practice') missionIndex = Number(o.title.match(/Mission (\d)/)[1]) - 1; else missionIndex = 'practice'; },
    history: () => {}, hud: () => {}, setChoiceEnabled: () => {}, searching: () => {}, cancelChoice: () => calls.push(['cancelChoice']), ended: (t) => calls.push(['ended', t]),
    showSite: (o) => { current = o; calls.push(['showSite', { mission: missionIndex, ...o }]); },
    waitChoice: () => {
      if (hang(missionIndex, current.site)) { setImmediate(() => onHang(missionIndex, current.site)); return new Promise(() => {}); }
      const i = n++;
      timers.t += DECIDING_MS[i % DECIDING_MS.length];
      return Promise.resolve(ACTIONS[i % ACTIONS.length]);
    },
    feedback: (o) => { calls.push(['feedback', { mission: missionIndex, ...o }]); return Promise.resolve(RATINGS[(n - 1) % RATINGS.length]); },
  };
  const pages = [];
  let comprehensionCalls = 0;
  return {
    calls, pages, mission,
    // The comprehension check: option 0 of every open question, then option 1, ...
    comprehension: async (o) => {
      const k = comprehensionCalls++;
      pages.push('comprehension');
      const open = o.final ? [] : o.questions.filter((q) => !o.feedback[q.id]?.correct);
      return { answers: Object.fromEntries(open.map((q) => [q.id, q.options[k % q.options.length].value])), duration_ms: 5 };
    },
    missionSummary: async (o) => { pages.push(o.name); calls.push(['missionSummary', o]); },
    breakScreen: async () => { pages.push('break'); },
    breakLeft: () => {},
    consent: async () => true,
    page: async (o) => { pages.push(o.name); },
    message: (o) => pages.push(o.name),
    slider: async () => SLIDER,
    questionnaire: async (o) => ({ items: o.items.map((it) => ({ id: it.id, value: 1 })), duration_ms: 5 }),
    finishing: () => {}, finishingStatus: () => {}, downloadFallback: async () => {},
    completion: (o) => pages.push(`completion:${o.code}`), buildRedirect: () => null, redirect: () => {},
    studyCompleted: () => pages.push('completed'),
  };
}

function fakeQueue() {
  const records = [];
  return { records, pending: 0, push: (kind, data) => records.push({ kind, data: structuredClone(data) }), attach() {}, rebase() {}, all: () => records, flush: async () => true, failingFor: () => null, retryNow() {} };
}

const endpoint = {
  start: async () => ({ sessionId: 'sess-1', conditionOrder: 1, ackedThrough: -1, nextSeq: 0 }),
  resume() {}, complete: async () => ({ completionCode: 'FLOW-CODE' }), needsDownload: false,
};

function memoryStore(initial = null) {
  let saved = initial === null ? null : JSON.stringify(initial);
  return { load: () => (saved === null ? null : JSON.parse(saved)), save: (s) => { saved = JSON.stringify(s); }, get state() { return JSON.parse(saved); } };
}

function makeFlow(config, { ui, store, queue, timers }) {
  assert.deepEqual(validateConfig(config, { Study, design }), []);
  const study = new Study({ mission: config.mission, practice: config.practice, agent: config.agent });
  return new StudyFlow({
    config, ui, store, queue, endpoint, timers, Stopwatch,
    wasm: { study, Mission, randomSeed, fallbackOrder, design },
    env: { participant: { platform: 'prolific', id: 'p1' }, platformIds: {}, simulated: false, speed: 1, configHash: 'h', appVersion: 't', client: { user_agent: 'node', width: 1, height: 1 }, makeSessionId: () => 'x', notices: [] },
  });
}

/** The missions driven directly through a wasm Mission with the flow's script: its records. */
function direct(config, order) {
  const study = new Study({ mission: config.mission, practice: config.practice, agent: config.agent });
  let n = 0;
  // The practice (played first) consumes the first script entries.
  const play = (engine) => {
    const trials = [];
    while (engine.view().phase !== 'ended') {
      const v = engine.decide();
      if (v.phase === 'ended') break;
      const i = n++;
      const ms = DECIDING_MS[i % DECIDING_MS.length];
      const after = engine.choose(ACTIONS[i % ACTIONS.length], ms, ms);
      if (after.phase === 'ended') break;
      trials.push(engine.rate(RATINGS[i % RATINGS.length] / 100));
    }
    return trials;
  };
  const practice = study.mission('practice', config.practice.strategy, config.practice.seed);
  practice.begin(undefined, undefined);
  play(practice);
  const out = [];
  for (let m = 0; m < 3; m++) {
    const engine = study.mission(m, order[m], study.seed(m, 0));
    engine.begin(SLIDER / 100, SLIDER / 100);
    const trials = play(engine);
    out.push({ trials, summary: engine.summary() });
  }
  return out;
}

const ofKind = (records, kind) => records.filter((r) => r.kind === kind).map((r) => r.data);

test('the records a short study pushes are exactly the engine\'s', async () => {
  const config = shortStudy(DEFAULT);
  const timers = fakeTimers(); const queue = fakeQueue(); const store = memoryStore();
  const ui = fakeUi(timers);
  await makeFlow(config, { ui, store, queue, timers }).run();
  assert.ok(ui.pages.includes('completion:FLOW-CODE'), 'the study completed');
  const order = design.latin_square[1];
  assert.deepEqual(ofKind(queue.records, 'session_meta')[0].condition_order, order, 'the endpoint\'s Latin-square row');
  const trials = ofKind(queue.records, 'trial');
  assert.equal(trials.length, 3 * config.mission.num_sites);
  const expected = direct(config, order);
  for (let m = 0; m < 3; m++) {
    const t = trials.filter((x) => x.mission === m);
    assert.deepEqual(t.map((x) => x.site), [0, 1, 2], `mission ${m}: sites in order`);
    assert.ok(t.every((x) => x.strategy === order[m]));
    for (let i = 1; i < t.length; i++) {
      assert.equal(t[i].health_before, t[i - 1].health_after, 'health carries over');
      assert.equal(t[i].time_before_s, t[i - 1].time_after_s + DECIDING_MS[(3 * m + i + config.practice.num_sites) % DECIDING_MS.length] / 1000, 'the clock carries over plus the deciding time');
    }
    assert.deepEqual(t, expected[m].trials, `mission ${m}: the trials a directly driven Mission makes`);
  }
  const summaries = ofKind(queue.records, 'mission_summary');
  assert.deepEqual(summaries, expected.map((e) => e.summary), 'mission summaries equal the engine\'s');
  assert.equal(ofKind(queue.records, 'event').filter((e) => e.name === 'practice_trial').length, config.practice.num_sites);
  // The comprehension check (option 0 everywhere, then option 1: right in two attempts), the
  // practice's and each mission's summary screen (the engine's numbers), two breaks.
  const attempts = ofKind(queue.records, 'event').filter((e) => e.name === 'comprehension_attempt');
  assert.deepEqual(attempts.map((a) => [a.attempt, a.answers.length, a.all_correct]), [[1, 3, false], [2, 2, true]]);
  assert.deepEqual(ui.pages.filter((p) => ['comprehension', 'practice-done', 'mission-summary', 'break'].includes(p)),
    ['comprehension', 'comprehension', 'practice-done', 'mission-summary', 'break', 'mission-summary', 'break', 'mission-summary']);
  const shown = ui.calls.filter(([k, o]) => k === 'missionSummary' && o.name === 'mission-summary').map(([, o]) => o.stats);
  shown.forEach((st, m) => {
    assert.equal(st.sitesSearched, summaries[m].sites);
    assert.equal(st.health, summaries[m].health_left_pct * summaries[m].initial_health / 100);
    assert.equal(st.performance, Math.round(summaries[m].performance));
  });
  assert.equal(ofKind(queue.records, 'session_meta')[0].hidden_tab, 'pause');
});

test('a reload mid-mission continues with the same site', async () => {
  const config = shortStudy(DEFAULT);
  const timers = fakeTimers(); const queue = fakeQueue(); const store = memoryStore();
  let hung;
  const hungAt = new Promise((resolve) => { hung = resolve; });
  const first = fakeUi(timers, { hang: (m, site) => m === 1 && site === 1, onHang: () => hung() });
  makeFlow(config, { ui: first, store, queue, timers }).run(); // never finishes: the page is reloaded
  await hungAt;
  const shown = first.calls.filter(([k]) => k === 'showSite').at(-1)[1];
  assert.deepEqual([shown.mission, shown.site], [1, 1]);
  const pushedBefore = queue.records.length;
  // The reload: a new flow from the saved state, a fresh UI.
  const ui = fakeUi(timers);
  const store2 = memoryStore(store.state);
  await makeFlow(config, { ui, store: store2, queue, timers }).run();
  const again = ui.calls.find(([k]) => k === 'showSite')[1];
  assert.equal(again.mission, 1);
  assert.equal(again.site, 1, 'the same site again');
  assert.equal(again.reading, shown.reading);
  assert.equal(again.recommendation, shown.recommendation);
  assert.ok(ui.pages.includes('completion:FLOW-CODE'));
  const trials = ofKind(queue.records, 'trial');
  for (let m = 0; m < 3; m++) assert.deepEqual(trials.filter((t) => t.mission === m).map((t) => t.site), [0, 1, 2], `mission ${m}: each site once`);
  assert.ok(queue.records.length > pushedBefore);
});

test('the clock running out while deciding ends the mission by the clock', async () => {
  const config = shortStudy(DEFAULT);
  // One search (20 s, 35 s with the RARV) and its decision fit; the second site's decision runs
  // the 50 s clock out.
  config.mission.time_limit_s = 50;
  const timers = fakeTimers(); const queue = fakeQueue(); const store = memoryStore();
  const ui = fakeUi(timers, { hang: (m, site) => m !== 'practice' && site === 1, onHang: () => timers.fire() });
  await makeFlow(config, { ui, store, queue, timers }).run();
  assert.ok(ui.pages.includes('completion:FLOW-CODE'), 'the study went on to completion');
  assert.equal(ui.pages.filter((p) => p === 'timeout').length, 3, 'the time-up page once per mission');
  assert.equal(ui.calls.filter(([k]) => k === 'cancelChoice').length, 3);
  const summaries = ofKind(queue.records, 'mission_summary');
  assert.equal(summaries.length, 3);
  for (const s of summaries) assert.equal(s.ended_by, 'clock', `mission ${s.mission} ended by the clock`);
  const trials = ofKind(queue.records, 'trial');
  for (let m = 0; m < 3; m++) assert.deepEqual(trials.filter((t) => t.mission === m).map((t) => t.site), [0], `mission ${m}: only site 0 played`);
});

test('mission.hidden_tab pause: a hidden page holds a search\'s playback until it is shown again', async () => {
  const config = shortStudy(DEFAULT);
  const timers = fakeTimers(); const queue = fakeQueue(); const store = memoryStore();
  const ui = fakeUi(timers);
  // The page is hidden as the first search of mission 1 starts, and shown as the playback
  // begins its fifth 100 ms wait: four waits (400 ms of the fake clock) passed hidden.
  let hidden = false; let listener = null; let searches = 0; let sleepsHidden = 0;
  ui.visibility = { hidden: () => hidden, onChange: (fn) => { listener = fn; return () => { listener = null; }; } };
  const searching = ui.mission.searching;
  let searchedAt = null; let ratedAt = null;
  ui.mission.searching = (o) => { if (searches++ === config.practice.num_sites) { hidden = true; searchedAt = timers.t; } return searching(o); };
  const feedback = ui.mission.feedback;
  ui.mission.feedback = (o) => { if (searchedAt !== null && ratedAt === null) ratedAt = timers.t; return feedback(o); };
  const sleep = timers.sleep;
  timers.sleep = (ms) => {
    if (hidden && ++sleepsHidden === 5) { hidden = false; listener?.(false); }
    return sleep(ms);
  };
  await makeFlow(config, { ui, store, queue, timers }).run();
  assert.ok(ui.pages.includes('completion:FLOW-CODE'));
  const paused = ofKind(queue.records, 'event').filter((e) => e.name === 'clock_paused');
  assert.deepEqual(paused, [{ name: 'clock_paused', phase: 'searching', mission: 0, site: 0, paused_ms: 400 }]);
  // The playback (search_s * 1000 * search_playback fake ms) ran only while shown.
  const search = ofKind(queue.records, 'trial').find((t) => t.mission === 0 && t.site === 0);
  const playMs = (search.time_after_s - search.time_before_s) * 1000 * config.mission.search_playback;
  assert.equal(ratedAt - searchedAt, 400 + playMs, 'the feedback came after the hidden stretch plus the whole playback');
  // The records are the engine's as ever: the playback is display, the clock was charged at the choice.
  assert.deepEqual(ofKind(queue.records, 'mission_summary'), direct(config, design.latin_square[1]).map((e) => e.summary));
});
