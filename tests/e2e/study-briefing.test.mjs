// The participant's briefing, end to end in headless Chromium against `trustaware serve`: the
// instructions state the config's own numbers (the wasm Study.briefing()); the comprehension
// check explains a wrong answer and asks again, and the collector stores every attempt; each
// mission ends with its summary (the engine's numbers) and the break between missions; with
// `mission.hidden_tab` `pause` a hidden tab stops the deciding clock (and records it), with
// `run` it does not. A config text with an unknown placeholder is a config error naming both.
// Screenshots (1280x720) go to tests/e2e/artifacts/study-briefing-*.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import init, { Study, studyDesign } from '../../web/pkg/trustaware.js';
import { validateConfig } from '../../web/app/config.js';
import { launchBrowser, tempDir, WEB } from './harness.mjs';
import { freePort, startCollectorAt, exportJson, until, waitScreen, shot, watchErrors, shortStudy, trackScreens, serverStudy } from './study-helpers.mjs';

await init({ module_or_path: readFileSync(join(WEB, 'pkg', 'trustaware_bg.wasm')) });
const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
let browser; let collector;
before(async () => {
  browser = await launchBrowser();
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'db.sqlite'), study: serverStudy({ config: shortStudy(DEFAULT) }) });
});
after(async () => { await browser?.close(); await collector?.stop(); });

/**
 * A page serving `config` as the default study; the simulated participant stops at any of
 * `stopSimAt` (the test takes over there; a reload with ?simulate=1 hands it back).
 */
async function pageWithConfig(config, stopSimAt = []) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  await trackScreens(context, { stopSimAt });
  const page = await context.newPage();
  return { context, page, errors: watchErrors(page) };
}

const screenOf = (page) => page.evaluate(() => document.querySelector('#app').dataset.screen);
const sessionOf = async (pid) => (await exportJson(collector)).sessions.find((s) => s.participant.id === pid);
const events = (s, name) => s.records.filter((r) => r.kind === 'event' && r.data.name === name).map((r) => r.data);

/** Other mission numbers than the default study's: 6 sites, 10 min, 30 + 20 s, 8 of 80 health. */
function otherNumbers() {
  const c = shortStudy(DEFAULT);
  Object.assign(c.mission, { num_sites: 6, threats_per_mission: 3, seeds: [1, 2, 3], time_limit_s: 600, search_time_s: 30, rarv_deploy_s: 20, initial_health: 80, health_loss: 8 });
  return c;
}

test('the instructions state the config\'s numbers; a wrong comprehension answer is explained and asked again; the collector stores each attempt', async () => {
  const config = otherNumbers();
  // A collector of its own, whose page config is these numbers (it replays the missions on it).
  const shared = collector;
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'numbers.sqlite'), study: serverStudy({ config }) });
  try { await instructionsTest(config); } finally { await collector.stop(); collector = shared; }
});

async function instructionsTest(config) {
  const { page, errors } = await pageWithConfig(config, ['instructions']);
  const pid = `brief-${Date.now()}`;
  const url = `${collector.url}/?simulate=1&speed=200&sim_seed=5&PROLIFIC_PID=${pid}`;
  await page.goto(url);
  await waitScreen(page, 'instructions');
  await shot(page, 'briefing-instructions');
  const text = await page.textContent('main');
  // 6 x 50 s = 300 s of 600 with the RARV everywhere: 300 / 6 = 50 s per site to decide.
  for (const expected of ['Each mission has 6 sites', 'a mission clock of 10 minutes', 'starts each mission with 80 health points',
    'a search takes 30 mission seconds without the RARV and 50 seconds with it', 'loses 8 health points',
    '30 mission seconds pass in about 3 real seconds', 'the clock stops',
    'would take 300 of the 600 seconds', 'only about 50 seconds per site', 'each site left unsearched counts as a threat met without the RARV: your team loses 8 health points for it',
    'as a percent of 80', 'With the slider at 50 they count equally', '64 health left (80%)', '2 minutes left (20%) score 50',
    'a practice round of 1 sites']) {
    assert.ok(text.includes(expected), `the instructions say "${expected}":\n${text}`);
  }
  assert.doesNotMatch(text, /\{\w+\}/, 'no placeholder left unfilled');
  await page.click('#page-continue');

  // The check: every answer wrong first.
  await waitScreen(page, 'comprehension');
  const wrong = { deciding_time: 'no', time_out: 'extra', threat_cost: 'nothing' };
  const right = { deciding_time: 'yes', time_out: 'skipped', threat_cost: 'health' };
  const choose = async (answers) => {
    for (const [id, value] of Object.entries(answers)) {
      const input = `fieldset[data-question="${id}"] input[value="${value}"]`;
      if (await page.isEnabled(input)) await page.check(input);
    }
  };
  // Submitting with nothing chosen names what is missing.
  await page.click('#comp-submit');
  assert.match(await page.textContent('#comp-error'), /Please answer every question \(3 left\)/);
  await choose({ ...wrong, deciding_time: 'yes' });
  const before = await page.evaluate(() => document.querySelector('#app').dataset.screenId);
  await page.click('#comp-submit');
  await page.waitForFunction((n) => document.querySelector('#app').dataset.screenId !== n, before);
  assert.equal(await screenOf(page), 'comprehension', 'asked again');
  await shot(page, 'briefing-comprehension-wrong');
  const states = await page.$$eval('fieldset[data-question]', (fs) => Object.fromEntries(fs.map((f) => [f.dataset.question, f.dataset.state])));
  assert.deepEqual(states, { deciding_time: 'right', time_out: 'wrong', threat_cost: 'wrong' });
  assert.equal(await page.isDisabled('fieldset[data-question="deciding_time"] input[value="yes"]'), true, 'a right answer is kept');
  assert.equal(await page.isChecked('fieldset[data-question="deciding_time"] input[value="yes"]'), true);
  const explanation = await page.textContent('fieldset[data-question="threat_cost"] .explanation');
  assert.match(explanation, /costs your team 8 of its 80 health points/, 'the explanation, with the config\'s numbers');
  assert.match(await page.textContent('fieldset[data-question="threat_cost"]'), /You answered: Nothing/);
  assert.match(await page.textContent('fieldset[data-question="threat_cost"]'), /loses 8 health points/, 'option labels filled too');
  assert.equal(await page.isChecked('fieldset[data-question="time_out"] input[value="extra"]'), false, 'a wrong answer is asked again, not kept');
  await choose(right);
  await page.click('#comp-submit');
  await until(async () => (await screenOf(page)) !== 'comprehension', { what: 'the check passed' });
  assert.equal(await screenOf(page), 'mission', 'then the practice');

  // The rest with the simulated participant again (the reload resumes at the practice).
  await page.goto(url);
  await until(async () => (await screenOf(page)) === 'completion', { ms: 90000, what: 'the completion screen' });
  const s = await sessionOf(pid);
  const attempts = events(s, 'comprehension_attempt');
  assert.equal(attempts.length, 2);
  assert.deepEqual(attempts.map((a) => [a.attempt, a.all_correct]), [[1, false], [2, true]]);
  assert.deepEqual(attempts[0].answers.map((a) => [a.id, a.value, a.correct]),
    [['deciding_time', 'yes', true], ['time_out', 'extra', false], ['threat_cost', 'nothing', false]]);
  assert.deepEqual(attempts[1].answers.map((a) => [a.id, a.value, a.correct]),
    [['time_out', 'skipped', true], ['threat_cost', 'health', true]], 'the second attempt answers the questions still open');
  assert.ok(attempts.every((a) => a.duration_ms >= 0));
  assert.equal(s.records.find((r) => r.kind === 'session_meta').data.hidden_tab, 'pause');
  assert.deepEqual(errors, []);
}

test('each mission ends with its summary (the engine\'s numbers); a break between missions is offered and timed', async () => {
  const config = shortStudy(DEFAULT);
  const { page, errors } = await pageWithConfig(config, ['practice-done', 'mission-summary', 'break']);
  const pid = `summary-${Date.now()}`;
  const url = `${collector.url}/?simulate=1&speed=200&sim_seed=6&PROLIFIC_PID=${pid}`;
  // Continues past the screen the simulated participant stopped at, then hands back to it.
  const carryOn = async () => {
    const name = await screenOf(page);
    await page.click('#page-continue');
    await until(async () => (await screenOf(page)) !== name, { what: `the screen after ${name}` });
    await page.goto(url);
  };
  await page.goto(url);
  // The practice's summary: no score (no preference was given).
  await waitScreen(page, 'practice-done', 60000);
  assert.match(await page.textContent('#sum-sites'), /^1 of 1$/);
  assert.equal(await page.$('#sum-score'), null, 'the practice has no score');
  await shot(page, 'briefing-practice-summary');
  await carryOn();
  await waitScreen(page, 'mission-summary', 60000);
  await shot(page, 'briefing-mission-summary');
  const shown = {
    title: await page.textContent('h1'), sites: await page.textContent('#sum-sites'), health: await page.textContent('#sum-health'),
    time: await page.textContent('#sum-time'), score: await page.textContent('#sum-score'), text: await page.textContent('main'),
  };
  assert.equal(shown.title, 'Mission 1 of 3: results');
  assert.doesNotMatch(shown.text, /\{\w+\}/, 'no placeholder left unfilled');
  const fits = await page.evaluate(() => document.documentElement.scrollHeight <= innerHeight);
  assert.ok(fits, 'the summary fits 1280x720');
  await carryOn();
  await waitScreen(page, 'break', 60000);
  await shot(page, 'briefing-break');
  assert.equal(await page.textContent('h1'), 'Time for a break');
  assert.match(await page.textContent('main'), /a break of up to 3 minutes/);
  // The countdown (sped up like every clock at ?speed=200) or, once over, the call to continue.
  assert.match(await page.textContent('#break-left'), /^Break time left: \d:\d\d$|^The break is over/);
  assert.match(await page.textContent('#page-continue'), /Continue when ready/);
  await page.waitForTimeout(300);
  await carryOn();
  // The simulated participant finishes (stopping at the next summaries and break too).
  for (;;) {
    await until(async () => ['completion', 'mission-summary', 'break'].includes(await screenOf(page)), { ms: 60000, what: 'the next stop' });
    if ((await screenOf(page)) === 'completion') break;
    await carryOn();
  }
  const s = await sessionOf(pid);
  const sum = s.records.filter((r) => r.kind === 'mission_summary').map((r) => r.data).find((x) => x.mission === 0);
  // What the screen showed is the engine's mission_summary record.
  assert.equal(shown.sites, `${sum.sites} of 3`);
  assert.equal(shown.health, `${sum.health_left_pct * sum.initial_health / 100} of ${sum.initial_health}`);
  const left = Math.max(0, Math.ceil(sum.time_limit_s - sum.elapsed_s));
  assert.equal(shown.time, `${Math.floor(left / 60)}:${String(left % 60).padStart(2, '0')}`);
  assert.equal(shown.score, `${Math.round(sum.performance)} of 100`);
  assert.ok(shown.text.includes(`(${Math.round(sum.reported_health_weight * 100)} of 100 toward saving health)`));
  const breaks = events(s, 'mission_break');
  assert.deepEqual(breaks.map((b) => b.after_mission), [0, 1], 'a break after missions 1 and 2, none after 3');
  assert.ok(breaks[0].duration_ms >= 250, `the first break lasted as long as it was shown (${breaks[0].duration_ms} ms)`);
  assert.ok(breaks.every((b) => b.max_s === 180 && typeof b.over_max === 'boolean'));
  assert.deepEqual(errors, []);
});

/** Hides or shows the page as switching tabs does (document.hidden, visibilitychange). */
function setHidden(page, hidden) {
  return page.evaluate((h) => {
    Object.defineProperty(document, 'hidden', { configurable: true, get: () => h });
    Object.defineProperty(document, 'visibilityState', { configurable: true, get: () => (h ? 'hidden' : 'visible') });
    document.dispatchEvent(new Event('visibilitychange'));
  }, hidden);
}

for (const hiddenTab of ['pause', 'run']) {
  test(`a hidden tab under mission.hidden_tab "${hiddenTab}": the deciding clock ${hiddenTab === 'pause' ? 'stops, and the pause is recorded' : 'runs on'}`, async () => {
    const config = shortStudy(DEFAULT);
    config.mission.hidden_tab = hiddenTab;
    config.allow_speed = true;
    // The simulated participant stops at the practice's mission screen; the page reloaded
    // without it (a real participant's clock: allow_speed keeps speed=20) decides there.
    const { page, errors } = await pageWithConfig(config, ['mission']);
    const pid = `hidden-${hiddenTab}-${Date.now()}`;
    const base = `${collector.url}/?speed=20&PROLIFIC_PID=${pid}`;
    await page.goto(`${base}&simulate=1&sim_seed=7`);
    await waitScreen(page, 'mission', 60000);
    await page.goto(base);
    await waitScreen(page, 'mission', 60000);
    await page.waitForFunction(() => document.querySelector('#app').dataset.phase === 'decide');
    const decidingMs = () => page.evaluate(() => window.trustaware.flow.state.practice.decidingMs ?? 0);
    const hud = () => page.textContent('#hud-time');
    await page.waitForTimeout(300);
    await setHidden(page, true);
    await page.waitForTimeout(300); // a tick of the clock after the hide
    const [d1, h1] = [await decidingMs(), await hud()];
    await page.waitForTimeout(1500); // 30 mission seconds at speed 20
    const [d2, h2] = [await decidingMs(), await hud()];
    await setHidden(page, false);
    await page.waitForTimeout(600);
    const d3 = await decidingMs();
    const t3 = Date.now();
    if (hiddenTab === 'pause') {
      assert.equal(d2, d1, `the deciding clock stood still while hidden (${d1} -> ${d2} ms)`);
      assert.equal(h2, h1, 'the time left shown did not change');
      await shot(page, 'briefing-hidden-paused');
    } else {
      assert.ok(d2 - d1 > 20000, `the deciding clock ran on while hidden (${d1} -> ${d2} ms)`);
      assert.notEqual(h2, h1);
    }
    assert.ok(d3 > d2, 'shown again, the clock runs');
    await page.keyboard.press('u');
    const t1 = Date.now();
    await page.waitForSelector('dialog[open]');
    const trial = await until(() => page.evaluate(() => {
      const st = window.trustaware.flow.state.practice;
      return st.engine.log.find((x) => x.choose)?.choose;
    }), { what: 'the choice in the log' });
    // The engine is charged what the clock counted: under pause, nothing of the hidden stretch
    // (d3 plus the moments before the key press); under run, all of it.
    if (hiddenTab === 'pause') assert.ok(trial.deciding_ms >= d3 && trial.deciding_ms <= d3 + 20 * (t1 - t3) + 1000, `deciding charged without the hidden stretch (${trial.deciding_ms} ms; ${d3} ms when shown again)`);
    else assert.ok(trial.deciding_ms >= d2, `deciding charged with the hidden stretch (${trial.deciding_ms} ms >= ${d2})`);
    await until(async () => {
      const s = await sessionOf(pid);
      return s && events(s, 'visibility_visible').length > 0;
    }, { what: 'the visibility events stored' });
    const s = await sessionOf(pid);
    assert.equal(s.records.find((r) => r.kind === 'session_meta').data.hidden_tab, hiddenTab);
    const visible = events(s, 'visibility_visible')[0];
    assert.ok(visible.hidden_ms >= 1500, `visibility_visible has the hidden duration (${visible.hidden_ms} ms)`);
    const paused = events(s, 'clock_paused');
    if (hiddenTab === 'pause') {
      assert.equal(paused.length, 1);
      assert.equal(paused[0].phase, 'deciding');
      assert.equal(paused[0].mission, null, 'in the practice');
      assert.equal(paused[0].site, 0);
      assert.ok(paused[0].paused_ms >= 1500, `paused_ms ${paused[0].paused_ms}`);
    } else {
      assert.deepEqual(paused, [], 'nothing paused');
    }
    assert.deepEqual(errors, []);
  });
}

test('config validation: an unknown placeholder names the field and the placeholder; the check and the break are checked', () => {
  const design = studyDesign();
  const c = structuredClone(DEFAULT);
  c.instructions.paragraphs[0] += ' {num_site}';
  c.comprehension.questions[1].explanation = 'Use {mission_number} here.';
  c.comprehension.questions[2].correct = 'maybe';
  c.comprehension.questions[0].hint = 'x';
  c.summary.practice_paragraphs[0] = 'Score {performance}';
  c.mission_break.max_s = -1;
  c.mission.hidden_tab = 'stop';
  c.pre_questionnaires[0].items[0] = { id: 'ptt_1', text: 'Which?', type: 'choice', reverse: true, options: [{ value: 'a', label: 'A' }, { value: 'b', label: 'B' }] };
  const problems = validateConfig(c, { Study, design });
  const byField = Object.fromEntries(problems.map((p) => [p.field, p.reason]));
  assert.match(byField['mission.hidden_tab'], /unknown variant `stop`, expected `pause` or `run`/);
  const fixed = structuredClone(c);
  fixed.mission.hidden_tab = 'run';
  const rest = Object.fromEntries(validateConfig(fixed, { Study, design }).map((p) => [p.field, p.reason]));
  assert.match(rest['instructions.paragraphs[0]'], /unknown placeholder \{num_site\}/);
  assert.match(rest['instructions.paragraphs[0]'], /\{num_sites\}/, 'the reason lists what may be used');
  assert.match(rest['comprehension.questions[1].explanation'], /unknown placeholder \{mission_number\}/);
  assert.match(rest['comprehension.questions[2].correct'], /must be the value of one of the options \(nothing, health, end\)/);
  assert.equal(rest['comprehension.questions[0].hint'], 'unknown field');
  assert.match(rest['summary.practice_paragraphs[0]'], /unknown placeholder \{performance\}/, 'the practice has no score');
  assert.match(rest['mission_break.max_s'], /must be from 0 to 3600/);
  assert.match(rest['pre_questionnaires[0].items[0].reverse'], /a reverse-keyed item needs min and max/);
  assert.deepEqual(validateConfig(DEFAULT, { Study, design }), [], 'the default study is valid');
  const noCheck = structuredClone(DEFAULT);
  delete noCheck.comprehension;
  assert.deepEqual(validateConfig(noCheck, { Study, design }), [], 'the check is optional');
  const noBreak = structuredClone(DEFAULT);
  delete noBreak.mission_break;
  assert.ok(validateConfig(noBreak, { Study, design }).some((p) => p.field === 'mission_break'), 'the break section is required (max_s 0: none)');
});
