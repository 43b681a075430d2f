// Composes the study page: reads the URL and the study config, loads the wasm module (the
// study's mission engine), validates the config, builds the views, the record queue and the
// endpoint, and runs the flow. Nothing else.
import init, { Study, SimulatedHuman, appVersion, fallbackOrder, randomSeed, recordKinds, studyDesign } from '../pkg/trustaware.js';
import { PAID_PLATFORMS, hashConfig, loadConfig, minScreen, missingStrings, readinessProblems, validateConfig } from './config.js';
import { choiceKeys, t, useStudyStrings } from './strings.js';
import { parseParams, identify, buildRedirect, redirectProblem, resolveSimulate, resolveSpeed } from './params.js';
import { parentFields } from './parent-fields.js';
import { SafeStorage } from './storage.js';
import { Timers, Stopwatch } from './timers.js';
import { RecordQueue } from './queue.js';
import { makeEndpoint } from './endpoints/index.js';
import { StudyFlow } from './flow.js';
import { ScreensView } from './views/screens.js';
import { MissionView } from './views/mission-view.js';
import { StatusView } from './views/status-view.js';
import { SizeGuard } from './views/size-guard.js';
import { personSeed, startSimulatedParticipant } from './simulate.js';

// For web/app/boot-check.js: the module graph loaded and runs (else it tells the participant).
document.documentElement.dataset.appStarted = 'true';

const randomHex = (n) => [...crypto.getRandomValues(new Uint8Array(n))].map((b) => b.toString(16).padStart(2, '0')).join('');

/** The wasm module could not be fetched or compiled (blocked, an old browser). */
class LoadError extends Error {}

// Set once storage is known; the fatal message must not promise what a reload cannot keep.
let storageKept = true;

async function main() {
  const root = document.getElementById('app');
  const screens = new ScreensView(root);
  const params = parseParams(location.search);
  if (params.studyProblem) { screens.linkProblems([params.studyProblem]); return; }
  if (params.platformProblems.length > 0) { screens.linkProblems(params.platformProblems); return; }
  const notices = [];
  let flowRef = null; let queueRef = null;
  // Storage: localStorage, or memory when the browser refuses it (the participant is told).
  const status = new StatusView(document.getElementById('save-status'), document.getElementById('notice'));
  const storage = new SafeStorage(() => window.localStorage, (reason) => {
    storageKept = false;
    status.storageUnavailable();
    const notice = { name: 'storage_unavailable', reason: reason.slice(0, 300) };
    if (flowRef?.state.session && queueRef) queueRef.push('event', { ...notice, during_study: true });
    else notices.push(notice);
  });

  let config; let text;
  try {
    ({ config, text } = await loadConfig(params.studyUrl));
  } catch (e) {
    screens.configErrors(e.problems ?? [{ field: '(file)', reason: e.message }], params.studyUrl);
    return;
  }
  try { await init(); } catch (e) { throw new LoadError(e.message); }
  // The build's version (crate/Cargo.toml, via the module), shown small and recorded in session_meta.
  const version = appVersion();
  document.getElementById('app-version').textContent = version;
  const design = studyDesign();
  // The missions, practice and agent are checked by the Rust study that plays them.
  const problems = validateConfig(config, { Study, design });
  if (problems.length > 0) { screens.configErrors(problems, params.studyUrl); return; }
  const study = new Study({ mission: config.mission, practice: config.practice, agent: config.agent });
  // The page speaks the study's language from here on (screen readers read it by <html lang>).
  const { lang, dir } = useStudyStrings(config);
  Object.assign(document.documentElement, { lang, dir });
  document.querySelector('a.skip')?.replaceChildren(t('page.skip_link'));
  document.title = config.title;
  document.getElementById('study-title').textContent = config.title;

  // ?simulate=1 only where the config allows simulation (piloting); else ignored, recorded.
  const { simulate, ignored: simulateIgnored } = resolveSimulate(params, config);
  if (simulateIgnored !== null) notices.push({ name: 'simulate_ignored', requested: simulateIgnored, reason: 'simulate applies only with allow_simulation in the config' });
  // ?speed= only for the simulated participant or a piloting config; else ignored, recorded.
  const { speed, ignored: speedIgnored } = resolveSpeed({ ...params, simulate }, config);
  if (speedIgnored !== null) notices.push({ name: 'speed_ignored', requested: speedIgnored, reason: 'speed applies only with simulate=1 or allow_speed in the config' });
  const timers = new Timers(speed);
  document.documentElement.style.setProperty('--speed', String(speed));
  if (simulate) document.documentElement.dataset.simulated = 'true';

  const prefix = `trustaware:v1:${config.study_id}`;
  const participant = identify(params.platformIds, storage.getItem(`${prefix}:anon`), () => {
    const id = `anon-${randomHex(8)}`;
    storage.setItem(`${prefix}:anon`, id);
    return id;
  });
  const key = `${prefix}:${participant.platform}:${participant.id}`;

  // Too small a window (or too much zoom), now or at any moment later: a message covers the
  // study, which waits underneath where it was. Recorded as events once the session is open.
  const ms = minScreen(config);
  let logEvent = null;
  // A study covered by the message is out of sight as a hidden tab is: the clock's listeners.
  const coverListeners = new Set();
  const guard = ms ? new SizeGuard(ms, {
    onChange: (small, size) => {
      logEvent?.(small ? 'window_too_small' : 'window_large_enough', { ...size, min_width: ms.width, min_height: ms.height });
      coverListeners.forEach((fn) => fn());
    },
  }) : null;
  guard?.start();

  const queue = new RecordQueue({ storage, key: `${key}:queue`, timers, onStatus: (s) => status.show({ ...s, kept: storage.persistent }) });
  queueRef = queue;
  const endpoint = makeEndpoint(config.endpoint);
  // Not fit to go live (a template consent, a paid platform's participant with no way to be
  // paid): refused, or for a pilot (allow_simulation) shown to the researcher and recorded.
  const unready = readinessProblems(config, { platform: participant.platform, endpointGivesCode: !!endpoint.givesCode });
  if (unready.length > 0 && !config.allow_simulation && Object.hasOwn(PAID_PLATFORMS, participant.platform)) {
    screens.configErrors(unready, params.studyUrl);
    return;
  }
  // A translation that leaves interface strings out shows them in English: told to a pilot.
  const missing = config.allow_simulation ? missingStrings(config) : [];
  // What the engine finds working against the design (a decision scale set apart from the
  // score's, a drone practically never wrong: the design check's part that needs no
  // simulation, computed from the settings in microseconds): listed for the researcher, never
  // refused to a participant (it may be on purpose).
  const designWarnings = study.warnings().map((w) => ({ field: w.field, reason: w.message }));
  const listed = [...unready, ...designWarnings, ...missing];
  // The flag is the researcher's: a pilot (allow_simulation) or a visitor without a platform
  // id (the researcher on localhost); a live participant from a platform never sees it.
  const researcher = !!config.allow_simulation || participant.platform === 'anonymous';
  if (listed.length > 0 && researcher) status.pilotWarnings(listed);
  if (unready.length + designWarnings.length > 0) notices.push({ name: 'not_ready_to_go_live', problems: [...unready, ...designWarnings].map((p) => p.field) });
  // A link back the platform handed over that the page will not follow: recorded at the start.
  const refused = redirectProblem(config.completion.redirect_url, params.all, config.completion.redirect_origin);
  if (refused) notices.push({ name: 'redirect_refused', reason: refused.reason });
  const store = {
    load: () => JSON.parse(storage.getItem(`${key}:state`) ?? 'null'),
    save: (state) => storage.setItem(`${key}:state`, JSON.stringify(state)),
  };
  const configHash = await hashConfig(text);
  const mission = new MissionView(root, screens, { highlightRecommendation: config.mission_display?.highlight_recommendation ?? true, keys: choiceKeys(config) });
  const ui = {
    consent: (c) => screens.consent(c),
    page: (o) => screens.page(o),
    message: (o) => screens.message(o),
    slider: (o) => screens.slider(o),
    questionnaire: (o) => screens.questionnaire(o),
    finishing: (o) => screens.finishing(o),
    finishingStatus: (t) => screens.finishingStatus(t),
    downloadFallback: (o) => screens.downloadFallback(o),
    completion: (o) => screens.completion(o),
    comprehension: (o) => screens.comprehension(o),
    missionSummary: (o) => screens.missionSummary(o),
    breakScreen: (o) => screens.breakScreen(o),
    breakLeft: (left, over) => screens.breakLeft(left, over),
    // Whether the page is hidden (another tab, a minimised window), for mission.hidden_tab.
    // Or covered by the too-small-window message: the participant cannot see the study either.
    visibility: {
      hidden: () => document.hidden || !!guard?.shown,
      onChange: (fn) => {
        const listener = () => fn(document.hidden || !!guard?.shown);
        document.addEventListener('visibilitychange', listener);
        coverListeners.add(listener);
        return () => { document.removeEventListener('visibilitychange', listener); coverListeners.delete(listener); };
      },
    },
    mission,
    buildRedirect: (template, code) => buildRedirect(template, params.all, code, config.completion.redirect_origin),
    redirect: (url, delaySeconds) => timers.after(delaySeconds * 1000, () => location.assign(url)),
    studyCompleted: ({ code, records }) => {
      root.dataset.completed = 'true';
      // Embedded: the parent is told only at the origin the config names (the postmessage
      // endpoint's, else completion.parent_origin), never '*', so no other page that frames the
      // study can read the code. It gets embedded-data fields within its size limit.
      const postmessage = config.endpoint.type === 'postmessage';
      const parentOrigin = postmessage ? config.endpoint.target_origin : config.completion.parent_origin;
      if (window.parent === window || !parentOrigin) return;
      const sessionId = flow.state.session.sessionId;
      const fields = parentFields({
        records, sessionId, code, withRecords: postmessage, kinds: recordKinds(), limit: config.completion.parent_field_chars,
        fullData: postmessage ? 'the parent page (the trustaware_<kind> fields)' : `the ${config.endpoint.type} endpoint, session ${sessionId}`,
      });
      window.parent.postMessage({ source: 'trustaware', type: 'finished', completion_code: code, session_id: sessionId, fields }, parentOrigin);
    },
  };
  // Under simulation the mission clock advances by the simulated person's own response times
  // (drawn by the wasm SimulatedHuman, handed over here), not by the page's sped-up clock.
  const responseTimes = simulate ? { drawn: [], take() { return this.drawn.shift() ?? 0; } } : undefined;
  // The simulated person is the one of its seed (?sim_seed=, else a fresh one, kept for reloads).
  const simSeed = simulate ? personSeed(storage, `${key}:sim`, params.simSeed ?? (Number.parseInt(randomHex(4), 16) >>> 0)) : 0;
  const missionSeed = simulate ? (/** @type {number} */ m) => SimulatedHuman.missionSeed(simSeed, m) : undefined;
  // Its trust memory between missions (?sim_memory=, else the model's default), checked by the
  // wasm SimulatedHuman before anything is played.
  const simMemory = params.simMemory ?? SimulatedHuman.defaultTrustMemory();
  if (simulate) {
    try { new SimulatedHuman(study, simSeed, 'practice', undefined, simMemory).free(); } catch (e) {
      screens.linkProblems([{ field: 'sim_memory', reason: `the sim_memory URL parameter: ${e instanceof Error ? e.message : String(e)}` }]);
      return;
    }
  }
  const flow = new StudyFlow({
    config, ui, queue, endpoint, timers, store, Stopwatch,
    wasm: { study, randomSeed, fallbackOrder, design },
    env: {
      participant, platformIds: params.platformIds, simulated: simulate, speed, responseTimes, missionSeed,
      configHash, appVersion: version, notices,
      client: { user_agent: navigator.userAgent, width: window.innerWidth, height: window.innerHeight, language: navigator.language },
      makeSessionId: () => randomHex(16),
    },
  });

  // Paradata: tab visibility, resizes; pending records go out with sendBeacon when hidden.
  logEvent = (name, extra = {}) => { if (flow.state.session) queue.push('event', { name, t_ms: Math.round(performance.now()), ...extra }); };
  let hiddenAt = null;
  document.addEventListener('visibilitychange', () => {
    const hidden = document.visibilityState === 'hidden';
    if (hidden) {
      hiddenAt = performance.now();
      logEvent('visibility_hidden');
      queue.beacon();
    } else {
      logEvent('visibility_visible', hiddenAt === null ? {} : { hidden_ms: Math.round(performance.now() - hiddenAt) });
      hiddenAt = null;
    }
  });
  window.addEventListener('pagehide', () => queue.beacon());
  let resizeCancel = null;
  window.addEventListener('resize', () => {
    resizeCancel?.();
    resizeCancel = timers.after(500, () => logEvent('resize', { width: window.innerWidth, height: window.innerHeight }));
  });

  flowRef = flow;
  let sim = null;
  if (simulate) {
    sim = startSimulatedParticipant({
      root, SimulatedHuman, study, timers, storage, key: `${key}:sim`,
      slot: () => flow.slot, seed: simSeed, memory: simMemory,
      record: (name, data) => logEvent(name, data),
      onResponseTime: (ms) => responseTimes.drawn.push(ms),
    });
  }
  /** @type {any} */ (window).trustaware = { flow, queue, timers, sim, version }; // for piloting and tests
  await flow.run();
}

main().catch((e) => {
  console.error(e);
  const root = document.getElementById('app');
  root.replaceChildren();
  const p = document.createElement('p');
  p.className = 'card fatal';
  if (e instanceof LoadError) {
    p.textContent = t('fatal.load', { error: e.message });
    root.dataset.screen = 'load-failed';
  } else {
    p.textContent = t(storageKept ? 'fatal.reload' : 'fatal.no_storage', { error: e.message });
    root.dataset.screen = 'fatal';
  }
  root.append(p);
});
