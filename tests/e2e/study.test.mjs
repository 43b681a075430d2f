// End-to-end tests of the study site in real headless Chromium, against `trustaware serve`:
// a whole simulated study -> the export; the collector stopped and restarted mid-mission; a
// reload mid-mission; an already-completed participant. Screenshots go to tests/e2e/artifacts/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { launchBrowser, tempDir, WEB } from './harness.mjs';
import { freePort, startCollectorAt, exportJson, until, waitScreen, shot, watchErrors } from './study-helpers.mjs';

const SPEED = 200;
let browser;
before(async () => { browser = await launchBrowser(); });
after(async () => { await browser?.close(); });

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
/** The default study's search times (without, with the RARV) and health loss, from its config. */
const { search_time_s: SEARCH_S, rarv_deploy_s: RARV_S, health_loss: LOSS } = DEFAULT.mission;

async function newPage() {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, acceptDownloads: true });
  // The default study as a pilot runs it: simulation allowed (a deployed study ignores ?simulate=1).
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify({ ...DEFAULT, allow_simulation: true }) }));
  const page = await context.newPage();
  return { context, page, errors: watchErrors(page) };
}

const screen = (page) => page.evaluate(() => document.querySelector('#app').dataset.screen);

function sessionFor(exported, pid) {
  return exported.sessions.find((s) => s.participant.id === pid);
}

/** Checks the records of one completed session; returns them by kind. */
function checkSession(s, speed = SPEED) {
  const byKind = {};
  for (const r of s.records) (byKind[r.kind] ??= []).push(r);
  // Records form one contiguous stream 0..n with no duplicates.
  const seqs = s.records.map((r) => r.seq).sort((a, b) => a - b);
  assert.deepEqual(seqs, seqs.map((_, i) => i), 'seqs are 0..n without gaps or duplicates');
  const trials = byKind.trial.map((r) => r.data);
  assert.equal(trials.length, 120, '3 missions x 40 trials');
  for (let m = 0; m < 3; m++) {
    const t = trials.filter((x) => x.mission === m);
    assert.deepEqual(t.map((x) => x.site), [...Array(40).keys()], `mission ${m}: sites 0..39 once each`);
    assert.ok(t.every((x) => x.strategy === s.condition_order[m]), `mission ${m} ran ${s.condition_order[m]}`);
    assert.equal(t.filter((x) => x.threat).length, 23, `mission ${m}: 23 threats of 40`);
    for (let i = 1; i < t.length; i++) {
      assert.equal(t[i].health_before, t[i - 1].health_after, 'health carries over between sites');
      assert.ok(t[i].time_before_s >= t[i - 1].time_after_s, 'the clock carries over between sites (plus the decision time)');
      assert.ok(Math.abs(t[i].time_after_s - t[i].time_before_s - (t[i].action === 1 ? SEARCH_S + RARV_S : SEARCH_S)) < 1e-6, 'a search costs search_time_s, rarv_deploy_s more with the RARV');
    }
  }
  const meta = byKind.session_meta.at(-1).data;
  assert.deepEqual(meta.condition_order, s.condition_order, 'the page ran the order the collector assigned');
  assert.equal(meta.simulated, true);
  assert.equal(meta.speed, speed);
  assert.match(meta.config_hash, /^sha256:[0-9a-f]{64}$/);
  const instruments = byKind.questionnaire.map((r) => `${r.data.instrument}${r.data.mission ?? ''}`).sort();
  assert.deepEqual(instruments, ['decision_style', 'demographics', 'muir_trust0', 'muir_trust1', 'muir_trust2',
    'nasa_tlx0', 'nasa_tlx1', 'nasa_tlx2', 'personality', 'propensity_to_trust',
    'reliance_intentions0', 'reliance_intentions1', 'reliance_intentions2']);
  const muir = byKind.questionnaire.find((r) => r.data.instrument === 'muir_trust').data;
  assert.equal(muir.items.length, 9);
  assert.ok(muir.items.every((it) => it.value >= 0 && it.value <= 100 && it.max === 100));
  // Scoring keys travel with the answers: the Mini-IPIP's reverse-keyed items and subscales.
  const ipip = byKind.questionnaire.find((r) => r.data.instrument === 'personality').data;
  assert.equal(ipip.items.filter((it) => it.reverse === true).length, 11);
  assert.deepEqual([...new Set(ipip.items.map((it) => it.subscale))].sort(),
    ['agreeableness', 'conscientiousness', 'extraversion', 'intellect', 'neuroticism']);
  // The simulated participant is one person: the same w_h and theta in every mission, the
  // slider reporting w_h within its noise (trustaware::sim::PREFERENCE_NOISE = 0.05).
  const people = byKind.event.filter((r) => r.data.name === 'simulated_participant' && r.data.reported_preference !== null).map((r) => r.data);
  assert.ok(people.length >= 3, 'one per mission (more after a reload on the preference screen)');
  for (const p of people) {
    assert.equal(p.health_weight, people[0].health_weight, 'one w_h');
    assert.deepEqual(p.trust_params, people[0].trust_params, 'one theta');
    assert.ok(Math.abs(p.reported_preference - p.health_weight) <= 0.055, `reported ${p.reported_preference} ~ w_h ${p.health_weight}`);
  }
  const summaries = byKind.mission_summary.map((r) => r.data).sort((a, b) => a.mission - b.mission);
  assert.equal(summaries.length, 3);
  summaries.forEach((sum, m) => {
    const t = trials.filter((x) => x.mission === m);
    const start = byKind.event.filter((r) => r.data.name === 'mission_start' && r.data.mission === m).at(-1).data;
    assert.ok(sum.initial_trust_rating >= 0 && sum.initial_trust_rating <= 1, 'the summary has the pre-mission rating');
    assert.equal(sum.initial_trust_rating, start.initial_trust_rating, 'the same rating as the mission_start event');
    assert.equal(sum.strategy, s.condition_order[m]);
    assert.equal(sum.sites, 40);
    assert.equal(sum.agreements, t.filter((x) => x.followed).length, 'agreements = followed trials');
    const avg = t.reduce((a, x) => a + x.trust_rating, 0) / 40;
    assert.ok(Math.abs(sum.average_trust - avg) < 1e-9, 'average trust = mean of the ratings');
    assert.equal(sum.end_trust, t[39].trust_rating);
    assert.ok(Math.abs(sum.health_left_pct - t[39].health_after) < 1e-9);
    const w = sum.reported_health_weight;
    assert.ok(people.some((p) => p.reported_preference === w), 'the reported weight is what the simulated participant set');
    assert.ok(Math.abs(sum.performance - (w * sum.health_left_pct + (1 - w) * (100 - sum.time_spent_pct))) < 1e-3, 'performance = w*health% + (1-w)*(100-time%)');
  });
  return byKind;
}

test('a whole study with a simulated participant reaches the export; a returning participant is told they completed', async () => {
  const dir = tempDir();
  const collector = await startCollectorAt(await freePort(), { db: join(dir, 'db.sqlite') });
  try {
    const { page, errors } = await newPage();
    const pid = `sim-${Date.now()}`;
    await page.goto(`${collector.url}/?simulate=1&speed=${SPEED}&sim_seed=11&PROLIFIC_PID=${pid}&STUDY_ID=st1&SESSION_ID=se1`);
    // Screenshots of the screens as the simulated participant passes them.
    const seen = new Set();
    await until(async () => {
      const name = await screen(page).catch(() => null);
      if (name && !seen.has(name)) { seen.add(name); await shot(page, `sim-${name}`).catch(() => {}); }
      return name === 'completion';
    }, { ms: 60000, every: 20, what: 'the completion screen' });
    assert.ok(seen.has('mission'), 'the mission screen was seen');
    assert.equal(await page.textContent('#save-status'), 'All responses saved');
    const exported = await exportJson(collector);
    const s = sessionFor(exported, pid);
    assert.ok(s, 'the session is in the export');
    assert.equal(s.completed, true);
    assert.equal(s.participant.platform, 'prolific');
    assert.equal(s.participant.simulated, true, 'the data are marked simulated');
    const byKind = checkSession(s);
    assert.deepEqual(byKind.session_meta[0].data.platform_ids, { PROLIFIC_PID: pid, STUDY_ID: 'st1', SESSION_ID: 'se1' });
    const trial = byKind.trial[0].data;
    for (const f of ['reading', 'threat', 'recommendation', 'action', 'followed', 'health_before', 'health_after', 'time_before_s', 'time_after_s', 'response_time_ms', 'trust_rating']) {
      assert.ok(f in trial, `trial has ${f}`);
    }
    assert.equal(trial.agent.posterior.length, 21);
    assert.equal(trial.agent.q.length, 2);
    assert.deepEqual(errors, []);

    // The same participant id in a fresh browser: told they already completed, before consent.
    const again = await newPage();
    await again.page.goto(`${collector.url}/?PROLIFIC_PID=${pid}`);
    await waitScreen(again.page, 'already-completed');
    assert.equal(await again.page.locator('#consent-agree').count(), 0, 'no consent asked');
    assert.match(await again.page.textContent('h1'), /already completed/);
    await shot(again.page, 'already-completed');
    const after = sessionFor(await exportJson(collector), pid);
    assert.equal(after.records.length, s.records.length, 'nothing was added for the returning participant');
  } finally {
    await collector.stop();
  }
});

test('the collector stopped mid-mission and started again later: nothing lost or duplicated', async () => {
  const dir = tempDir();
  const db = join(dir, 'db.sqlite');
  const port = await freePort();
  let collector = await startCollectorAt(port, { db });
  try {
    const { page } = await newPage();
    const pid = `outage-${Date.now()}`;
    await page.goto(`${collector.url}/?simulate=1&speed=${SPEED / 4}&sim_seed=12&PROLIFIC_PID=${pid}`);
    await until(async () => {
      const s = sessionFor(await exportJson(collector), pid);
      return s && s.records.filter((r) => r.kind === 'trial').length >= 5;
    }, { what: '5 trials stored', every: 50 });
    await collector.stop('SIGKILL');
    // The page keeps going; records queue in the browser and the indicator says so.
    await until(async () => /retrying|Cannot reach/.test(await page.textContent('#save-status')), { what: 'the retrying indicator' });
    await shot(page, 'saving-retrying');
    const queuedDuringOutage = await until(async () => {
      const n = await page.evaluate(() => window.trustaware.queue.pending);
      return n >= 10 ? n : 0;
    }, { what: '10 records queued during the outage' });
    assert.ok(queuedDuringOutage >= 10);
    collector = await startCollectorAt(port, { db });
    await until(async () => (await screen(page)) === 'completion', { ms: 90000, what: 'the completion screen after the restart' });
    const s = sessionFor(await exportJson(collector), pid);
    assert.equal(s.completed, true);
    checkSession(s, SPEED / 4);
    const stored = await page.evaluate(() => window.trustaware.queue.pending);
    assert.equal(stored, 0, 'nothing left in the browser queue');
  } finally {
    await collector.stop();
  }
});

test('a reload mid-mission resumes at the same site with the same clock and the agent restored', async () => {
  const dir = tempDir();
  const collector = await startCollectorAt(await freePort(), { db: join(dir, 'db.sqlite') });
  try {
    const { page, errors } = await newPage();
    const pid = `reload-${Date.now()}`;
    const base = `${collector.url}/?PROLIFIC_PID=${pid}&speed=${SPEED / 4}`;
    await page.goto(`${base}&simulate=1&sim_seed=13`);
    const key = `trustaware:v1:value-alignment-trust:prolific:${pid}:state`;
    // The saved mission is its log (trustaware::mission::MissionSnapshot): a `rate` step per site.
    const sitesDone = (st) => (st?.engine?.log ?? []).filter((x) => x.rate).length;
    await until(async () => page.evaluate((k) => ((JSON.parse(localStorage.getItem(k) ?? '{}').missions?.[1]?.engine?.log ?? []).filter((x) => x.rate).length) >= 7, key), { what: 'mission 2, site 8', every: 20 });
    // Freeze the page (the simulated participant and every timer, so nothing saves any more),
    // then read what it saved: the state the reload must resume from.
    await page.evaluate(() => { window.trustaware.sim.stop(); window.trustaware.timers.cancelAll(); });
    const saved = await page.evaluate((k) => JSON.parse(localStorage.getItem(k)), key);
    const shownBefore = await page.evaluate(() => ({
      health: document.getElementById('hud-health').textContent,
      recommendation: document.querySelector('#app').dataset.recommendation,
    }));
    // What the reload must resume from, worked out from the log independently of the engine:
    // the site after the rated ones; the clock is every choice's deciding time plus its search
    // (search_time_s, rarv_deploy_s more with the RARV), plus the time spent deciding at this
    // site if not yet chosen.
    const st = saved.missions[1];
    const log = st.engine.log;
    const site = sitesDone(st);
    // The last step is a choice (the rating is next) or a plain "decide" (a string, externally
    // tagged without data): only an object can hold `choose`.
    const last = log.at(-1);
    const rating = typeof last === 'object' && last !== null && 'choose' in last;
    const clockMs = log.filter((x) => x.choose).reduce((t, { choose: c }) => t + c.deciding_ms + 1000 * (c.action === 1 ? SEARCH_S + RARV_S : SEARCH_S), 0);
    // Every value the clock shows after the reload, from the first (before the clock runs on).
    await page.addInitScript(() => {
      window.__hudTimes = [];
      new MutationObserver(() => {
        const t = document.getElementById('hud-time')?.textContent;
        if (t && t !== window.__hudTimes.at(-1)) window.__hudTimes.push(t);
      }).observe(document, { subtree: true, childList: true, characterData: true });
    });
    // Reload without the simulated participant, so the page stays where it resumes.
    await page.goto(base);
    await waitScreen(page, 'mission');
    await page.waitForFunction(() => document.querySelector('#app').dataset.phase === 'decide' || document.querySelector('dialog[open]'));
    assert.equal(await page.textContent('#mission-title'), 'Mission 2 of 3');
    assert.equal(await page.textContent('#hud-site'), `${site + 1} of 40`, 'the same site');
    // The same health; frozen during the search animation the screen still showed the health
    // before it, while the engine (and so the reload) has the health after it: a choice without
    // the RARV at a threat costs health_loss.
    const healthShown = await page.textContent('#hud-health');
    const chosen = rating ? log.at(-1).choose : null;
    const healthAllowed = [shownBefore.health];
    if (chosen?.action === 0) healthAllowed.push(String(Math.max(0, Number(shownBefore.health) - LOSS)));
    assert.ok(healthAllowed.includes(healthShown), `the same health (${healthShown} shown, ${JSON.stringify(healthAllowed)} allowed)`);
    // Deciding: the first value shown is the saved clock; in the feedback dialog the clock is
    // paused at the end of the chosen search.
    const hudTimes = await page.evaluate(() => window.__hudTimes);
    const [mm, ss] = (rating ? hudTimes.at(-1) : hudTimes[0]).split(':').map(Number);
    const shownLeft = mm * 60 + ss;
    const savedLeft = 1500 - (clockMs + (rating ? 0 : st.decidingMs ?? 0)) / 1000;
    assert.ok(Math.abs(shownLeft - savedLeft) <= 1, `the clock resumes (${shownLeft} s left shown, ${savedLeft} s saved; shown ${JSON.stringify(hudTimes)})`);
    await shot(page, 'resumed');
    assert.ok(await page.evaluate(() => document.documentElement.scrollHeight <= innerHeight && document.documentElement.scrollWidth <= innerWidth), 'the 40-site mission screen fits 1280x720 without scrolling');
    // The restored agent has the same pending recommendation it had before the reload.
    assert.equal(await page.evaluate(() => document.querySelector('#app').dataset.recommendation), shownBefore.recommendation);
    // Finish with the simulated participant again: every site exactly once.
    await page.goto(`${base}&simulate=1&sim_seed=14`);
    await until(async () => (await screen(page)) === 'completion', { ms: 90000, what: 'completion after the reload' });
    const s = sessionFor(await exportJson(collector), pid);
    checkSession(s, SPEED / 4);
    assert.deepEqual(errors, []);
  } finally {
    await collector.stop();
  }
});
