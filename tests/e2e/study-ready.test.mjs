// A study that is not ready to go live, in real Chromium against `trustaware serve`: a paid
// platform's participant meets the config-error list instead of a template consent or a study
// that cannot pay them; a pilot (allow_simulation) shows the same problems to the researcher as
// a flag in the header and runs; a participant who declines is told what to do on their
// platform; one who completed before (another browser) is told so before consent.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { BIN, launchBrowser, tempDir, WEB } from './harness.mjs';
import { freePort, startCollectorAt, exportJson, until, waitScreen, shot, watchErrors, shortStudy, trackScreens, serverStudy } from './study-helpers.mjs';

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
/** The default study made ready to go live: its own consent and contact, a redirect. */
function liveStudy() {
  const c = shortStudy(DEFAULT);
  c.allow_simulation = false;
  c.consent.paragraphs = ['You are invited to a study of how people work with an AI agent. Approved by the ethics board, protocol 2026-17.'];
  c.completion.redirect_url = 'https://app.prolific.com/submissions/complete?cc={code}';
  return c;
}

let browser; let collector;
before(async () => {
  browser = await launchBrowser();
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'db.sqlite'), study: serverStudy({ config: shortStudy(DEFAULT) }) });
});
after(async () => { await browser?.close(); await collector?.stop(); });

async function pageWithConfig(config) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  if (config) await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  const page = await context.newPage();
  return { context, page, errors: watchErrors(page) };
}
const problemFields = (page) => page.$$eval('.problems tbody tr td:first-child', (tds) => tds.map((td) => td.textContent));

test('a Prolific participant meets the error list, not the template consent; a pilot shows the same as a flag and runs', async () => {
  // The shipped default, unedited: its consent is the template.
  const { page, context, errors } = await pageWithConfig(null);
  await page.goto(`${collector.url}/?PROLIFIC_PID=ready-template-${Date.now()}`);
  await waitScreen(page, 'config-errors');
  assert.ok((await problemFields(page)).includes('consent.paragraphs[0]'), 'the template paragraph is named');
  assert.match(await page.textContent('main'), /ethics board approved/);
  await shot(page, 'ready-template-refused');
  await context.close();
  // A pilot (allow_simulation) of the same: consent shows, with the problems in the header.
  const pilotConfig = structuredClone(DEFAULT);
  pilotConfig.allow_simulation = true;
  const pilot = await pageWithConfig(pilotConfig);
  await pilot.page.goto(`${collector.url}/?PROLIFIC_PID=ready-pilot-${Date.now()}`);
  await waitScreen(pilot.page, 'consent');
  const flag = pilot.page.locator('#pilot-warnings');
  assert.match(await flag.locator('summary').textContent(), /Not ready to go live \(\d\)/);
  assert.equal(await flag.locator('ul').isVisible(), false, 'closed: it takes no room from the study');
  await flag.locator('summary').click();
  assert.match(await flag.locator('ul').textContent(), /consent\.paragraphs\[0\].*ethics board/s);
  await shot(pilot.page, 'ready-pilot-flag');
  // The researcher on localhost without a platform id: warned, not refused.
  const local = await pageWithConfig(null);
  await local.page.goto(`${collector.url}/`);
  await waitScreen(local.page, 'consent');
  assert.equal(await local.page.locator('#pilot-warnings').count(), 1);
  await local.context.close();
  // A study made ready has no flag.
  const ready = await pageWithConfig(liveStudy());
  await ready.page.goto(`${collector.url}/?PROLIFIC_PID=ready-live-${Date.now()}`);
  await waitScreen(ready.page, 'consent');
  assert.equal(await ready.page.locator('#pilot-warnings').count(), 0);
  await ready.context.close();
  assert.deepEqual(errors, []);
  await pilot.context.close();
});

test('a decision scale set apart from the score\'s is listed for the researcher with both break-even weights, and never refused or shown to a participant', async () => {
  const apart = liveStudy();
  apart.agent.costs = { health: 10, time: 30 };
  // A live participant from Prolific meets the study (the setting may be on purpose), without
  // the researcher's flag.
  const live = await pageWithConfig(apart);
  await live.page.goto(`${collector.url}/?PROLIFIC_PID=ready-scale-${Date.now()}`);
  await waitScreen(live.page, 'consent');
  assert.equal(await live.page.locator('#pilot-warnings').count(), 0, 'no flag for a participant');
  assert.deepEqual(live.errors, []);
  await live.context.close();
  // The researcher on localhost (no platform id): the header's flag names the field and both weights.
  const { page, context, errors } = await pageWithConfig(apart);
  await page.goto(`${collector.url}/`);
  await waitScreen(page, 'consent');
  const flag = page.locator('#pilot-warnings');
  assert.match(await flag.locator('summary').textContent(), /Not ready to go live \(1\)/);
  await flag.locator('summary').click();
  const text = await flag.locator('ul').textContent();
  assert.match(text, /agent\.costs/);
  assert.match(text, /at 0\.75, but the score participants are told and shown breaks even at 0\.5/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a drone practically never wrong is listed in a pilot\'s flag, in the words of the study module (the design check\'s part without simulation)', async () => {
  const sure = liveStudy();
  sure.allow_simulation = true;
  sure.mission.drone_concentration = 32;
  const { page, context, errors } = await pageWithConfig(sure);
  await page.goto(`${collector.url}/?PROLIFIC_PID=ready-drone-${Date.now()}`);
  await waitScreen(page, 'consent');
  const flag = page.locator('#pilot-warnings');
  assert.match(await flag.locator('summary').textContent(), /Not ready to go live \(1\)/);
  await flag.locator('summary').click();
  const item = (await flag.locator('li').allTextContents()).find((t) => t.startsWith('mission.drone_concentration'));
  assert.ok(item, 'the drone is named');
  // The same sentence `trustaware check` lists for the same config.
  const dir = tempDir();
  const file = join(dir, 'sure.json');
  writeFileSync(file, JSON.stringify(sure));
  const check = JSON.parse(execFileSync(BIN, ['check', '--study', file, '--participants', '3', '--grid', '3',
    '--replications', '1', '--pilot-participants', '3', '--format', 'json'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] }));
  const native = check.warnings.find((w) => w.field === 'mission.drone_concentration');
  assert.equal(item, `${native.field}: ${native.message}`);
  assert.match(item, /practically never wrong: a reading falls on the wrong side of 0\.5 at about 1 site in \d+ \(concentration 32\)/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a paid platform\'s participant with no code and no redirect from the endpoint is refused; the collector gives codes', async () => {
  const c = liveStudy();
  c.completion.redirect_url = '';
  c.completion.code = '';
  // The download endpoint gives no code: nobody could be paid.
  c.endpoint = { type: 'download' };
  const a = await pageWithConfig(c);
  await a.page.goto(`${collector.url}/?PROLIFIC_PID=ready-nocode-${Date.now()}`);
  await waitScreen(a.page, 'config-errors');
  assert.deepEqual(await problemFields(a.page), ['completion']);
  assert.match(await a.page.textContent('main'), /comes from Prolific.*no completion code and no redirect/s);
  await a.context.close();
  // The same on MTurk.
  const m = await pageWithConfig(c);
  await m.page.goto(`${collector.url}/?workerId=A1B2C3&assignmentId=X&hitId=Y`);
  await waitScreen(m.page, 'config-errors');
  assert.match(await m.page.textContent('main'), /Mechanical Turk/);
  await m.context.close();
  // The collector endpoint gives the code from its study file.
  const b = await pageWithConfig({ ...c, endpoint: liveStudy().endpoint });
  await b.page.goto(`${collector.url}/?PROLIFIC_PID=ready-collector-${Date.now()}`);
  await waitScreen(b.page, 'consent');
  await b.context.close();
});

test('declining on Prolific says to return the submission; the study\'s own text replaces it', async () => {
  const c = liveStudy();
  const a = await pageWithConfig(c);
  await a.page.goto(`${collector.url}/?PROLIFIC_PID=ready-decline-${Date.now()}`);
  await waitScreen(a.page, 'consent');
  await a.page.click('#consent-decline');
  await waitScreen(a.page, 'declined');
  const text = await a.page.textContent('main');
  assert.match(text, /You chose not to take part/);
  assert.match(text, /return your submission/);
  await shot(a.page, 'ready-declined-prolific');
  await a.context.close();
  c.consent.declined_on_platform = { prolific: 'Bitte geben Sie die Studie auf Prolific zurück.', redcap: 'Close this tab to go back to the REDCap survey.' };
  const b = await pageWithConfig(c);
  await b.page.goto(`${collector.url}/?PROLIFIC_PID=ready-decline2-${Date.now()}`);
  await waitScreen(b.page, 'consent');
  await b.page.click('#consent-decline');
  await waitScreen(b.page, 'declined');
  assert.match(await b.page.textContent('main'), /Bitte geben Sie/);
  assert.doesNotMatch(await b.page.textContent('main'), /return your submission/);
  // A survey platform's participant gets that platform's sentence.
  await b.page.goto(`${collector.url}/?redcap_record=ready-decline4-${Date.now()}`);
  await waitScreen(b.page, 'consent');
  await b.page.click('#consent-decline');
  await waitScreen(b.page, 'declined');
  assert.match(await b.page.textContent('main'), /back to the REDCap survey/);
  assert.doesNotMatch(await b.page.textContent('main'), /Bitte geben Sie/);
  await b.context.close();
  // A wrong type is a config error naming the field.
  c.consent.declined_on_platform = { prolific: 7, steam: 'x' };
  const bad = await pageWithConfig(c);
  await bad.page.goto(`${collector.url}/?PROLIFIC_PID=ready-decline3`);
  await waitScreen(bad.page, 'config-errors');
  assert.deepEqual((await problemFields(bad.page)).sort(), ['consent.declined_on_platform.prolific', 'consent.declined_on_platform.steam']);
  await bad.context.close();
});

test('a participant who completed in another browser is told so before consent, and no session is opened', async () => {
  const pid = `ready-returning-${Date.now()}`;
  // The earlier attempt, completed in another browser: the page's simulated participant plays
  // it to the end (made-up records no longer complete a session: the collector replays them).
  const earlier = await pageWithConfig(shortStudy(DEFAULT));
  await earlier.page.goto(`${collector.url}/?simulate=1&speed=200&sim_seed=4&PROLIFIC_PID=${pid}`);
  await waitScreen(earlier.page, 'completion', 120000);
  await earlier.context.close();
  // A new browser, the same participant (the id typed with another case).
  const { page, context, errors } = await pageWithConfig(liveStudy());
  await trackScreens(context);
  await page.goto(`${collector.url}/?PROLIFIC_PID=${pid.toUpperCase()}`);
  await waitScreen(page, 'already-completed');
  const screens = await page.evaluate(() => window.__screens.map((x) => x.screen));
  assert.ok(!screens.includes('consent'), `consent was never shown: ${screens}`);
  assert.match(await page.textContent('main'), /already completed this study/);
  const ex = await until(async () => exportJson(collector), { what: 'the export' });
  assert.equal(ex.sessions.filter((x) => x.participant.id.toLowerCase() === pid).length, 1, 'no new session');
  assert.deepEqual(errors, []);
  await context.close();
});
