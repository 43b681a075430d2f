// Helpers for the study-site end-to-end tests (study*.test.mjs), beside the shared harness.
import { createServer } from 'node:net';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { ARTIFACTS, WEB, startCollector, tempDir } from './harness.mjs';

/**
 * A server-side study file (outside web/, as the collector requires) for a shipped study (the
 * default one unless `studyId` and `pageConfig`, its file under web/studies/, say otherwise): the
 * code `code` for a real session, `pilotCode` for a simulated one (simulation allowed, as for
 * piloting), the completion rule from the page config; `config` (an object): that page config
 * instead, for a test that serves the page its own (the collector replays the missions on it).
 * Returns `['--study', path]`.
 */
export function serverStudy({ code = 'SHORT-CODE', pilotCode = 'SHORT-CODE', allowSimulation = true, studyId = 'value-alignment-trust', pageConfig = 'default.json', config = null } = {}) {
  const dir = tempDir('trustaware-e2e-study-');
  const path = join(dir, 'study.json');
  let page = join(WEB, 'studies', pageConfig);
  if (config) {
    // The config the test serves the page (a routed short study): the collector replays the
    // missions on it, as it would on a deployed study's own file. Its code stays server-side.
    const c = structuredClone(config);
    if (c.completion) c.completion.code = '';
    page = join(dir, 'page.json');
    writeFileSync(page, JSON.stringify(c));
  }
  writeFileSync(path, JSON.stringify({
    study_id: studyId, completion_code: code, pilot_completion_code: pilotCode,
    allow_simulation: allowSimulation, page_config: page,
  }));
  return ['--study', path];
}

/** A free loopback port. */
export function freePort() {
  return new Promise((resolve, reject) => {
    const srv = createServer();
    srv.once('error', reject);
    srv.listen(0, '127.0.0.1', () => { const { port } = srv.address(); srv.close(() => resolve(port)); });
  });
}

/**
 * `trustaware serve` on a given port (so it can be stopped and started again at the same
 * address, as a real server restart would be), with `study` (default: serverStudy());
 * resolves to {url, stop(signal), token}.
 */
export function startCollectorAt(port, { db, args = [], study = serverStudy(), token = 'e2e-admin-token-0123456789' }) {
  return startCollector({ port, token, args: ['--db', db, ...study, ...args] });
}

/** The collector's JSON export. */
export async function exportJson(collector) {
  const res = await fetch(`${collector.url}/api/v1/export?format=json`, { headers: { authorization: `Bearer ${collector.token}` } });
  if (!res.ok) throw new Error(`export: HTTP ${res.status}`);
  return res.json();
}

/** Waits until `predicate()` (async) is truthy, polling; throws with `what` after `ms`. */
export async function until(predicate, { ms = 30000, every = 100, what = 'condition' } = {}) {
  const end = Date.now() + ms;
  for (;;) {
    const v = await predicate();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out after ${ms} ms waiting for ${what}`);
    await new Promise((r) => setTimeout(r, every));
  }
}

/** Waits for the page's main region to show screen `name`. */
export function waitScreen(page, name, ms = 30000) {
  return page.waitForSelector(`main#app[data-screen="${name}"]`, { timeout: ms });
}

/** A screenshot in the artifacts directory. */
export function shot(page, name) {
  return page.screenshot({ path: join(ARTIFACTS, `study-${name}.png`) });
}

/** Collects page errors and console errors, to assert there were none. */
export function watchErrors(page) {
  const errors = [];
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  return errors;
}

/**
 * A short study (3 sites per mission, 1 practice site, 2 items per questionnaire) from the
 * default config, so a whole simulated study takes a second or two.
 */
export function shortStudy(defaults) {
  const c = structuredClone(defaults);
  c.mission.num_sites = 3; c.mission.threats_per_mission = 2; c.mission.seeds = [1, 2, 3];
  c.practice.num_sites = 1; c.practice.threats = 1;
  c.demographics.items = c.demographics.items.filter((it) => ['age', 'gender', 'field_of_study'].includes(it.id));
  for (const q of [...c.pre_questionnaires, ...c.post_mission_questionnaires]) q.items = q.items.slice(0, 2);
  c.completion.code = 'SHORT-CODE'; // shown by the endpoints that give no code (DataPipe, JATOS, download)
  c.allow_simulation = true; // a piloting config: ?simulate=1 applies
  c.researcher_contact = 'study-team@example.org';
  return c;
}

/**
 * Installs, before any page script, a log of the screens the page shows (`window.__screens`:
 * `{screen, code}` with `code` true when a completion code is in the page) and stops the
 * simulated participant the moment one of `stopSimAt` is shown (a MutationObserver runs before
 * the simulated participant's next timer), so the test takes over there.
 */
export function trackScreens(context, { stopSimAt = [] } = {}) {
  return context.addInitScript((stopAt) => {
    window.__screens = [];
    new MutationObserver(() => {
      const app = document.getElementById('app');
      const screen = app?.dataset.screen;
      if (!screen || window.__screens.at(-1)?.screen === screen) return;
      window.__screens.push({ screen, code: !!document.getElementById('completion-code') });
      if (stopAt.includes(screen)) window.trustaware?.sim?.stop();
    }).observe(document, { subtree: true, attributes: true, attributeFilter: ['data-screen'] });
  }, stopSimAt);
}

/** Asserts-friendly summary of a record list: kinds counted, and whether seqs are 0..n once each. */
export function recordSummary(records) {
  const kinds = {};
  for (const r of records) kinds[r.kind] = (kinds[r.kind] ?? 0) + 1;
  const seqs = records.map((r) => r.seq).sort((a, b) => a - b);
  return { kinds, contiguous: seqs.every((s, i) => s === i), n: records.length };
}
