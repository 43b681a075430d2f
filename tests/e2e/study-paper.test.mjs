// The study as the paper ran it (web/studies/paper.json; docs/study.md, "The shipped configs
// against the paper's protocol"): valid, and a whole simulated study through the real page and
// collector keeps to its protocol: no pre-mission trust rating (the agent starts from its prior),
// only the paper's instruments, no comprehension check, its mission clock (15 s a search, 15 s
// more with the RARV, 25 minutes).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import init, { Study, studyDesign } from '../../web/pkg/trustaware.js';
import { validateConfig } from '../../web/app/config.js';
import { launchBrowser, tempDir, WEB } from './harness.mjs';
import { freePort, serverStudy, startCollectorAt, exportJson, until, shot, watchErrors, trackScreens } from './study-helpers.mjs';

const PAPER = JSON.parse(readFileSync(join(WEB, 'studies', 'paper.json'), 'utf8'));
let browser;
before(async () => { browser = await launchBrowser(); });
after(async () => { await browser?.close(); });

test('the paper-protocol config is valid and differs from the default where docs/study.md says', async () => {
  await init({ module_or_path: readFileSync(join(WEB, 'pkg', 'trustaware_bg.wasm')) });
  assert.deepEqual(validateConfig(PAPER, { Study, design: studyDesign() }), []);
  assert.equal(PAPER.trust_rating.pre_mission, false);
  assert.deepEqual(PAPER.pre_questionnaires, []);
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
});

test('a whole simulated study of the paper-protocol config keeps to its protocol', async () => {
  const dir = tempDir();
  const study = serverStudy({ studyId: PAPER.study_id, pageConfig: 'paper.json' });
  const collector = await startCollectorAt(await freePort(), { db: join(dir, 'db.sqlite'), study });
  try {
    const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    await context.route('**/studies/paper.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify({ ...PAPER, allow_simulation: true }) }));
    await trackScreens(context);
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

    const s = (await exportJson(collector)).sessions.find((x) => x.participant.id === pid);
    assert.ok(s?.completed, 'the session completed');
    const byKind = {};
    for (const r of s.records) (byKind[r.kind] ??= []).push(r.data);
    const starts = byKind.event.filter((e) => e.name === 'mission_start' && e.mission !== null && e.mission !== undefined);
    assert.equal(starts.length, 3);
    assert.ok(starts.every((e) => e.initial_trust_rating === null), 'every mission began without a rating');
    assert.ok(byKind.mission_summary.every((m) => m.initial_trust_rating === null));
    assert.deepEqual(byKind.questionnaire.map((q) => `${q.instrument}${q.mission ?? ''}`).sort(),
      ['demographics', 'muir_trust0', 'muir_trust1', 'muir_trust2', 'nasa_tlx0', 'nasa_tlx1', 'nasa_tlx2',
        'reliance_intentions0', 'reliance_intentions1', 'reliance_intentions2']);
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
