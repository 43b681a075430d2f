// A study in another language (docs/study.md, "Translating a study"): the interface strings'
// catalogue (web/app/strings.js) and its formats; the config check of `locale`, `strings` and
// `choice_keys`; the shipped German study (web/studies/default.de.json) played through by the
// simulated participant with no English string of the catalogue on any screen; a right-to-left
// study (a short pseudo-translation) laid out with dir="rtl"; axe-core on both.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import init, { Study, studyDesign } from '../../web/pkg/trustaware.js';
import { missingStrings, validateConfig } from '../../web/app/config.js';
import { STRINGS, fill, formatClock, formatNumber, formatPercent, t, textDirection, useStudyStrings } from '../../web/app/strings.js';
import { launchBrowser, seriousA11yViolations, tempDir, WEB } from './harness.mjs';
import { exportJson, freePort, serverStudy, shortStudy, shot, startCollectorAt, trackScreens, until, watchErrors } from './study-helpers.mjs';
import { stringsTable } from '../../scripts/strings-table.mjs';

const read = (f) => JSON.parse(readFileSync(join(WEB, 'studies', f), 'utf8'));
const DEFAULT = read('default.json');
const GERMAN = read('default.de.json');
await init({ module_or_path: readFileSync(join(WEB, 'pkg', 'trustaware_bg.wasm')) });
const check = (c) => validateConfig(c, { Study, design: studyDesign() });
const fields = (c) => check(c).map((p) => p.field);

let browser;
before(async () => { browser = await launchBrowser(); });
after(async () => { await browser?.close(); useStudyStrings({}); });

test('t(): the English default, a study\'s override, numbers and the clock as the locale writes them', () => {
  useStudyStrings({});
  assert.equal(t('hud.site_of', { site: 3, num_sites: 40 }), '3 of 40');
  assert.equal(fill('{n} points', { n: 1400.25 }), '1,400.3 points', 'English: grouped, one decimal');
  assert.equal(formatPercent(0.42), '42%');
  assert.equal(formatClock(61.2), '1:02', 'rounded up, m:ss');
  useStudyStrings({ locale: 'de-DE', strings: { 'hud.site_of': '{site} von {num_sites}' } });
  assert.equal(t('hud.site_of', { site: 3, num_sites: 40 }), '3 von 40');
  assert.equal(t('button.back'), 'Back', 'a key the study leaves out is English');
  assert.equal(fill('{n} Punkte', { n: 1400.25 }), '1.400,3 Punkte', 'German: 1.400,3');
  assert.match(formatPercent(0.42), /^42\s%$/u, 'German writes a (no-break) space before %');
  assert.equal(formatNumber(2.5), '2,5');
  // Arabic (Egypt) writes Arabic-Indic digits: the clock uses them too.
  useStudyStrings({ locale: 'ar-EG' });
  assert.equal(formatClock(61.2), '١:٠٢');
  useStudyStrings({});
  assert.throws(() => t('no.such_key'), /no interface string "no\.such_key"/);
  for (const [locale, dir] of [['ar', 'rtl'], ['he-IL', 'rtl'], ['fa', 'rtl'], ['ur', 'rtl'], ['de-DE', 'ltr'], ['en', 'ltr'], ['ja', 'ltr'], ['az-Arab', 'rtl']]) {
    assert.equal(textDirection(locale), dir, locale);
  }
});

test('every catalogue key is used by the page, and the docs list every key with its English text', () => {
  const app = join(WEB, 'app');
  const files = readdirSync(app, { recursive: true }).filter((f) => f.endsWith('.js') && f !== 'strings.js');
  const source = files.map((f) => readFileSync(join(app, f), 'utf8')).join('\n');
  const unused = Object.keys(STRINGS).filter((k) => !source.includes(`'${k}'`));
  assert.deepEqual(unused, [], 'keys no page code names (dead strings)');
  const doc = readFileSync(join(WEB, '..', 'docs', 'study.md'), 'utf8');
  assert.ok(doc.includes(stringsTable()), 'docs/study.md holds the current table: run node scripts/strings-table.mjs --write');
});

test('the config check: unknown string keys, placeholders, a bad locale, clashing or reserved choice keys; missing keys listed', () => {
  assert.deepEqual(check(GERMAN), [], 'the German study is valid');
  assert.deepEqual(missingStrings(GERMAN), [], 'and translates every key');
  assert.equal(GERMAN.locale, 'de-DE');
  const c = structuredClone(DEFAULT);
  c.strings = { 'button.contine': 'Weiter', 'hud.site_of': '{site} von {sites}', 'button.back': '' };
  c.locale = 'de_DE!';
  c.choice_keys = { use: 'N', without: 'n', undo: 'Z' };
  const problems = check(c);
  const reason = (f) => problems.find((p) => p.field === f)?.reason ?? '';
  assert.match(reason('strings.button.contine'), /unknown field/);
  assert.match(reason('strings.hud.site_of'), /unknown placeholder \{sites\}; this text may use \{site\} \{num_sites\}/);
  assert.match(reason('strings.button.back'), /must be text, not empty/);
  assert.match(reason('locale'), /BCP 47/);
  assert.match(reason('choice_keys.without'), /same key as choice_keys.use/);
  assert.match(reason('choice_keys.undo'), /unknown field/);
  for (const [key, why] of [['Enter', /used by the page itself/], [' ', /used by the page itself/], ['Tab', /used by the page itself/], ['UU', /one letter or digit/], [7, /one letter or digit/], ['Shift', /one letter or digit/]]) {
    assert.match(check({ ...DEFAULT, choice_keys: { use: key } }).find((p) => p.field === 'choice_keys.use')?.reason ?? '', why, JSON.stringify(key));
  }
  assert.deepEqual(fields({ ...DEFAULT, choice_keys: { use: 'ArrowLeft', without: 'ArrowRight' } }), [], 'arrow keys are allowed');
  assert.deepEqual(fields({ ...DEFAULT, choice_keys: { use: 'J' } }), [], 'J with the default N');
  assert.deepEqual(fields({ ...DEFAULT, locale: 'he' }), [], 'a valid locale');
  // A translation that leaves keys out: valid, and each missing key listed with its English.
  const partial = structuredClone(GERMAN);
  delete partial.strings['button.back'];
  delete partial.strings['feedback.paused'];
  assert.deepEqual(check(partial), []);
  assert.deepEqual(missingStrings(partial).map((p) => p.field), ['strings.button.back', 'strings.feedback.paused']);
  assert.match(missingStrings(partial)[0].reason, /missing for locale de-DE: shown in English \("Back"\)/);
  assert.deepEqual(missingStrings(DEFAULT), [], 'an English study needs no strings');
  // The instructions may name the keys; another placeholder is refused as before.
  const k = structuredClone(DEFAULT);
  k.instructions.paragraphs[0] = 'Press {use_key} or {without_key}, not {undo_key}.';
  assert.deepEqual(fields(k), ['instructions.paragraphs[0]']);
});

/**
 * The English texts the German study must never show: each catalogue string's literal parts
 * (between placeholders) that the German translation does not share, of three or more
 * characters with a letter.
 */
function englishFragments() {
  const out = new Set();
  for (const [key, en] of Object.entries(STRINGS)) {
    if (GERMAN.strings[key] === en) continue;
    for (const part of en.split(/\{\w+\}/)) {
      const p = part.trim();
      if (p.length >= 3 && /\p{L}/u.test(p) && !GERMAN.strings[key].includes(p)) out.add(p);
    }
  }
  return [...out];
}

/**
 * A browser context that collects, from the moment the study's modules start, every text the
 * page puts on screen: text nodes added or changed, and the labels screen readers read
 * (aria-label, aria-valuetext, title), into `window.__texts`.
 */
async function collectingContext(extra = {}) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, bypassCSP: true, ...extra });
  await context.addInitScript(() => {
    const texts = new Set();
    window.__texts = texts;
    const LABELS = ['aria-label', 'aria-valuetext', 'title', 'aria-keyshortcuts'];
    const take = (n) => {
      if (n.nodeType === Node.TEXT_NODE) { if (n.data.trim()) texts.add(n.data); return; }
      if (n.nodeType !== Node.ELEMENT_NODE) return;
      for (const a of LABELS) if (n.hasAttribute(a)) texts.add(n.getAttribute(a));
      if (n.textContent.trim()) texts.add(n.textContent);
      n.querySelectorAll('*').forEach((el) => { for (const a of LABELS) if (el.hasAttribute(a)) texts.add(el.getAttribute(a)); });
    };
    new MutationObserver((records) => {
      if (document.documentElement.dataset.appStarted !== 'true') return;
      for (const r of records) {
        if (r.type === 'childList') r.addedNodes.forEach(take);
        else if (r.type === 'characterData') take(r.target);
        else if (r.type === 'attributes' && r.target.hasAttribute(r.attributeName)) texts.add(r.target.getAttribute(r.attributeName));
      }
    }).observe(document, { subtree: true, childList: true, characterData: true, attributes: true, attributeFilter: ['aria-label', 'aria-valuetext', 'title'] });
  });
  return context;
}

// The collector's page config is the one the page is served (it replays the missions on it).
const GERMAN_STUDY = () => serverStudy({ studyId: GERMAN.study_id, config: shortStudy(GERMAN) });

test('the whole German study, played by the simulated participant: German on every screen, lang="de-DE", the J/N keys recorded', async () => {
  const dir = tempDir();
  const collector = await startCollectorAt(await freePort(), { db: join(dir, 'db.sqlite'), study: GERMAN_STUDY() });
  try {
    const context = await collectingContext();
    const config = shortStudy(GERMAN);
    await context.route('**/studies/default.de.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
    await trackScreens(context);
    const page = await context.newPage();
    const errors = watchErrors(page);
    const pid = `de-${Date.now()}`;
    await page.goto(`${collector.url}/?study=studies/default.de.json&simulate=1&speed=200&sim_seed=3&PROLIFIC_PID=${pid}&STUDY_ID=st&SESSION_ID=se`);
    await until(() => page.evaluate(() => document.querySelector('#app')?.dataset.screen === 'completion'), { ms: 120000, what: 'the completion screen' });
    await shot(page, 'de-completion');
    assert.equal(await page.evaluate(() => document.documentElement.lang), 'de-DE');
    assert.equal(await page.evaluate(() => document.documentElement.dir), 'ltr');
    const screens = (await page.evaluate(() => window.__screens)).map((s) => s.screen);
    for (const s of ['consent', 'questionnaire', 'instructions', 'comprehension', 'practice-done', 'preference', 'initial-trust', 'mission', 'mission-summary', 'break', 'debrief', 'completion']) {
      assert.ok(screens.includes(s), `the study showed ${s}: ${screens.join(', ')}`);
    }
    const shown = await page.evaluate(() => [...window.__texts, document.body.innerText, document.title]);
    assert.ok(shown.length > 100, `the page's texts were collected (${shown.length} different ones)`);
    const fragments = englishFragments();
    assert.ok(fragments.length > 120, `the English fragments to look for (${fragments.length})`);
    const found = fragments.filter((f) => shown.some((s) => s.includes(f)));
    assert.deepEqual(found, [], 'English interface strings on a German screen');
    // The German texts were shown (not merely no English): a few from each part of the page.
    for (const s of ['Weiter', 'Bericht der Drohne', 'Ort 1: was geschah', 'Mit RARV', 'Verbleibende Gesundheit', 'Vielen Dank!', 'Alle Antworten gespeichert']) {
      assert.ok(shown.some((x) => x.includes(s)), `shown: ${s}`);
    }
    const session = (await exportJson(collector)).sessions.find((x) => x.participant.id === pid);
    assert.ok(session?.completed, 'the session completed');
    const iface = session.records.filter((r) => r.kind === 'event' && r.data.name === 'interface').map((r) => r.data);
    assert.deepEqual(iface, [{ name: 'interface', locale: 'de-DE', choice_keys: { use: 'J', without: 'N' } }]);
    const trials = session.records.filter((r) => r.kind === 'trial');
    assert.equal(trials.length, 9, 'every site decided: half of them by the J and N keys');
    assert.deepEqual(errors, []);
  } finally {
    await collector.stop();
  }
});

test('German and right-to-left (a pseudo-translation, locale ar): the mission screen and consent laid out, dir and lang set, axe-clean', async () => {
  const dir = tempDir();
  const collector = await startCollectorAt(await freePort(), { db: join(dir, 'db.sqlite'), study: GERMAN_STUDY() });
  const rtl = shortStudy(DEFAULT);
  rtl.study_id = GERMAN.study_id;
  rtl.locale = 'ar';
  rtl.choice_keys = { use: 'ArrowRight', without: 'ArrowLeft' };
  rtl.title = 'دراسة';
  rtl.consent.title = 'الموافقة';
  rtl.strings = {
    'button.continue': 'متابعة', 'action.use': 'مع RARV', 'action.without': 'بدون RARV',
    'panel.title': 'تقرير الطائرة', 'hud.site': 'الموقع', 'hud.health': 'الصحة', 'hud.time': 'الوقت المتبقي',
    'hud.site_of': '{site} من {num_sites}', 'mission.choose': 'اختر بزر، أو اضغط {use_key} أو {without_key}.',
  };
  try {
    for (const [name, config, lang, dirAttr] of [['de', shortStudy(GERMAN), 'de-DE', 'ltr'], ['rtl', rtl, 'ar', 'rtl']]) {
      const context = await collectingContext();
      await context.route('**/studies/default.de.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
      await trackScreens(context, { stopSimAt: ['mission'] });
      const page = await context.newPage();
      const errors = watchErrors(page);
      const base = `${collector.url}/?study=studies/default.de.json&PROLIFIC_PID=${name}-${Date.now()}&STUDY_ID=st&SESSION_ID=se`;
      // Consent, as a participant opens it.
      await page.goto(base);
      await page.waitForSelector('main#app[data-screen="consent"]');
      assert.equal(await page.evaluate(() => document.documentElement.lang), lang, name);
      assert.equal(await page.evaluate(() => document.documentElement.dir), dirAttr, name);
      await shot(page, `${name}-consent`);
      assert.deepEqual(await seriousA11yViolations(page), [], `axe on the ${name} consent`);
      // The mission screen: the simulated participant gets there and hands over.
      await page.goto(`${base}&simulate=1&speed=200&sim_seed=4`);
      await page.waitForSelector('main#app[data-screen="mission"][data-phase="decide"]', { timeout: 60000 });
      await shot(page, `${name}-mission`);
      assert.deepEqual(await seriousA11yViolations(page), [], `axe on the ${name} mission screen`);
      if (name === 'rtl') {
        // Right to left: the map (first in the page's order) is on the right, the panel left of it.
        const box = (sel) => page.locator(sel).boundingBox();
        const map = await box('.map-wrap'); const panel = await box('.panel');
        assert.ok(panel.x + panel.width <= map.x + 1, `the panel is left of the map in rtl (panel ${panel.x}, map ${map.x})`);
        assert.equal(await page.locator('#choose-use kbd').textContent(), '→');
        assert.equal(await page.locator('#choose-use').getAttribute('aria-keyshortcuts'), 'ArrowRight');
        const expected = await page.evaluate(() => { const n = new Intl.NumberFormat('ar').format(1); return `${n} من ${n}`; });
        assert.equal(await page.locator('#hud-site').textContent(), expected, 'the status bar in the locale\'s digits (the practice: site 1 of 1)');
        await page.keyboard.press('ArrowLeft');
        await page.waitForSelector('dialog#feedback[open]', { timeout: 30000 });
        assert.equal(await page.locator('#feedback .recap > div:nth-child(3) dd').textContent(), 'بدون RARV', 'the ArrowLeft key chose "without"');
        await shot(page, `${name}-feedback`);
        assert.deepEqual(await seriousA11yViolations(page), [], 'axe on the rtl feedback dialog');
      } else {
        assert.equal(await page.locator('#choose-use kbd').textContent(), 'J');
        assert.equal(await page.locator('#mission-status').textContent(), 'Wählen Sie mit einer Schaltfläche oder drücken Sie J oder N.');
      }
      assert.deepEqual(errors, [], name);
      await context.close();
    }
  } finally {
    await collector.stop();
  }
});
