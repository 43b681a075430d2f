// The participant's side of the forms, in the real page against the real collector: every
// slider (the preference and initial-trust screens, questionnaire slider items, the feedback
// dialog's trust rating) takes 0, 50 and 100 by mouse, by touch and by keyboard, the starting
// position included, as the collector's data show; questionnaires say what is wrong beside each
// item and clear it once fixed, page a long questionnaire into one record, record an "other"
// option's text and an attention check's result, and the export shows both.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { launchBrowser, seriousA11yViolations, tempDir, WEB } from './harness.mjs';
import { freePort, startCollectorAt, exportJson, until, waitScreen, shot, trackScreens, watchErrors, serverStudy, shortStudy } from './study-helpers.mjs';

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
const EXAMPLE = JSON.parse(readFileSync(join(WEB, 'examples', 'questionnaire-forms.json'), 'utf8'));
let browser; let collector;
before(async () => {
  browser = await launchBrowser();
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'db.sqlite'), study: serverStudy({ config: shortStudy(DEFAULT) }) });
});
after(async () => { await browser?.close(); await collector?.stop(); });

/**
 * The default study cut to what a slider test needs: one site per mission, no practice, no
 * comprehension check or breaks, Muir's first two items. A piloting config (allow_simulation),
 * so the go-live check lets a Prolific id through without a completion code.
 */
function sliderStudy() {
  const c = structuredClone(DEFAULT);
  c.allow_simulation = true;
  delete c.comprehension;
  c.mission_break.max_s = 0;
  c.mission.num_sites = 1; c.mission.threats_per_mission = 1; c.mission.seeds = [1, 2, 3];
  c.practice.num_sites = 0; c.practice.threats = 0;
  c.demographics.items = c.demographics.items.filter((it) => it.id === 'gender');
  c.pre_questionnaires = [];
  c.post_mission_questionnaires = c.post_mission_questionnaires.filter((q) => q.instrument === 'muir_trust');
  c.post_mission_questionnaires[0].items = c.post_mission_questionnaires[0].items.slice(0, 2);
  return c;
}

async function open(config, { hasTouch = false, pid }) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, hasTouch, bypassCSP: true });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${collector.url}/?PROLIFIC_PID=${pid}`);
  return { context, page, errors };
}

/** What a slider shows: its value text, whether its thumb is hollow, its hint, its aria-valuetext. */
const sliderState = (page, sel) => page.$eval(sel, (input) => {
  const box = input.closest('.answer-slider');
  const hint = box.querySelector('.slider-hint');
  return {
    shown: box.querySelector('output').textContent, untouched: input.classList.contains('untouched'),
    hint: hint.hidden ? '' : hint.textContent, valuetext: input.getAttribute('aria-valuetext'),
  };
});

/**
 * Gives `value` (0, 50 or 100) on the slider `sel` by `how`: a mouse click or a touch tap at the
 * value's place on the track (the middle is where the thumb starts), or keys (Home, End, Space).
 */
async function setSlider(page, sel, value, how) {
  const before = await sliderState(page, sel);
  assert.equal(before.shown, '—', `${sel} starts unanswered`);
  assert.ok(before.untouched && /Not answered yet/.test(before.hint) && before.valuetext === 'not answered yet', `${sel} says it is not answered: ${JSON.stringify(before)}`);
  if (how === 'keyboard') {
    await page.focus(sel);
    await page.keyboard.press(value === 0 ? 'Home' : value === 100 ? 'End' : ' ');
  } else {
    const box = await (await page.$(sel)).boundingBox();
    // The thumb's centre reaches the ends of the track half a thumb in: these clamp to 0 and 100.
    const x = box.x + (value === 0 ? 1 : value === 100 ? box.width - 1 : box.width / 2);
    const y = box.y + box.height / 2;
    if (how === 'touch') await page.touchscreen.tap(x, y); else await page.mouse.click(x, y);
  }
  const after = await sliderState(page, sel);
  assert.deepEqual(after, { shown: String(value), untouched: false, hint: '', valuetext: null }, `${sel} answered ${value} by ${how}`);
}

async function press(page, sel, how) {
  if (how === 'touch') await page.tap(sel); else await page.click(sel);
}

for (const how of ['mouse', 'touch', 'keyboard']) {
  test(`every kind of slider takes 0, 50 and 100 by ${how}, the starting position too`, async () => {
    const pid = `slider-${how}-${Date.now()}`;
    const { page, errors } = await open(sliderStudy(), { hasTouch: how === 'touch', pid });
    await waitScreen(page, 'consent');
    await press(page, '#consent-agree', how);
    await waitScreen(page, 'questionnaire');
    await press(page, '[data-item="gender"] label', how);
    await press(page, '#q-submit', how);
    await waitScreen(page, 'instructions');
    await press(page, '#page-continue', how);
    const values = [0, 50, 100]; // mission m gives values[m] on every slider
    for (let m = 0; m < 3; m++) {
      const v = values[m];
      for (const screen of ['preference', 'initial-trust']) {
        await waitScreen(page, screen);
        assert.equal(await page.isDisabled('#slider-continue'), true, 'Continue waits for an answer');
        if (m === 0 && how === 'mouse') await shot(page, `forms-unanswered-${screen}`);
        await setSlider(page, 'main input[type=range]', v, how);
        assert.equal(await page.isDisabled('#slider-continue'), false, `${screen}: ${v} by ${how} is an answer`);
        await press(page, '#slider-continue', how);
      }
      await page.waitForFunction(() => document.querySelector('#app').dataset.phase === 'decide');
      await press(page, '#choose-use', how);
      await page.waitForSelector('dialog[open] input[type=range]');
      if (m === 0 && how === 'mouse') await shot(page, 'forms-unanswered-feedback');
      assert.equal(await page.isDisabled('#feedback-continue'), true);
      await setSlider(page, 'dialog[open] input[type=range]', v, how);
      await press(page, '#feedback-continue', how);
      await waitScreen(page, 'mission-summary');
      await press(page, '#page-continue', how);
      await waitScreen(page, 'questionnaire');
      if (m === 0 && how === 'mouse') await shot(page, 'forms-unanswered-questionnaire');
      for (const id of ['muir_1', 'muir_2']) await setSlider(page, `[data-item="${id}"] input[type=range]`, v, how);
      await press(page, '#q-submit', how);
    }
    await waitScreen(page, 'debrief');
    assert.deepEqual(errors, []);

    // What the collector stored: each slider's value, mission by mission.
    const s = await until(async () => {
      const found = (await exportJson(collector)).sessions.find((x) => x.participant.id === pid);
      return found && found.records.filter((r) => r.kind === 'mission_summary').length === 3 ? found : null;
    }, { what: 'three mission summaries' });
    const data = (kind) => s.records.filter((r) => r.kind === kind).map((r) => r.data);
    for (let m = 0; m < 3; m++) {
      const v = values[m];
      const summary = data('mission_summary').find((x) => x.mission === m);
      assert.equal(summary.reported_health_weight, v / 100, `mission ${m}: preference ${v} by ${how}`);
      assert.equal(summary.initial_trust_rating, v / 100, `mission ${m}: initial trust ${v} by ${how}`);
      assert.deepEqual(data('trial').filter((t) => t.mission === m).map((t) => t.trust_rating), [v / 100], `mission ${m}: feedback trust ${v} by ${how}`);
      const muir = data('questionnaire').find((q) => q.instrument === 'muir_trust' && q.mission === m);
      assert.deepEqual(muir.items.map((i) => i.value), [v, v], `mission ${m}: Muir items ${v} by ${how}`);
    }
  });
}

test('Enter and arrows at an end answer too; a later change follows the answer', async () => {
  const { page } = await open(sliderStudy(), { pid: `slider-keys-${Date.now()}` });
  await waitScreen(page, 'consent');
  await page.click('#consent-agree');
  await waitScreen(page, 'questionnaire');
  await page.click('[data-item="gender"] label');
  await page.click('#q-submit');
  await waitScreen(page, 'instructions');
  await page.click('#page-continue');
  await waitScreen(page, 'preference');
  const sel = 'main input[type=range]';
  await page.focus(sel);
  await page.keyboard.press('Enter');
  assert.equal((await sliderState(page, sel)).shown, '50', 'Enter takes the value shown');
  await page.keyboard.press('ArrowRight');
  assert.equal((await sliderState(page, sel)).shown, '51');
  await page.click('#slider-continue');
  await waitScreen(page, 'initial-trust');
  await page.focus(sel);
  for (let i = 0; i < 30; i++) await page.keyboard.press('PageDown'); // to 0, then presses that move nothing
  assert.equal((await sliderState(page, sel)).shown, '0');
  assert.equal(await page.isDisabled('#slider-continue'), false);
});

/** The forms study: the example questionnaire (pages of 2, an "other" option, an attention check) after a one-item demographics. */
function formsStudy() {
  const c = sliderStudy();
  c.pre_questionnaires = [structuredClone(EXAMPLE)];
  return c;
}

/** Each visible item's message and whether its control says it is invalid. */
const itemErrors = (page) => page.$$eval('[data-item]:not([hidden])', (els) => els.map((el) => {
  const msg = el.querySelector('.item-error');
  const invalid = el.matches('[aria-invalid="true"]') || !!el.querySelector('[aria-invalid="true"]');
  const describedBy = [el, ...el.querySelectorAll('input')].some((x) => (x.getAttribute('aria-describedby') ?? '').split(' ').includes(msg.id));
  return { id: el.dataset.item, message: msg.hidden ? '' : msg.textContent, invalid, describedBy };
}));

test('a paged questionnaire: errors beside each item, cleared when fixed; Back keeps answers; one record with "other" text and the attention check', async () => {
  const pid = `forms-${Date.now()}`;
  const { page, errors } = await open(formsStudy(), { pid });
  await waitScreen(page, 'consent');
  await page.click('#consent-agree');
  await waitScreen(page, 'questionnaire');
  await page.click('[data-item="gender"] label');
  await page.click('#q-submit');
  await page.waitForSelector('#q-page');

  // Page 1: the Likert item and the attention check.
  assert.match(await page.textContent('#q-page'), /^Page 1 of 3 \(questions 1 to 2 of 6\)$/);
  assert.equal(await page.isHidden('#q-back'), true, 'no Back on the first page');
  assert.equal(await page.textContent('#q-submit'), 'Next');
  assert.deepEqual((await itemErrors(page)).map((e) => e.id), ['robot_experience', 'attention_1'], 'two items to a page');
  await page.click('#q-submit');
  let errs = await itemErrors(page);
  assert.deepEqual(errs, [
    { id: 'robot_experience', message: 'Please choose one of the points.', invalid: true, describedBy: true },
    { id: 'attention_1', message: 'Please choose one of the points.', invalid: true, describedBy: true },
  ]);
  assert.match(await page.textContent('#q-error'), /the 2 highlighted questions/);
  await shot(page, 'forms-errors-required');
  assert.deepEqual(await seriousA11yViolations(page), [], 'axe on the errors');
  await page.click('[data-item="robot_experience"] .likert-point:nth-child(4) label');
  errs = await itemErrors(page);
  assert.deepEqual(errs.map((e) => [e.id, e.message, e.invalid]), [['robot_experience', '', false], ['attention_1', 'Please choose one of the points.', true]], 'fixed at once, the other still shown');
  assert.match(await page.textContent('#q-error'), /the highlighted question:/);
  await page.click('[data-item="attention_1"] .likert-point:nth-child(4) label'); // not the expected 2
  assert.equal(await page.textContent('#q-error'), '', 'nothing left to fix on the page');
  await page.click('#q-submit');

  // Page 2: the choice with "other" and the number.
  await page.waitForFunction(() => document.querySelector('#q-page').textContent.startsWith('Page 2 of 3'));
  assert.deepEqual((await itemErrors(page)).map((e) => e.id), ['device', 'age']);
  assert.equal(await page.isVisible('[data-item="device"] .other-box'), false, 'no text box until "other" is chosen');
  await page.click('[data-item="device"] .choice:nth-child(4) label');
  assert.equal(await page.isVisible('[data-item="device"] .other-box'), true);
  await page.click('#q-submit');
  assert.deepEqual((await itemErrors(page)).map((e) => e.message), ['Please describe your answer in the box under "Something else".', 'Please enter a number from 18 to 99.']);
  await page.type('[data-item="age"] input', '5');
  await page.click('#q-submit');
  errs = await itemErrors(page);
  assert.deepEqual(errs.map((e) => [e.id, e.message]), [
    ['device', 'Please describe your answer in the box under "Something else".'],
    ['age', 'Enter a whole number from 18 to 99.'],
  ]);
  await shot(page, 'forms-errors-other-range');
  assert.deepEqual(await seriousA11yViolations(page), [], 'axe on the other box and range error');
  await page.fill('[data-item="age"] input', '');
  await page.type('[data-item="age"] input', '3e');
  assert.equal((await itemErrors(page))[1].message, 'Enter a number, using digits only (for example 34).', 'a message shown follows the answer: the format');
  await page.fill('[data-item="age"] input', '34.5');
  assert.equal((await itemErrors(page))[1].message, 'Enter a whole number from 18 to 99.');
  await page.fill('[data-item="age"] input', '34');
  assert.deepEqual((await itemErrors(page)).map((e) => e.message), ['Please describe your answer in the box under "Something else".', ''], 'fixed as typed');
  await page.type('[data-item="device"] .other-box input', 'A phone');
  assert.deepEqual((await itemErrors(page)).map((e) => e.message), ['', '']);
  await shot(page, 'forms-other-text');

  // Back to page 1: the answers are kept; then forward again.
  await page.click('#q-back');
  await page.waitForFunction(() => document.querySelector('#q-page').textContent.startsWith('Page 1 of 3'));
  assert.equal(await page.isChecked('[data-item="robot_experience"] .likert-point:nth-child(4) input'), true, 'Back keeps answers');
  await page.click('#q-submit');
  await page.waitForFunction(() => document.querySelector('#q-page').textContent.startsWith('Page 2 of 3'));
  assert.equal(await page.inputValue('[data-item="age"] input'), '34', 'Next keeps answers');
  assert.equal(await page.inputValue('[data-item="device"] .other-box input'), 'A phone');
  await page.click('#q-submit');

  // Page 3: the slider (unanswered until touched) and an optional text.
  await page.waitForFunction(() => document.querySelector('#q-page').textContent.startsWith('Page 3 of 3'));
  assert.equal(await page.textContent('#q-submit'), 'Continue');
  await shot(page, 'forms-page-3');
  await page.click('#q-submit');
  assert.deepEqual((await itemErrors(page)).map((e) => [e.id, e.message]), [['robot_comfort', 'Please give your answer on the slider.'], ['comments', '']], 'optional text: no message');
  const box = await (await page.$('[data-item="robot_comfort"] input')).boundingBox();
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2); // the middle, where the thumb starts
  assert.deepEqual((await itemErrors(page)).map((e) => e.message), ['', '']);
  await page.click('#q-submit');
  await waitScreen(page, 'instructions');
  assert.deepEqual(errors, []);

  const s = await until(async () => (await exportJson(collector)).sessions.find((x) => x.participant.id === pid
    && x.records.some((r) => r.kind === 'questionnaire' && r.data.instrument === 'custom')), { what: 'the custom questionnaire' });
  const qs = s.records.filter((r) => r.kind === 'questionnaire' && r.data.instrument === 'custom');
  assert.equal(qs.length, 1, 'one record for the three pages');
  const q = qs[0].data;
  assert.ok(q.duration_ms > 0);
  const items = Object.fromEntries(q.items.map((i) => [i.id, i]));
  assert.deepEqual(q.items.map((i) => i.id), EXAMPLE.items.map((i) => i.id), 'every item, in order');
  assert.equal(items.robot_experience.value, 4);
  assert.deepEqual(items.attention_1.attention, { expected: 2, passed: false });
  assert.equal(items.attention_1.value, 4);
  assert.equal(items.robot_experience.attention, undefined, 'only the check carries a result');
  assert.equal(items.device.value, 'other');
  assert.equal(items.device.other_text, 'A phone');
  assert.equal(items.age.value, 34);
  assert.equal(items.robot_comfort.value, 50);
  assert.equal(items.comments.value, null);

  const res = await fetch(`${collector.url}/api/v1/export?format=csv&table=questionnaires`, { headers: { authorization: `Bearer ${collector.token}` } });
  const lines = (await res.text()).trim().split('\n').map((l) => l.split(','));
  const header = lines[0];
  const row = (id) => lines.find((l) => l[header.indexOf('item_id')] === id && l[header.indexOf('participant_id')] === pid);
  assert.equal(row('attention_1')[header.indexOf('attention_expected')], '2');
  assert.equal(row('attention_1')[header.indexOf('attention_passed')], 'false');
  assert.equal(row('device')[header.indexOf('other_text')], 'A phone');
  assert.equal(row('age')[header.indexOf('attention_passed')], '');
});

test('an "other" option not chosen records no text; a passed check says so; the study-level page size applies', async () => {
  const c = formsStudy();
  delete c.pre_questionnaires[0].page_size;
  c.questionnaire_page_size = 3;
  const pid = `forms-other-${Date.now()}`;
  const { page } = await open(c, { pid });
  await waitScreen(page, 'consent');
  await page.click('#consent-agree');
  await waitScreen(page, 'questionnaire');
  await page.click('[data-item="gender"] label');
  await page.click('#q-submit');
  await page.waitForSelector('#q-page');
  assert.match(await page.textContent('#q-page'), /^Page 1 of 2 \(questions 1 to 3 of 6\)$/);
  await page.click('[data-item="robot_experience"] .likert-point:nth-child(1) label');
  await page.click('[data-item="attention_1"] .likert-point:nth-child(2) label');
  await page.click('[data-item="device"] .choice:nth-child(4) label');
  await page.type('[data-item="device"] .other-box input', 'typed, then changed my mind');
  await page.click('[data-item="device"] .choice:nth-child(1) label');
  assert.equal(await page.isVisible('[data-item="device"] .other-box'), false);
  await page.click('#q-submit');
  await page.waitForFunction(() => document.querySelector('#q-page').textContent.startsWith('Page 2 of 2'));
  await page.type('[data-item="age"] input', '40');
  await page.focus('[data-item="robot_comfort"] input');
  await page.keyboard.press('End');
  await page.click('#q-submit');
  await waitScreen(page, 'instructions');
  const s = await until(async () => (await exportJson(collector)).sessions.find((x) => x.participant.id === pid
    && x.records.some((r) => r.kind === 'questionnaire' && r.data.instrument === 'custom')), { what: 'the custom questionnaire' });
  const items = Object.fromEntries(s.records.find((r) => r.kind === 'questionnaire' && r.data.instrument === 'custom').data.items.map((i) => [i.id, i]));
  assert.equal(items.device.value, 'laptop');
  assert.equal(items.device.other_text, undefined, 'the text of an option no longer chosen is not recorded');
  assert.deepEqual(items.attention_1.attention, { expected: 2, passed: true });
  assert.equal(items.robot_comfort.value, 100);
});

test('the simulated participant gets through a paged questionnaire with an "other" option', async () => {
  const c = formsStudy();
  c.allow_simulation = true;
  c.pre_questionnaires[0].items[2].options = c.pre_questionnaires[0].items[2].options.filter((o) => o.other || o.value === 'laptop');
  const pid = `forms-sim-${Date.now()}`;
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(c) }));
  await trackScreens(context, { stopSimAt: ['instructions'] });
  const page = await context.newPage();
  await page.goto(`${collector.url}/?PROLIFIC_PID=${pid}&simulate=1&speed=50&sim_seed=4`);
  await waitScreen(page, 'instructions');
  const s = await until(async () => (await exportJson(collector)).sessions.find((x) => x.participant.id === pid
    && x.records.some((r) => r.kind === 'questionnaire' && r.data.instrument === 'custom')), { what: 'the custom questionnaire' });
  const q = s.records.find((r) => r.kind === 'questionnaire' && r.data.instrument === 'custom').data;
  assert.equal(q.items.length, 6);
  const device = q.items.find((i) => i.id === 'device');
  assert.ok(device.value === 'laptop' || device.other_text === 'simulated', JSON.stringify(device));
});
