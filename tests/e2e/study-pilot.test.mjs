// The in-silico pilot and the page's simulated participant are the same person: participant 0
// of `trustaware pilot --study web/studies/default.json --participants 1 --seed 7` and the page
// played with `?simulate=1&sim_seed=7` against the real collector (and the same for the paper's
// study, web/studies/paper.json, which asks no pre-mission rating) (a fresh database, so the
// collector assigns the first Latin-square row, as the pilot does for its first participant)
// give the same records, compared field by field after both went through the collector's JSON
// export: every trial (choices, outcomes, recommendations and the agent's beliefs, health,
// mission time, response times, trust ratings), every practice trial, each mission's start
// (seed, strategy, reported preference, initial rating) and summary, and who the simulated
// person is (theta, w_h, reported preference, trust memory). The studies' own missions: 40
// sites, their clocks and costs, no fixed seeds (so the page plays the person's fresh seeds, the
// pilot's). The paper's study is played by a person who carries trust between missions
// (`pilot --trust-memory 0.6`, `&sim_memory=0.6`), so both sides' carrying is compared too; that
// it matters is checked against the same pilot without memory.
//
// Excluded from the comparison, and why: the events' `t_ms` (the page's wall clock, absent
// from the pilot), `session_meta` (browser, window, speed, config hash and app version differ by
// design), the questionnaires and comprehension answers (the pilot does not simulate them, docs/
// study.md), the paradata events (visibility, resizes, timings of screens), and the session's
// ids and receipt times. The page's questionnaires are cut short to keep the run short; they
// are not compared, and the missions are the default study's.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { BIN, launchBrowser, tempDir, WEB } from './harness.mjs';
import { exportJson, freePort, serverStudy, shortStudy, startCollectorAt, until, waitScreen, watchErrors } from './study-helpers.mjs';

const SEED = 7;
const SPEED = 1000;
const study = (file) => JSON.parse(readFileSync(join(WEB, 'studies', file), 'utf8'));
/** A study's missions and practice as a pilot runs them on the page (simulation allowed), its
 *  questionnaires cut short (shortStudy's, which are not compared). */
function pageConfig(c) {
  return { ...shortStudy(c), mission: c.mission, practice: c.practice };
}

/** What is compared of a session: its trials, practice trials, mission starts and summaries, and the person. */
function comparable(session) {
  const of = (kind) => session.records.filter((r) => r.kind === kind).map((r) => r.data);
  const events = (name) => of('event').filter((e) => e.name === name).map(({ t_ms, ...e }) => e);
  return {
    order: session.condition_order,
    trials: of('trial'),
    practice: events('practice_trial'),
    starts: events('mission_start'),
    summaries: of('mission_summary'),
    people: events('simulated_participant'),
  };
}

/** The page's simulated participant of SEED in study `file` through `collector`; the collector's export's sessions. */
async function playPage(browser, collector, file, memory) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const config = pageConfig(study(file));
  await context.route(`**/studies/${file}`, (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${collector.url}/?study=studies/${file}&simulate=1&speed=${SPEED}&sim_seed=${SEED}${memory === null ? '' : `&sim_memory=${memory}`}&PROLIFIC_PID=pilot-twin`);
  await until(async () => (await page.evaluate(() => document.querySelector('#app').dataset.screen)) === 'completion', { ms: 480000, every: 250, what: 'the end of the simulated study' });
  await until(async () => (await page.evaluate(() => window.trustaware.queue.pending)) === 0, { what: 'every record sent' });
  await context.close();
  assert.deepEqual(errors, [], 'no page errors');
  return (await exportJson(collector)).sessions;
}

/** Participant 0 of `trustaware pilot --seed SEED` of `file`, with `--trust-memory memory` unless null. */
function pilotSession(file, memory) {
  const flags = memory === null ? [] : ['--trust-memory', String(memory)];
  const pilot = spawnSync(BIN, ['pilot', '--study', join(WEB, 'studies', file), '--participants', '1', '--seed', String(SEED), ...flags], { encoding: 'utf8', maxBuffer: 64 << 20 });
  assert.equal(pilot.status, 0, pilot.stderr);
  return JSON.parse(pilot.stdout).sessions[0];
}

for (const [file, memory] of [['default.json', null], ['paper.json', 0.6]]) test(`a pilot session and the same person played through the page give the same records (${file}, trust memory ${memory ?? 'default'})`, { timeout: 600000 }, async () => {
  const c = study(file);
  const fromPilot = pilotSession(file, memory);
  if (memory !== null) {
    // The memory changes the person's later missions (their ratings), not the first.
    const forgetful = comparable(pilotSession(file, 0));
    const carried = comparable(fromPilot);
    const ratings = (x, m) => x.trials.filter((t) => t.mission === m).map((t) => t.trust_rating);
    assert.deepEqual(ratings(carried, 0), ratings(forgetful, 0), 'the first mission starts afresh');
    assert.notDeepEqual(ratings(carried, 1), ratings(forgetful, 1), 'the second carries trust');
  }

  const browser = await launchBrowser();
  const collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'pilot.sqlite'), study: serverStudy({ studyId: c.study_id, config: pageConfig(c) }) });
  let sessions;
  try {
    sessions = await playPage(browser, collector, file, memory);
  } finally {
    await browser.close();
    await collector.stop();
  }
  assert.equal(sessions.length, 1);

  const want = comparable(fromPilot);
  const got = comparable(sessions[0]);
  // The comparison means something: three whole missions of the study and a practice, with an
  // initial rating where the study asks one.
  assert.equal(want.summaries.length, 3);
  assert.equal(want.practice.length, c.practice.num_sites);
  assert.ok(want.starts.every((st) => (st.initial_trust_rating == null) === (c.trust_rating.pre_mission === false)));
  assert.ok(want.trials.length > 100, `${want.trials.length} trials`);
  assert.deepEqual(got.order, want.order, 'the same Latin-square row');
  assert.equal(got.trials.length, want.trials.length, 'as many trials');
  got.trials.forEach((t, i) => assert.deepEqual(t, want.trials[i], `trial ${i} (mission ${t.mission}, site ${t.site})`));
  assert.deepEqual(got.practice, want.practice, 'practice trials');
  assert.deepEqual(got.starts, want.starts, 'mission starts (seed, strategy, reported preference, initial rating)');
  assert.deepEqual(got.summaries, want.summaries, 'mission summaries');
  assert.deepEqual(got.people, want.people, 'the person: theta, w_h, reported preferences');
});

test('a simulated participant\'s trust memory outside [0, 1] (or not a number) stops the page, naming sim_memory', { timeout: 120000 }, async () => {
  const browser = await launchBrowser();
  const collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'memory.sqlite'), study: serverStudy({}) });
  try {
    const context = await browser.newContext();
    const config = pageConfig(study('default.json'));
    await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
    const page = await context.newPage();
    for (const bad of ['1.5', '-0.1', 'lots']) {
      await page.goto(`${collector.url}/?simulate=1&speed=1000&sim_seed=3&sim_memory=${bad}&PROLIFIC_PID=bad-memory`);
      await waitScreen(page, 'link-problems');
      const row = await page.textContent('table.problems tbody');
      assert.match(row, /sim_memory/, bad);
      assert.match(row, /trust_memory/, bad);
    }
    await context.close();
    assert.equal((await exportJson(collector)).sessions.length, 0, 'nothing was played or stored');
  } finally {
    await browser.close();
    await collector.stop();
  }
});
