// The study as the paper ran it (web/studies/paper.json; docs/study.md, "The shipped configs
// against the paper's protocol"): valid, and a whole simulated study through the real page and
// collector keeps to its protocol: no pre-mission trust rating (the agent starts from its prior),
// only the paper's instruments (its three pre-study constructs in our choice of instrument), no
// comprehension check, participants told only their dual goal (no scoring formula, no score on
// the results screens: `summary.show_score: false`; the records keep the performance), its
// mission clock (15 s a search, 15 s more with the RARV, 25 minutes).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import init, { Study, studyDesign } from '../../web/pkg/trustaware.js';
import { validateConfig } from '../../web/app/config.js';
import { launchBrowser, tempDir, WEB } from './harness.mjs';
import { freePort, serverStudy, startCollectorAt, exportJson, until, shot, watchErrors, trackScreens } from './study-helpers.mjs';

const PAPER = JSON.parse(readFileSync(join(WEB, 'studies', 'paper.json'), 'utf8'));
const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
let browser;
before(async () => { browser = await launchBrowser(); });
after(async () => { await browser?.close(); });

test('the paper-protocol config is valid and differs from the default where docs/study.md says', async () => {
  await init({ module_or_path: readFileSync(join(WEB, 'pkg', 'trustaware_bg.wasm')) });
  assert.deepEqual(validateConfig(PAPER, { Study, design: studyDesign() }), []);
  assert.equal(PAPER.trust_rating.pre_mission, false);
  // The paper names the constructs, not the instruments: ours are default.json's, each source saying so.
  assert.deepEqual(PAPER.pre_questionnaires.map((q) => q.instrument), ['propensity_to_trust', 'personality', 'decision_style']);
  for (const q of PAPER.pre_questionnaires) {
    assert.match(q.source, /^Our choice of instrument: the paper names the construct \(.+\), not the instrument/, `${q.instrument}: ${q.source}`);
    assert.match(q.source, /\(\d{4}\)|, \d{4},/, `${q.instrument} cites its source: ${q.source}`);
    const ours = DEFAULT.pre_questionnaires.find((d) => d.instrument === q.instrument);
    assert.deepEqual({ ...q, source: undefined }, { ...ours, source: undefined }, `${q.instrument} is the default study's instrument`);
  }
  // Told only the dual goal: no score in the instructions or on the summary screens.
  assert.equal(PAPER.summary.show_score, false);
  assert.equal(DEFAULT.summary.show_score, undefined, 'the default study shows the score');
  const told = [...PAPER.instructions.paragraphs, PAPER.summary.title, ...PAPER.summary.paragraphs, PAPER.summary.practice_title, ...PAPER.summary.practice_paragraphs];
  for (const text of told) {
    assert.doesNotMatch(text, /score|\{example_|\{performance\}|weigh/i, `no scoring formula: ${text}`);
    assert.doesNotMatch(text, /different (AI )?agent/i, `no word of the manipulation: ${text}`);
  }
  assert.ok(PAPER.instructions.paragraphs.some((p) => /health/.test(p) && /time/.test(p) && /goal/.test(p)), 'the instructions state the dual goal');
  assert.equal(PAPER.comprehension, undefined);
  assert.deepEqual(PAPER.post_mission_questionnaires.map((q) => q.instrument), ['muir_trust', 'reliance_intentions', 'nasa_tlx']);
  assert.deepEqual([PAPER.mission.time_limit_s, PAPER.mission.search_time_s, PAPER.mission.rarv_deploy_s], [1500, 15, 15]);
  // A pre-mission prompt is required when the rating is asked.
  const asked = structuredClone(PAPER);
  asked.trust_rating.pre_mission = true;
  assert.ok(validateConfig(asked, { Study, design: studyDesign() }).some((p) => p.field === 'trust_rating.initial_prompt'));
  const bad = structuredClone(PAPER);
  bad.trust_rating.pre_mission = 'no';
  assert.ok(validateConfig(bad, { Study, design: studyDesign() }).some((p) => p.field === 'trust_rating.pre_mission'));
  // summary.show_score: true or false only, named when wrong.
  for (const v of ['false', 0, null]) {
    const wrong = structuredClone(PAPER);
    wrong.summary.show_score = v;
    const problems = validateConfig(wrong, { Study, design: studyDesign() });
    assert.deepEqual(problems.map((p) => p.field), ['summary.show_score'], JSON.stringify(problems));
    assert.match(problems[0].reason, /must be true or false/);
  }
  // With no score shown, a summary text may not show it either; with show_score true it may.
  const scored = structuredClone(PAPER);
  scored.summary.paragraphs[0] = 'Your team scored {performance} of 100.';
  const refused = validateConfig(scored, { Study, design: studyDesign() });
  assert.deepEqual(refused.map((p) => p.field), ['summary.paragraphs[0]']);
  assert.match(refused[0].reason, /\{performance\}.*summary\.show_score: false/);
  scored.summary.show_score = true;
  assert.deepEqual(validateConfig(scored, { Study, design: studyDesign() }), []);
});

test('a whole simulated study of the paper-protocol config keeps to its protocol', async () => {
  const dir = tempDir();
  const study = serverStudy({ studyId: PAPER.study_id, pageConfig: 'paper.json' });
  const collector = await startCollectorAt(await freePort(), { db: join(dir, 'db.sqlite'), study });
  try {
    const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    await context.route('**/studies/paper.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify({ ...PAPER, allow_simulation: true }) }));
    await trackScreens(context);
    // What each summary (and the instructions) screen showed, the moment it was mounted.
    await context.addInitScript(() => {
      window.__shown = [];
      new MutationObserver(() => {
        const app = document.getElementById('app');
        if (!['instructions', 'practice-done', 'mission-summary'].includes(app?.dataset.screen)) return;
        window.__shown.push({ screen: app.dataset.screen, text: app.textContent, score: !!document.getElementById('sum-score') });
      }).observe(document, { subtree: true, attributes: true, attributeFilter: ['data-screen-id'] });
    });
    const page = await context.newPage();
    const errors = watchErrors(page);
    const pid = `paper-${Date.now()}`;
    await page.goto(`${collector.url}/?study=studies/paper.json&simulate=1&speed=200&sim_seed=5&PROLIFIC_PID=${pid}&STUDY_ID=st&SESSION_ID=se`);
    await until(() => page.evaluate(() => document.querySelector('#app')?.dataset.screen === 'completion'), { ms: 90000, every: 100, what: 'the completion screen' });
    await shot(page, 'paper-completion');
    const screens = (await page.evaluate(() => window.__screens)).map((s) => s.screen);
    assert.ok(!screens.includes('initial-trust'), `no pre-mission trust rating: ${screens.join(', ')}`);
    assert.ok(!screens.includes('comprehension'), 'no comprehension check');
    assert.ok(screens.includes('preference'), 'the task preference is still asked');
    const shown = await page.evaluate(() => window.__shown);
    assert.deepEqual(shown.map((x) => x.screen), ['instructions', 'practice-done', 'mission-summary', 'mission-summary', 'mission-summary']);
    for (const x of shown) {
      assert.equal(x.score, false, `no score on ${x.screen}`);
      assert.doesNotMatch(x.text, /score/i, `no score or scoring formula on ${x.screen}: ${x.text}`);
    }
    assert.ok(shown.filter((x) => x.screen === 'mission-summary').every((x) => /Health left/.test(x.text) && /Time left/.test(x.text)), 'the results screen still shows health and time left');

    const s = (await exportJson(collector)).sessions.find((x) => x.participant.id === pid);
    assert.ok(s?.completed, 'the session completed');
    const byKind = {};
    for (const r of s.records) (byKind[r.kind] ??= []).push(r.data);
    const starts = byKind.event.filter((e) => e.name === 'mission_start' && e.mission !== null && e.mission !== undefined);
    assert.equal(starts.length, 3);
    assert.ok(starts.every((e) => e.initial_trust_rating === null), 'every mission began without a rating');
    assert.ok(byKind.mission_summary.every((m) => m.initial_trust_rating === null));
    assert.deepEqual(byKind.questionnaire.map((q) => `${q.instrument}${q.mission ?? ''}`).sort(),
      ['decision_style', 'demographics', 'muir_trust0', 'muir_trust1', 'muir_trust2', 'nasa_tlx0', 'nasa_tlx1', 'nasa_tlx2',
        'personality', 'propensity_to_trust', 'reliance_intentions0', 'reliance_intentions1', 'reliance_intentions2']);
    for (const q of PAPER.pre_questionnaires) {
      const r = byKind.questionnaire.find((x) => x.instrument === q.instrument);
      assert.deepEqual(r.items.map((a) => a.id), q.items.map((it) => it.id), `every ${q.instrument} item asked`);
    }
    // The data keep the performance the screens do not show.
    assert.equal(byKind.mission_summary.length, 3);
    assert.ok(byKind.mission_summary.every((m) => typeof m.performance === 'number' && m.performance >= 0 && m.performance <= 100), 'each mission_summary holds its performance');
    assert.ok(!byKind.event.some((e) => e.name === 'comprehension_attempt'));
    for (const t of byKind.trial) {
      assert.ok(Math.abs(t.time_after_s - t.time_before_s - (t.action === 1 ? 30 : 15)) < 1e-6, 'a search costs 15 s, 30 s with the RARV');
    }
    assert.equal(byKind.trial.length, 120);
    assert.deepEqual(errors, []);
  } finally {
    await collector.stop();
  }
});
