// Speed independence: under ?simulate=1 the mission clock advances by the simulated person's
// drawn response times (web/app/simulate.js -> env.responseTimes), not by the page's sped-up
// wall clock, so the same simulated participant with the same fixed mission seeds produces the
// same trial and mission_summary records at ?speed=100 and ?speed=1000. The default study's
// 40-site missions, 25-min clock and 20/15 s costs, served by a plain static host with the
// download endpoint (no collector: each run is its own browser with the same participant id,
// so the fallback condition order is the same). Questionnaire durations and events (visibility,
// resizes, timings of the page) are paradata and may differ: they are not compared.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { launchBrowser, startStaticServer, WEB } from './harness.mjs';
import { until, watchErrors } from './study-helpers.mjs';

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
let browser; let site;
before(async () => { browser = await launchBrowser(); site = await startStaticServer(WEB); });
after(async () => { await browser?.close(); await site?.close(); });

function speedStudy() {
  const c = structuredClone(DEFAULT);
  c.mission.seeds = [101, 202, 303];
  c.endpoint = { type: 'download' };
  c.allow_simulation = true; // a piloting config: ?simulate=1 applies
  return c;
}

/** One whole simulated study at `speed`; its records as queued in the page. */
async function run(config, speed, pid) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, acceptDownloads: true });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${site.url}/?simulate=1&speed=${speed}&sim_seed=77&PROLIFIC_PID=${pid}`);
  // The download endpoint ends with the download screen (the simulated participant clicks it).
  await until(async () => ['download', 'completion'].includes(await page.evaluate(() => document.querySelector('#app').dataset.screen)), { ms: 240000, every: 250, what: `the end of the study at speed ${speed}` });
  const records = await page.evaluate(() => window.trustaware.queue.all());
  await context.close();
  assert.deepEqual(errors, [], `no page errors at speed ${speed}`);
  return records;
}

const dataOf = (records, kind) => records.filter((r) => r.kind === kind).map((r) => r.data);

test('the same simulated participant gives the same trials and mission summaries at speed 100 and 1000', { timeout: 600000 }, async () => {
  const config = speedStudy();
  const pid = `speed-${Date.now()}`;
  const slow = await run(config, 100, pid);
  const fast = await run(config, 1000, pid);
  const meta = (rs) => dataOf(rs, 'session_meta')[0];
  assert.equal(meta(slow).speed, 100);
  assert.equal(meta(fast).speed, 1000);
  assert.deepEqual(meta(slow).condition_order, meta(fast).condition_order, 'the same order (fallback from the same id)');
  const [ts, tf] = [dataOf(slow, 'trial'), dataOf(fast, 'trial')];
  const [ss, sf] = [dataOf(slow, 'mission_summary'), dataOf(fast, 'mission_summary')];
  assert.equal(ss.length, 3, 'three missions');
  // Each mission played all its sites, or was ended by the clock: the trials say which, and the
  // summaries agree (compared below across the speeds, so both ended at the same site).
  for (let m = 0; m < 3; m++) {
    const t = ts.filter((x) => x.mission === m);
    const sum = ss.find((x) => x.mission === m);
    assert.deepEqual(t.map((x) => x.site), [...Array(t.length).keys()], `mission ${m}: sites in order`);
    if (t.length < config.mission.num_sites) {
      assert.equal(sum.ended_by, 'clock', `mission ${m} stopped at site ${t.length} by the clock`);
    } else {
      assert.equal(t.length, config.mission.num_sites, `mission ${m}: all sites`);
    }
    assert.ok(t.at(-1).time_after_s > 0);
  }
  // The records' data, every field (the agent's beliefs too).
  assert.equal(tf.length, ts.length, 'as many trials at both speeds');
  tf.forEach((t, i) => assert.deepEqual(t, ts[i], `trial ${i} (mission ${t.mission}, site ${t.site}) identical`));
  assert.deepEqual(sf, ss, 'mission summaries identical');
  // The simulated person is the same too (w_h, theta, reported preference).
  const people = (rs) => dataOf(rs, 'event').filter((e) => e.name === 'simulated_participant').map(({ t_ms, ...e }) => e);
  assert.deepEqual(people(fast), people(slow));
});

test('through the page, a mission the clock ends charges its unsearched sites to the score, and says so', { timeout: 300000 }, async () => {
  const config = speedStudy();
  // 10 sites and a 60 s clock: with 35 s a search with the RARV, every mission runs out.
  Object.assign(config.mission, { num_sites: 10, threats_per_mission: 5, time_limit_s: 60 });
  const records = await run(config, 1000, `clock-${Date.now()}`);
  const sums = dataOf(records, 'mission_summary');
  assert.equal(sums.length, 3);
  for (const s of sums) {
    assert.equal(s.ended_by, 'clock', `mission ${s.mission} ended by the clock`);
    assert.ok(s.sites < 10, `mission ${s.mission} left sites unsearched (${s.sites} of 10)`);
    assert.equal(s.num_sites, 10);
    assert.equal(s.health_loss, config.mission.health_loss);
    // Each unsearched site takes health off the score's count, never below 0.
    assert.ok(s.health_scored_pct >= 0 && s.health_scored_pct <= s.health_left_pct);
    if (s.health_left_pct > 0) assert.ok(s.health_scored_pct < s.health_left_pct, `mission ${s.mission}: unsearched sites charged`);
    // The mission ran on the study's one scale and drone, recorded with it.
    assert.equal(s.drone_concentration, config.mission.drone_concentration);
    assert.equal(s.threat_belief, 'reading');
    assert.ok(s.decision_costs.health > 0 && s.decision_costs.time > 0, 'the decision costs recorded');
  }
});
