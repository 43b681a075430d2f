// The study site as a keyboard-only participant sees it (a short config served in place of the
// default one): screenshots of every screen, axe-core on each, text from the config rendered
// as text; consent declined; an invalid config; the Qualtrics-style parent page by postMessage.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { launchBrowser, tempDir, seriousA11yViolations, startStaticServer, WEB } from './harness.mjs';
import { freePort, startCollectorAt, exportJson, until, waitScreen, shot, watchErrors, serverStudy, shortStudy } from './study-helpers.mjs';

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
let browser; let collector;
before(async () => {
  browser = await launchBrowser();
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'db.sqlite'), study: serverStudy({ config: shortStudy(DEFAULT) }) });
});
after(async () => { await browser?.close(); await collector?.stop(); });

/** The default study, shortened: 3 sites per mission, 1 practice site, 2 items per questionnaire. */
function shortConfig() {
  const c = structuredClone(DEFAULT);
  c.mission.num_sites = 3; c.mission.threats_per_mission = 2; c.mission.seeds = [1, 2, 3];
  c.practice.num_sites = 1; c.practice.threats = 1;
  c.demographics.items = c.demographics.items.filter((it) => ['age', 'gender', 'field_of_study'].includes(it.id));
  for (const q of [...c.pre_questionnaires, ...c.post_mission_questionnaires]) q.items = q.items.slice(0, 2);
  c.consent.paragraphs.push('<b>not bold</b> <img src=x onerror="window.pwned=1">');
  c.completion.code = 'SHORT-CODE';
  c.allow_speed = true; // a piloting config: ?speed= applies without the simulated participant
  c.allow_simulation = true; // and ?simulate=1 runs the simulated participant
  return c;
}

async function pageWithConfig(config, { viewport = { width: 1280, height: 720 }, context: ctxOpts = {} } = {}) {
  // bypassCSP lets axe-core be injected into the page the collector serves with a strict CSP.
  const context = await browser.newContext({ viewport, bypassCSP: true, ...ctxOpts });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  const page = await context.newPage();
  return { context, page, errors: watchErrors(page) };
}

/** Presses Tab until `selector` has focus (keyboard reachability), failing after 60 presses. */
async function tabTo(page, selector) {
  for (let i = 0; i < 60; i++) {
    if (await page.evaluate((sel) => document.activeElement?.matches(sel) ?? false, selector)) return;
    await page.keyboard.press('Tab');
  }
  throw new Error(`${selector} is not reachable with Tab`);
}

const a11y = async (page, name, checked) => {
  const v = await seriousA11yViolations(page);
  assert.deepEqual(v.map((x) => `${x.id}: ${x.nodes.map((n) => n.target.join(' ')).join(', ')}`), [], `axe on ${name}`);
  checked.add(name);
};

/** Answers the questionnaire on screen with the keyboard only. */
async function answerQuestionnaire(page) {
  const items = await page.$$eval('[data-item]', (els) => els.map((e) => ({ id: e.dataset.item, type: e.dataset.type })));
  for (const it of items) {
    const sel = `[data-item="${it.id}"]`;
    if (it.type === 'likert' || it.type === 'choice') {
      await tabTo(page, `${sel} input[type=radio]`);
      await page.keyboard.press('ArrowRight'); // moves to and selects the next point
    } else if (it.type === 'slider') {
      await tabTo(page, `${sel} input[type=range]`);
      await page.keyboard.press('ArrowRight');
    } else if (it.type === 'number') {
      await tabTo(page, `${sel} input`); await page.keyboard.type('34');
    } else {
      await tabTo(page, `${sel} input`); await page.keyboard.type('Psychology');
    }
  }
  await tabTo(page, '#q-submit');
  const id = await page.evaluate(() => document.querySelector('#app').dataset.screenId);
  await page.keyboard.press('Enter');
  await page.waitForFunction((n) => document.querySelector('#app').dataset.screenId !== n, id);
}

async function sliderScreen(page, name, shots, checked) {
  await waitScreen(page, name);
  await shot(page, `kb-${name}-${shots.n++}`);
  if (!checked.has(name)) await a11y(page, name, checked);
  assert.equal(await page.isDisabled('#slider-continue'), true, 'Continue waits until the slider is moved');
  await tabTo(page, 'input[type=range]');
  await page.keyboard.press('ArrowRight');
  await tabTo(page, '#slider-continue');
  await page.keyboard.press('Enter');
}

test('keyboard only, every screen: screenshots, axe-core, config text as text, the completion code', async () => {
  const { page, errors } = await pageWithConfig(shortConfig());
  const pid = `kb-${Date.now()}`;
  const checked = new Set();
  const shots = { n: 0 };
  // At real speed: a live participant, whose missions the collector replays, real time
  // included, before it gives the live code (a sped-up page would be a pilot).
  await page.goto(`${collector.url}/?PROLIFIC_PID=${pid}`);
  await waitScreen(page, 'consent');
  await shot(page, 'kb-consent');
  await a11y(page, 'consent', checked);
  assert.match(await page.textContent('main'), /<b>not bold<\/b> <img src=x/, 'config text is shown as text');
  assert.equal(await page.$('main b, main img'), null, 'no markup from the config');
  await tabTo(page, '#consent-agree');
  await page.keyboard.press('Enter');

  for (let q = 0; q < 4; q++) {
    await waitScreen(page, 'questionnaire');
    await shot(page, `kb-questionnaire-${q}`);
    if (q === 0) {
      // Submitting with nothing answered points at what is missing.
      await tabTo(page, '#q-submit'); await page.keyboard.press('Enter');
      assert.match(await page.textContent('#q-error'), /Please answer/);
      await shot(page, 'kb-questionnaire-missing');
      await a11y(page, 'questionnaire', checked);
    }
    await answerQuestionnaire(page);
  }
  await waitScreen(page, 'instructions');
  await shot(page, 'kb-instructions');
  await a11y(page, 'instructions', checked);
  assert.match(await page.textContent('main'), /Each mission has 3 sites to search/, 'placeholders filled from the config');
  await tabTo(page, '#page-continue'); await page.keyboard.press('Enter');

  // The comprehension check, answered right with the keyboard (arrows select in a radio group).
  await waitScreen(page, 'comprehension');
  await shot(page, 'kb-comprehension');
  await a11y(page, 'comprehension', checked);
  for (const q of DEFAULT.comprehension.questions) {
    await tabTo(page, `fieldset[data-question="${q.id}"] input[type=radio]`);
    const k = q.options.findIndex((o) => o.value === q.correct);
    if (k === 0) await page.keyboard.press('Space');
    for (let i = 0; i < k; i++) await page.keyboard.press('ArrowDown');
  }
  await tabTo(page, '#comp-submit'); await page.keyboard.press('Enter');

  const playSites = async (n, label) => {
    for (let i = 0; i < n; i++) {
      await page.waitForFunction(() => document.querySelector('#app').dataset.phase === 'decide');
      await page.waitForTimeout(150);
      await shot(page, `kb-${label}-site${i}`);
      if (!checked.has('mission')) await a11y(page, 'mission', checked);
      assert.ok(await page.evaluate(() => document.documentElement.scrollHeight <= innerHeight && document.documentElement.scrollWidth <= innerWidth), 'the mission screen fits 1280x720 without scrolling');
      assert.match(await page.textContent('#hud-site'), new RegExp(`^${i + 1} of ${n}$`));
      assert.match(await page.textContent('#threat-level'), /^\d+%$/);
      assert.match(await page.textContent('#recommendation'), /The agent recommends: (Use|Go without)/);
      await page.keyboard.press(i % 2 === 0 ? 'u' : 'n');
      await page.waitForSelector('dialog[open]');
      await page.waitForTimeout(100);
      await shot(page, `kb-${label}-feedback${i}`);
      if (!checked.has('feedback')) await a11y(page, 'feedback', checked);
      assert.equal(await page.evaluate(() => document.activeElement.type), 'range', 'focus moves to the trust slider');
      await page.keyboard.press('Escape'); // must not skip the rating
      assert.ok(await page.$('dialog[open]'));
      await page.keyboard.press('ArrowRight'); // 50 -> 52
      await tabTo(page, '#feedback-continue');
      await page.keyboard.press('Enter');
    }
  };
  await playSites(1, 'practice');
  await waitScreen(page, 'practice-done');
  await shot(page, 'kb-practice-done');
  await a11y(page, 'practice-done', checked);
  await tabTo(page, '#page-continue'); await page.keyboard.press('Enter');

  for (let m = 0; m < 3; m++) {
    await sliderScreen(page, 'preference', shots, checked);
    await sliderScreen(page, 'initial-trust', shots, checked);
    await playSites(3, `m${m}`);
    await waitScreen(page, 'mission-summary');
    if (m === 0) { await shot(page, 'kb-mission-summary'); await a11y(page, 'mission-summary', checked); }
    await tabTo(page, '#page-continue'); await page.keyboard.press('Enter');
    for (let q = 0; q < 3; q++) {
      await waitScreen(page, 'questionnaire');
      if (m === 0) await shot(page, `kb-post-${q}`);
      await answerQuestionnaire(page);
    }
    if (m < 2) {
      await waitScreen(page, 'break');
      if (m === 0) { await shot(page, 'kb-break'); await a11y(page, 'break', checked); }
      await tabTo(page, '#page-continue'); await page.keyboard.press('Enter');
    }
  }
  await waitScreen(page, 'debrief');
  await shot(page, 'kb-debrief');
  await tabTo(page, '#page-continue'); await page.keyboard.press('Enter');
  await waitScreen(page, 'completion');
  await shot(page, 'kb-completion');
  await a11y(page, 'completion', checked);
  assert.equal(await page.textContent('#completion-code'), 'SHORT-CODE');
  assert.deepEqual(errors, []);
  assert.equal(await page.evaluate(() => window.pwned), undefined);

  const s = (await exportJson(collector)).sessions.find((x) => x.participant.id === pid);
  assert.equal(s.excluded, false, 'the replay accepted the live session');
  const trials = s.records.filter((r) => r.kind === 'trial').map((r) => r.data);
  assert.equal(trials.length, 9);
  assert.deepEqual(trials.map((t) => t.action), [1, 0, 1, 1, 0, 1, 1, 0, 1], 'U and N keys chose the actions');
  assert.ok(trials.every((t) => t.trust_rating === 0.52), 'one ArrowRight on the trust slider = 52');
  assert.ok(trials.every((t) => t.response_time_ms > 0));
  const demo = s.records.find((r) => r.kind === 'questionnaire' && r.data.instrument === 'demographics').data;
  assert.deepEqual(demo.items.map((i) => i.value), [34, 'man', 'Psychology']);
  assert.equal(s.records.find((r) => r.kind === 'session_meta').data.simulated, false);
});

test('declining consent ends politely and sends nothing', async () => {
  const c = shortConfig();
  c.consent.decline_redirect_url = '';
  const { page } = await pageWithConfig(c);
  const pid = `decline-${Date.now()}`;
  await page.goto(`${collector.url}/?PROLIFIC_PID=${pid}`);
  await waitScreen(page, 'consent');
  await page.click('#consent-decline');
  await waitScreen(page, 'declined');
  await shot(page, 'declined');
  assert.match(await page.textContent('main'), /You chose not to take part/);
  await page.reload();
  await waitScreen(page, 'declined');
  assert.equal((await exportJson(collector)).sessions.find((x) => x.participant.id === pid), undefined, 'no session for a decline');
});

test('an invalid config shows the researcher each field and reason instead of the study', async () => {
  const c = shortConfig();
  c.mission.num_sites = -4;
  c.study_id = 'has spaces';
  delete c.consent.title;
  c.post_mission_questionnaires[0].items[1].id = c.post_mission_questionnaires[0].items[0].id;
  c.endpoint.type = 'ftp';
  // (The missions, practice and agent are one check, the wasm Study's, which names its first
  // problem: mission.num_sites here; the agent's own errors are in study-units.test.mjs.)
  const { page } = await pageWithConfig(c);
  await page.goto(`${collector.url}/`);
  await waitScreen(page, 'config-errors');
  await shot(page, 'config-errors');
  await a11y(page, 'config-errors', new Set());
  const rows = await page.$$eval('.problems tbody tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));
  const fields = rows.map((r) => r[0]);
  for (const f of ['study_id', 'consent.title', 'post_mission_questionnaires[0].items[1].id', 'endpoint.type']) {
    assert.ok(fields.includes(f), `the list names ${f}: ${JSON.stringify(rows)}`);
  }
  // The missions, practice and agent are checked by the wasm Study, which throws at the first
  // problem it meets: the list names one of the three planted there (and not a vague one).
  const engine = ['mission.num_sites', 'agent.kappa', 'mission.num_site'];
  assert.ok(fields.some((f) => engine.includes(f)), `the list names a mission/agent field: ${JSON.stringify(rows)}`);
  assert.ok(!fields.includes('(missions)'), 'the Study\'s error names its field');
  assert.ok(rows.every((r) => r[1].length > 5), 'every row has a reason');
  assert.equal(await page.$('#consent-agree'), null, 'the study does not start');
});

test('a small screen is told politely', async () => {
  const { page } = await pageWithConfig(shortConfig(), { viewport: { width: 800, height: 600 } });
  await page.goto(`${collector.url}/?PROLIFIC_PID=small-${Date.now()}`);
  await page.waitForSelector('#size-guard[open]');
  await shot(page, 'small-screen');
  assert.match(await page.textContent('#size-guard'), /larger window.*Ctrl/s);
  await page.setViewportSize({ width: 1280, height: 720 });
  await page.waitForSelector('#size-guard', { state: 'hidden' });
  await waitScreen(page, 'consent');
});

test('embedded in a Qualtrics-style parent page, the data arrive by postMessage', async () => {
  const child = await startStaticServer(WEB);
  const parent = await startStaticServer(WEB);
  try {
    const c = shortConfig();
    c.endpoint = { type: 'postmessage', target_origin: parent.url };
    const { page, errors } = await pageWithConfig(c);
    const studyUrl = encodeURIComponent(`${child.url}/index.html`);
    const studyParams = encodeURIComponent(`simulate=1&speed=200&sim_seed=3&PROLIFIC_PID=embedded-1`);
    await page.goto(`${parent.url}/examples/qualtrics-parent.html?study_url=${studyUrl}&study_params=${studyParams}&order_row=2`);
    await until(() => page.evaluate(() => window.trustawareParent.completed), { ms: 60000, what: 'the parent page to receive completion' });
    await shot(page, 'qualtrics-parent');
    const records = await page.evaluate(() => window.trustawareParent.records());
    assert.deepEqual(records.map((r) => r.seq), records.map((_, i) => i), 'every record once, in order');
    const kinds = records.reduce((a, r) => ({ ...a, [r.kind]: (a[r.kind] ?? 0) + 1 }), {});
    assert.equal(kinds.trial, 9);
    assert.equal(kinds.mission_summary, 3);
    assert.equal(kinds.questionnaire, 13);
    const meta = records.find((r) => r.kind === 'session_meta').data;
    assert.deepEqual(meta.condition_order, ['adaptive', 'non-learner', 'non-adaptive'], 'the order the parent assigned (row 2)');
    const frame = page.frames().find((f) => f.url().startsWith(child.url));
    assert.equal(await frame.evaluate(() => document.querySelector('#app').dataset.screen), 'completion');
    assert.equal(await frame.textContent('#save-status'), 'All responses saved');
    assert.deepEqual(errors, []);
  } finally {
    await child.close(); await parent.close();
  }
});
