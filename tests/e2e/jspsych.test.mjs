// The jsPsych plugin (web/jspsych/plugin-trustaware-mission.js) and the example experiment
// (web/examples/jspsych/) against the real jsPsych 8 from the registry (scripts/package.json's
// dev dependencies): the example's CDN addresses are answered from scripts/node_modules, and
// any other address outside the test's server is refused and reported, so nothing is loaded
// from the network.
//
// (a) the example under jsPsych.simulate(timeline, 'visual') runs to the end and saves its data
//     with jsPsych's localSave; each mission row's `trials`, `mission_start` and summary fields
//     are checked field by field against the record types generated from the Rust records
//     (web/pkg/types.d.ts: TrialRecord, MissionStart, MissionSummary), and the records chain
//     (sites in order, health carried from one site to the next, the clock before a site the
//     previous one's end plus the response time); the mission screen inside jsPsych is
//     screenshotted (artifacts/jspsych-mission.png) and has no serious axe violation;
// (b) 'data-only' runs it too, with no screen, and the same person gives the same records as
//     the visual run (its response times, not the page's clock, are charged); and the paper's
//     study, which asks no rating before a mission;
// (c) the same simulated person plays the study page (?simulate=1&sim_seed=, through the real
//     collector, which assigns the first Latin-square row to the first session) and the
//     example (person=, row=0): the same trials, practice trials, mission starts, summaries and
//     who the person is;
// (d) bad parameters: the wasm Study's error naming the field, the same the study page's config
//     check gives, shown on the screen and rejecting jsPsych's run; and the plugin's own fields;
// (e) a participant (no simulation) plays a mission trial by keys and buttons: its data are the
//     choices and ratings given, the deciding time the page's clock.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import init, { Study, studyDesign } from '../../web/pkg/trustaware.js';
import { validateConfig } from '../../web/app/config.js';
import { ARTIFACTS, AXE_PATH, ROOT, WEB, launchBrowser, startStaticServer, tempDir } from './harness.mjs';
import { freePort, serverStudy, shortStudy, startCollectorAt, until, watchErrors } from './study-helpers.mjs';

await init({ module_or_path: readFileSync(join(WEB, 'pkg', 'trustaware_bg.wasm')) });
const DESIGN = studyDesign();
const PERSON = 7;
const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
/** The short study (3 sites a mission), the missions' seeds the person's own (no fixed seeds). */
const STUDY = (() => { const c = shortStudy(DEFAULT); c.mission.seeds = null; return c; })();

// ---- The record types, read from the declarations generated from the Rust records ----------

const TYPES = readFileSync(join(WEB, 'pkg', 'types.d.ts'), 'utf8').replace(/\/\*\*[\s\S]*?\*\//g, '');
/** The declaration `export type name = ...;` of types.d.ts, as text. */
function declaration(name) {
  const m = TYPES.match(new RegExp(`export type ${name} = ([\\s\\S]*?);\\n`));
  assert.ok(m, `types.d.ts declares ${name}`);
  return m[1].trim();
}
/** Splits `text` at top-level `sep` (outside <>, [], {}, ()). */
function splitTop(text, sep) {
  const out = []; let depth = 0; let cur = '';
  for (const ch of text) {
    if ('<[{('.includes(ch)) depth += 1;
    if ('>]})'.includes(ch)) depth -= 1;
    if (ch === sep && depth === 0) { out.push(cur.trim()); cur = ''; } else cur += ch;
  }
  if (cur.trim()) out.push(cur.trim());
  return out;
}
/** The fields of an object type `{ a: T, b: U, }` as [name, type text]. */
function fields(objectType) {
  return splitTop(objectType.slice(1, -1), ',').map((f) => { const i = f.indexOf(':'); return [f.slice(0, i).trim(), f.slice(i + 1).trim()]; });
}
/** Asserts `value` is of the TypeScript type `type` (as types.d.ts writes them), naming `path`. */
function check(value, type, path) {
  const alts = splitTop(type, '|');
  if (alts.length > 1) {
    const fails = alts.map((a) => { try { check(value, a, path); return null; } catch (e) { return e.message; } });
    assert.ok(fails.includes(null), `${path}: ${JSON.stringify(value)} is none of ${type} (${fails.join('; ')})`);
    return;
  }
  if (type === 'number') assert.equal(typeof value, 'number', `${path} is a number`);
  else if (type === 'boolean') assert.equal(typeof value, 'boolean', `${path} is a boolean`);
  else if (type === 'string') assert.equal(typeof value, 'string', `${path} is text`);
  else if (type === 'null') assert.equal(value, null, `${path} is null`);
  else if (/^-?\d/.test(type)) assert.equal(value, Number(type), `${path} is ${type}`);
  else if (type.startsWith('"')) assert.equal(value, JSON.parse(type), `${path} is ${type}`);
  else if (type.startsWith('Array<')) {
    assert.ok(Array.isArray(value), `${path} is a list`);
    value.forEach((v, i) => check(v, type.slice(6, -1), `${path}[${i}]`));
  } else if (type.startsWith('[')) {
    const items = splitTop(type.slice(1, -1), ',');
    assert.ok(Array.isArray(value) && value.length === items.length, `${path} is a ${items.length}-tuple`);
    items.forEach((t, i) => check(value[i], t, `${path}[${i}]`));
  } else if (type.startsWith('{')) {
    assert.ok(value !== null && typeof value === 'object', `${path} is an object`);
    const declared = fields(type);
    assert.deepEqual(Object.keys(value).sort(), declared.map(([k]) => k).sort(), `${path}: exactly the declared fields`);
    for (const [k, t] of declared) check(value[k], t, `${path}.${k}`);
  } else check(value, declaration(type), path);
}

// ---- The browser, the static site, the CDN answered from scripts/node_modules ---------------

let server; let browser;
before(async () => { server = await startStaticServer(WEB); browser = await launchBrowser(); });
after(async () => { await browser?.close(); await server?.close(); });

/**
 * A browser context whose unpkg addresses are served from scripts/node_modules, whose
 * `studies/jspsych-test.json` is `config`, and which refuses (and lists in `refused`) every
 * other address not on the loopback.
 */
async function newContext(config, allowed = server.url) {
  const context = await browser.newContext({ acceptDownloads: true, viewport: { width: 1280, height: 800 } });
  const refused = [];
  await context.route('**/*', (route) => {
    const url = new URL(route.request().url());
    if (url.hostname === 'unpkg.com') {
      const m = url.pathname.match(/^\/((?:@[^/]+\/)?[^@/]+)@[^/]+\/(.+)$/);
      const type = m[2].endsWith('.css') ? 'text/css' : 'text/javascript';
      return route.fulfill({ status: 200, contentType: type, body: readFileSync(join(ROOT, 'scripts', 'node_modules', m[1], m[2])) });
    }
    if (url.pathname.endsWith('/studies/jspsych-test.json')) return route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) });
    if (url.origin === new URL(allowed).origin) return route.continue();
    refused.push(url.href);
    return route.abort();
  });
  return { context, refused };
}

/** Runs the example in simulation `mode` for the person; returns its data rows, the saved file's rows and the screenshot taken at a site. */
async function runExample(mode, { config = STUDY, row = 0, speed = 20 } = {}) {
  const { context, refused } = await newContext(config);
  const page = await context.newPage();
  const errors = watchErrors(page);
  const download = page.waitForEvent('download', { timeout: 120000 });
  await page.goto(`${server.url}/examples/jspsych/?study=../../studies/jspsych-test.json&simulate=${mode}&person=${PERSON}&row=${row}&speed=${speed}`, { waitUntil: 'commit' });
  let shot = false;
  // The screenshot at a site's decision, watched for in the page at every frame: the decision
  // lasts the person's response time over `speed`, too short for this loop's polling under load.
  const atDecision = mode !== 'visual' ? Promise.resolve() : page.waitForFunction(
    () => document.querySelector('.jspsych-content[data-screen="mission"]')?.dataset.phase === 'decide',
    undefined, { polling: 'raf', timeout: 180000 },
  ).then(async () => { await page.screenshot({ path: join(ARTIFACTS, 'jspsych-mission.png') }); shot = true; }).catch(() => {});
  let a11y = null;
  // jsPsych's own screens after a mission: not marked as ours (they would take our styles).
  const marksOnJsPsychScreens = [];
  await until(async () => {
    const mark = mode === 'visual' && await page.evaluate(() => (document.querySelector('#jspsych-survey-likert-form') ? document.querySelector('.jspsych-content').dataset.screen ?? 'unmarked' : null));
    if (mark) marksOnJsPsychScreens.push(mark);
    // axe on the mission screen (ours, not jsPsych's screens), kept only if the screen was still
    // the same when it finished (the simulated person plays on meanwhile).
    if (mode === 'visual' && a11y === null) a11y = await missionA11y(page);
    return (await page.evaluate(() => document.documentElement.dataset.experiment)) !== undefined;
  }, { ms: 180000, every: 50, what: `the end of the ${mode} experiment` });
  await Promise.race([atDecision, new Promise((r) => { setTimeout(r, 2000); })]);
  assert.equal(await page.evaluate(() => document.documentElement.dataset.experiment), 'finished', await page.evaluate(() => document.querySelector('#experiment-error')?.textContent ?? ''));
  const rows = await page.evaluate(() => /** @type {any} */ (window).experiment.jsPsych.data.get().values());
  // What the plugin declares (its info.data), to check the rows against.
  const declared = await page.evaluate(async () => {
    const { data } = (await import('/jspsych/plugin-trustaware-mission.js')).default.info;
    return { fields: Object.keys(data), trial: Object.keys(data.trials.nested) };
  });
  const saved = JSON.parse(readFileSync(await (await download).path(), 'utf8'));
  await context.close();
  assert.deepEqual(errors, [], 'no page errors');
  assert.deepEqual(refused, [], 'nothing loaded from the network');
  if (mode === 'visual') {
    assert.ok(shot, 'a screenshot of the mission screen inside jsPsych');
    assert.ok(a11y, 'axe ran on a mission screen');
    assert.deepEqual(a11y, [], 'the mission screen inside jsPsych: no serious accessibility violation (axe)');
    assert.ok(marksOnJsPsychScreens.length > 0, 'a survey page seen');
    assert.deepEqual([...new Set(marksOnJsPsychScreens)], ['unmarked'], 'the survey pages carry no screen mark of the mission');
  }
  return { rows, saved, declared };
}

/**
 * The serious axe violations of the mission screen on `page` (`id: targets`), or null when no
 * mission screen is shown or it changed while axe ran.
 */
async function missionA11y(page) {
  const screen = () => page.evaluate(() => { const el = document.querySelector('.jspsych-content[data-screen="mission"]'); return el ? `${el.dataset.screenId}` : null; });
  const before = await screen();
  if (before === null) return null;
  if (!(await page.evaluate(() => 'axe' in window))) await page.addScriptTag({ path: AXE_PATH });
  const violations = await page.evaluate(async () => (await /** @type {any} */ (window).axe.run('.jspsych-content[data-screen="mission"]', { resultTypes: ['violations'] })).violations
    .filter((v) => v.impact === 'serious' || v.impact === 'critical').map((v) => `${v.id}: ${v.nodes.map((n) => n.target).join(' ')}`)).catch(() => null);
  return violations !== null && (await screen()) === before ? violations : null;
}

const missionRows = (rows) => rows.filter((r) => r.trial_type === 'trustaware-mission');
const SUMMARY_FIELDS = fields(declaration('MissionSummary')).map(([k]) => k);

/** The example's rows, checked: consent, practice and three missions of the Latin-square row, each against the record types. */
function checkExperiment(rows, config, row) {
  assert.equal(rows[0].trial_type, 'html-button-response');
  assert.equal(rows[0].response, 1, 'the simulated participant agreed');
  const missions = missionRows(rows);
  assert.deepEqual(missions.map((r) => r.slot), ['practice', 0, 1, 2]);
  assert.deepEqual(missions.slice(1).map((r) => r.strategy), DESIGN.latin_square[row], 'the counterbalanced order');
  for (const r of missions) {
    const practice = r.slot === 'practice';
    const n = practice ? config.practice.num_sites : config.mission.num_sites;
    assert.equal(r.trials.length, r.sites, 'a record for every site played');
    assert.ok(r.sites >= 1 && r.sites <= n);
    check(r.mission_start, 'MissionStart', `slot ${r.slot}: mission_start`);
    assert.equal(r.mission_start.seed, r.seed);
    assert.equal(r.mission_start.num_sites, n);
    const summary = Object.fromEntries(SUMMARY_FIELDS.map((k) => [k, r[k]]));
    // The practice belongs to no mission (null, as the study page records its sites).
    check({ ...summary, mission: practice ? 0 : summary.mission }, 'MissionSummary', `slot ${r.slot}: summary`);
    if (practice) assert.equal(r.mission, null);
    else {
      assert.equal(r.mission, r.slot);
      // The preference the slider before it gave, passed to the engine.
      const pref = rows.find((p) => p.trustaware === 'preference' && p.mission === r.slot);
      assert.equal(r.mission_start.reported_health_weight, pref.response / 100);
      assert.equal(r.reported_health_weight, pref.response / 100);
    }
    r.trials.forEach((t, i) => {
      check(practice ? { ...t, mission: 0 } : t, 'TrialRecord', `slot ${r.slot}: trials[${i}]`);
      assert.equal(t.mission, practice ? null : r.slot);
      assert.equal(t.strategy, r.strategy);
      assert.equal(t.site, i, 'the sites in order');
      assert.equal(t.followed, t.action === t.recommendation);
      assert.ok(Math.abs(t.trust_rating * 50 - Math.round(t.trust_rating * 50)) < 1e-9, 'a rating of the slider (step 2 of 100)');
      // The clock before a site is the previous site's end plus the deciding time, which under
      // simulation is the person's response time (to a float's rounding, 1e-9 s).
      const before = i > 0 ? r.trials[i - 1].time_after_s : 0;
      assert.ok(Math.abs(t.time_before_s - (before + t.response_time_ms / 1000)) < 1e-9, `the clock carried over at site ${i}`);
      if (i > 0) assert.equal(t.health_before, r.trials[i - 1].health_after, 'health carried over');
    });
  }
  // The questionnaires after each mission, from the config's items.
  for (let m = 0; m < 3; m++) {
    for (const q of config.post_mission_questionnaires) {
      const answered = rows.filter((r) => r.instrument === q.instrument && r.mission === m);
      const ids = answered.flatMap((r) => r.items ?? [r.item]);
      assert.deepEqual(ids, q.items.map((it) => it.id), `${q.instrument} after mission ${m}`);
    }
  }
}

let visual;
test('(a) the example experiment under jsPsych simulate("visual") runs to the end; its mission rows are our records', { timeout: 240000 }, async () => {
  visual = await runExample('visual');
  checkExperiment(visual.rows, STUDY, 0);
  assert.deepEqual(visual.saved, visual.rows, 'jsPsych\'s localSave wrote the rows');
  // The plugin's info.data declares exactly what its rows hold (besides jsPsych's own columns
  // and the example's addProperties), and its nested trial fields are TrialRecord's.
  const own = ['trial_type', 'trial_index', 'plugin_version', 'time_elapsed', 'study_id', 'latin_square_row'];
  for (const r of missionRows(visual.rows)) assert.deepEqual(Object.keys(r).filter((k) => !own.includes(k)).sort(), [...visual.declared.fields].sort());
  // jsPsych's plugin_version column is the build's version (crate/Cargo.toml), as the page records it.
  const version = readFileSync(join(ROOT, 'crate', 'Cargo.toml'), 'utf8').match(/^version = "([^"]+)"/m)[1];
  for (const r of missionRows(visual.rows)) assert.equal(r.plugin_version, `trustaware-web ${version}`);
  assert.deepEqual([...visual.declared.trial].sort(), fields(declaration('TrialRecord')).map(([k]) => k).sort());
});

test('(b) data-only: the same rows with no screen, and the same person gives the same records as the visual run', { timeout: 240000 }, async () => {
  const { rows } = await runExample('data-only');
  checkExperiment(rows, STUDY, 0);
  assert.ok(visual, 'runs after (a)');
  const records = (rs) => missionRows(rs).map(({ slot, seed, mission_start, trials, events }) => ({ slot, seed, mission_start, trials, events }));
  assert.deepEqual(records(rows), records(visual.rows));
});

test('(b) the paper\'s study (no rating before a mission), data-only: the agent starts from its prior, the rows still our records', { timeout: 120000 }, async () => {
  const paper = shortStudy(JSON.parse(readFileSync(join(WEB, 'studies', 'paper.json'), 'utf8')));
  assert.equal(paper.trust_rating.pre_mission, false);
  const { rows } = await runExample('data-only', { config: paper, row: 2 });
  checkExperiment(rows, paper, 2);
  for (const r of missionRows(rows)) assert.equal(r.mission_start.initial_trust_rating, null, `slot ${r.slot}: no initial rating`);
});

test('(c) the same seed gives the same records as the study page\'s ?simulate=1&sim_seed=', { timeout: 300000 }, async () => {
  const collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'jspsych.sqlite'), study: serverStudy({ studyId: STUDY.study_id, config: STUDY }) });
  let records;
  try {
    const { context, refused } = await newContext(STUDY, collector.url);
    await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(STUDY) }));
    const page = await context.newPage();
    const errors = watchErrors(page);
    await page.goto(`${collector.url}/?study=studies/default.json&simulate=1&speed=1000&sim_seed=${PERSON}&PROLIFIC_PID=jspsych-twin`);
    await until(async () => (await page.evaluate(() => document.querySelector('#app').dataset.screen)) === 'completion', { ms: 180000, every: 250, what: 'the end of the simulated study' });
    records = await page.evaluate(() => /** @type {any} */ (window).trustaware.queue.all());
    await context.close();
    assert.deepEqual(errors, []);
    assert.deepEqual(refused, []);
  } finally {
    await collector.stop();
  }
  const of = (kind) => records.filter((r) => r.kind === kind).map((r) => r.data);
  const events = (name) => of('event').filter((e) => e.name === name).map(({ t_ms, name: _, ...e }) => e);
  const order = records.find((r) => r.kind === 'session_meta').data.condition_order;
  const row = DESIGN.latin_square.findIndex((r) => r.join() === order.join());
  assert.ok(row >= 0, `the page played a Latin-square row (${order})`);

  const { rows } = await runExample('data-only', { row });
  const missions = missionRows(rows);
  const played = missions.filter((r) => r.slot !== 'practice');
  assert.ok(of('trial').length >= 3, 'the page played whole missions');
  assert.deepEqual(played.flatMap((r) => r.trials), of('trial'), 'the same trials');
  assert.deepEqual(missions[0].trials, events('practice_trial'), 'the same practice trials');
  assert.deepEqual(played.map((r) => r.mission_start), events('mission_start'), 'the same mission starts (seeds, strategies, preferences, initial ratings)');
  assert.deepEqual(played.map((r) => Object.fromEntries(SUMMARY_FIELDS.map((k) => [k, r[k]]))), of('mission_summary'), 'the same mission summaries');
  const who = missions.map((r) => r.events.filter((e) => e.name === 'simulated_participant').map(({ name: _, ...e }) => e)).flat();
  assert.deepEqual(who, events('simulated_participant'), 'the same person');
});

test('(d) bad parameters: the Study\'s error naming the field (the study page\'s own), on the screen and rejecting the run', { timeout: 120000 }, async () => {
  const bad = structuredClone(STUDY);
  bad.mission.num_sites = 0;
  const [want] = validateConfig(bad, { Study, design: DESIGN });
  assert.equal(want.field, 'mission.num_sites', 'the study page names the field');

  const { context, refused } = await newContext(bad);
  const page = await context.newPage();
  await page.goto(`${server.url}/examples/jspsych/?study=../../studies/jspsych-test.json&simulate=data-only&person=1&row=0`);
  await until(async () => (await page.evaluate(() => document.documentElement.dataset.experiment)) !== undefined, { what: 'the experiment to stop' });
  assert.equal(await page.evaluate(() => document.documentElement.dataset.experiment), 'failed');
  assert.match(await page.locator('#experiment-error').textContent(), new RegExp(`mission\\.num_sites: ${want.reason.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}`));

  // The example's own URL parameters.
  for (const [query, field] of [['row=3', 'row'], ['row=0&person=-1', 'person']]) {
    await page.goto(`${server.url}/examples/jspsych/?study=../../studies/jspsych-test.json&simulate=data-only&${query}`);
    await until(async () => (await page.evaluate(() => document.documentElement.dataset.experiment)) === 'failed', { what: `the example refusing ${query}` });
    assert.match(await page.locator('#experiment-error').textContent(), new RegExp(`^${field}: must be`));
  }

  // The plugin's own parameters, each alone, in a jsPsych of its own on the same page.
  const problems = await page.evaluate(async (config) => {
    const { default: Mission } = await import('/jspsych/plugin-trustaware-mission.js');
    const cases = {
      strategy: { slot: 0, strategy: 'greedy', preference: 50 },
      preference: { slot: 1, strategy: 'adaptive', preference: 150 },
      slot: { slot: 3, strategy: 'adaptive', preference: 50 },
      'trust_rating.prompt': { slot: 0, strategy: 'adaptive', preference: 50, trust_rating: { ...config.trust_rating, prompt: '' } },
      'agent.kappa': { slot: 0, strategy: 'adaptive', preference: 50, agent: { ...config.agent, kappa: -1 } },
      'choice_keys.use': { slot: 0, strategy: 'adaptive', preference: 50, choice_keys: { use: 'Enter', without: 'N' } },
      locale: { slot: 0, strategy: 'adaptive', preference: 50, locale: 'not a locale!' },
      'strings.no.such.key': { slot: 0, strategy: 'adaptive', preference: 50, strings: { 'no.such.key': 'x' } },
    };
    const out = {};
    for (const [name, p] of Object.entries(cases)) {
      const el = document.body.appendChild(document.createElement('div'));
      const jsPsych = /** @type {any} */ (window).initJsPsych({ display_element: el });
      try {
        await jsPsych.run([{ type: Mission, mission: config.mission, practice: config.practice, agent: config.agent, trust_rating: config.trust_rating, ...p }]);
        out[name] = { error: null };
      } catch (e) {
        out[name] = { error: e.message, fields: e.problems?.map((x) => x.field), shown: [...el.querySelectorAll('table.problems code')].map((c) => c.textContent) };
      }
    }
    return out;
  }, STUDY);
  for (const [field, got] of Object.entries(problems)) {
    assert.ok(got.error, `${field}: the run is rejected`);
    assert.deepEqual(got.fields, [field], `${field}: named (${got.error})`);
    assert.deepEqual(got.shown, [field], `${field}: shown on the screen`);
  }
  await context.close();
  assert.deepEqual(refused, []);
});

test('(e) a participant plays a mission trial (jsPsych.run, no simulation) by keys and buttons: the data are what they did', { timeout: 120000 }, async () => {
  const { context, refused } = await newContext(STUDY);
  // A page with jsPsych and the plugin only, as docs/jspsych.md loads them.
  await context.route('**/jspsych/test-page.html', (route) => route.fulfill({ status: 200, contentType: 'text/html', body: `<!doctype html><html lang="en"><head><meta charset="utf-8"><title>test</title>
    <script src="https://unpkg.com/jspsych@8.3.0/dist/index.browser.min.js"></script>
    <link rel="stylesheet" href="https://unpkg.com/jspsych@8.3.0/css/jspsych.css"><link rel="stylesheet" href="/styles/study.css">
    <script type="importmap">{ "imports": { "jspsych": "/jspsych/jspsych-global.js" } }</script></head><body></body></html>` }));
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${server.url}/jspsych/test-page.html`);
  await page.evaluate(async (c) => {
    const { default: Mission } = await import('/jspsych/plugin-trustaware-mission.js');
    const w = /** @type {any} */ (window);
    const jsPsych = w.initJsPsych();
    w.done = jsPsych.run([{ type: Mission, mission: c.mission, practice: c.practice, agent: c.agent, trust_rating: c.trust_rating, slot: 1, strategy: 'adaptive', preference: () => 70, seed: 11 }])
      .then(() => jsPsych.data.get().values());
  }, STUDY);
  const content = '.jspsych-content';
  await page.waitForSelector(`${content}[data-screen="initial-trust"]`);
  await page.locator(`${content} input[type=range]`).focus();
  await page.keyboard.press('End'); // answers 100
  await page.click('#slider-continue');
  const chosen = []; const ratings = [];
  for (let i = 0; i < STUDY.mission.num_sites; i++) {
    await page.waitForSelector(`${content}[data-screen="mission"][data-phase="decide"][data-site="${i}"]`);
    if (i % 2 === 0) { await page.keyboard.press('u'); chosen.push(1); } else { await page.click('#choose-no'); chosen.push(0); }
    await page.waitForSelector('dialog#feedback[open]');
    for (let k = 0; k <= i; k++) await page.keyboard.press('ArrowRight'); // the slider has focus: 50 + 2 per press
    ratings.push(Number(await page.locator('dialog#feedback input[type=range]').inputValue()));
    await page.click('#feedback-continue');
  }
  const rows = await page.evaluate(() => /** @type {any} */ (window).done);
  await context.close();
  assert.deepEqual(errors, []);
  assert.deepEqual(refused, []);
  assert.equal(rows.length, 1);
  const [r] = rows;
  assert.equal(r.trial_type, 'trustaware-mission');
  assert.deepEqual([r.slot, r.seed, r.strategy, r.mission], [1, 11, 'adaptive', 1]);
  assert.equal(r.mission_start.reported_health_weight, 0.7);
  assert.equal(r.mission_start.initial_trust_rating, 1, 'End on the initial slider: 100');
  assert.deepEqual(ratings, [52, 54, 56]);
  assert.deepEqual(r.trials.map((t) => t.action), chosen, 'the choices made, by key and by button');
  assert.deepEqual(r.trials.map((t) => t.trust_rating), ratings.map((v) => v / 100), 'the ratings given');
  r.trials.forEach((t, i) => {
    check(t, 'TrialRecord', `trials[${i}]`);
    assert.ok(t.response_time_ms > 0, 'a response time from the page\'s clock');
    // The deciding time charged is the page's clock, the response time the same wait (to 0.25 s).
    const before = i > 0 ? r.trials[i - 1].time_after_s : 0;
    assert.ok(Math.abs(t.time_before_s - (before + t.response_time_ms / 1000)) < 0.25, `site ${i}: the deciding time charged`);
  });
  assert.equal(r.sites, STUDY.mission.num_sites);
});

test('(f) the study\'s language: the German study\'s practice inside jsPsych speaks German, and jsPsych\'s next screen is its own again', { timeout: 120000 }, async () => {
  const de = shortStudy(JSON.parse(readFileSync(join(WEB, 'studies', 'default.de.json'), 'utf8')));
  const { context, refused } = await newContext(de);
  const page = await context.newPage();
  const errors = watchErrors(page);
  // The example's page for its jsPsych and plugins, its own experiment stopped at once (a bad row).
  await page.goto(`${server.url}/examples/jspsych/?study=../../studies/jspsych-test.json&row=9`);
  await until(async () => (await page.evaluate(() => document.documentElement.dataset.experiment)) === 'failed', { what: 'the example to stop' });
  const run = page.evaluate(async (config) => {
    const { default: Mission } = await import('/jspsych/plugin-trustaware-mission.js');
    const el = document.body.appendChild(document.createElement('div'));
    el.id = 'de-target';
    const w = /** @type {any} */ (window);
    const jsPsych = w.initJsPsych({ display_element: el });
    await jsPsych.simulate([
      { type: Mission, mission: config.mission, practice: config.practice, agent: config.agent, trust_rating: config.trust_rating, choice_keys: config.choice_keys, locale: config.locale, strings: config.strings, slot: 'practice' },
      { type: w.jsPsychHtmlButtonResponse, stimulus: '<p>next</p>', choices: ['OK'], on_load: () => { w.langOnNext = el.querySelector('.jspsych-content').getAttribute('lang'); } },
    ], 'visual', { default: { person_seed: 3, speed: 4 } });
    return jsPsych.data.get().values();
  }, de);
  // The mission screen, seen while it plays: German words, the study's keys, lang and dir.
  const seen = await page.waitForFunction(() => {
    const el = /** @type {HTMLElement | null} */ (document.querySelector('#de-target .jspsych-content[data-screen="mission"]'));
    return el && { lang: el.getAttribute('lang'), dir: el.getAttribute('dir'), text: el.innerText };
  }, undefined, { timeout: 60000, polling: 'raf' });
  await page.screenshot({ path: join(ARTIFACTS, 'jspsych-mission-de.png') });
  const { lang, dir, text } = await seen.jsonValue();
  assert.equal(lang, 'de-DE');
  assert.equal(dir, 'ltr');
  assert.match(text, new RegExp(de.strings['practice.title']));
  assert.match(text, new RegExp(de.strings['action.use']));
  assert.match(text, new RegExp(de.strings['action.without']));
  const rows = await run;
  assert.deepEqual(rows.map((r) => r.trial_type), ['trustaware-mission', 'html-button-response']);
  assert.equal(rows[0].sites, de.practice.num_sites);
  assert.equal(await page.evaluate(() => /** @type {any} */ (window).langOnNext), null, 'jsPsych\'s next screen: no lang of ours');
  assert.deepEqual(errors.filter((e) => !e.includes('row: must be 0, 1 or 2')), [], 'no error but the example\'s own stop');
  await context.close();
  assert.deepEqual(refused, []);
});
