// The trust-aware mission as a jsPsych 8 plugin (docs/jspsych.md): one mission (a strategy, or
// the practice) is one jsPsych trial. It renders the study page's own mission screens
// (web/app/views: the MissionView and the ScreensView's slider and time-out page) and plays the
// sites through the page's MissionPlayer (web/app/mission-player.js), which drives the Rust
// mission engine of the wasm module; so the study page and the plugin show and score a mission
// the same way, and the trial's data are the engine's records. jsPsych's simulation mode is
// the model's simulated person (web/app/simulate.js): `visual` drives the real screen as the
// page's `?simulate=1` does, `data-only` answers the same questions without a screen.
// @ts-check
import { ParameterType } from 'jspsych';
import init, { SimulatedHuman, Study, appVersion, randomSeed, studyDesign } from '../pkg/trustaware.js';
import { sectionProblems } from '../app/config.js';
import { MissionPlayer, initialTrust } from '../app/mission-player.js';
import { HeadlessMissionView, personAnswers, startSimulatedParticipant, whoIsSimulated } from '../app/simulate.js';
import { choiceKeys, t, useStudyStrings } from '../app/strings.js';
import { Stopwatch, Timers } from '../app/timers.js';
import { MissionView } from '../app/views/mission-view.js';
import { ScreensView } from '../app/views/screens.js';

const { BOOL, STRING, INT, FLOAT, OBJECT, COMPLEX } = ParameterType;

/** A `TrialRecord`'s fields (crate/src/record.rs), as jsPsych declares nested data. */
const TRIAL_RECORD = {
  mission: { type: INT }, strategy: { type: STRING }, site: { type: INT }, reading: { type: FLOAT },
  threat: { type: BOOL }, recommendation: { type: INT }, action: { type: INT }, followed: { type: BOOL },
  health_before: { type: FLOAT }, health_after: { type: FLOAT }, time_before_s: { type: FLOAT }, time_after_s: { type: FLOAT },
  response_time_ms: { type: FLOAT }, trust_rating: { type: FLOAT }, agent: { type: OBJECT },
};

/** A `MissionSummary`'s fields (crate/src/record.rs), each a column of the trial's row. */
const MISSION_SUMMARY = {
  mission: { type: INT }, strategy: { type: STRING }, reported_health_weight: { type: FLOAT },
  average_trust: { type: FLOAT }, end_trust: { type: FLOAT }, agreements: { type: INT }, sites: { type: INT },
  health_left_pct: { type: FLOAT }, time_spent_pct: { type: FLOAT }, performance: { type: FLOAT },
  initial_health: { type: FLOAT }, time_limit_s: { type: FLOAT }, initial_trust_rating: { type: FLOAT },
  elapsed_s: { type: FLOAT }, ended_by: { type: STRING }, num_sites: { type: INT }, health_loss: { type: FLOAT },
  health_scored_pct: { type: FLOAT }, decision_costs: { type: OBJECT }, drone_concentration: { type: FLOAT },
  threat_belief: { type: STRING },
};

/** The build's version (crate/Cargo.toml, from the wasm module), once the module is loaded. */
let buildVersion = null;

const info = /** @type {const} */ ({
  name: 'trustaware-mission',
  /** jsPsych's `plugin_version` column: the build's version, as the study page's `session_meta.app_version`. */
  get version() { return buildVersion; },
  parameters: {
    /** The study config's `mission` section (docs/study.md), checked by the wasm Study. */
    mission: { type: OBJECT, default: undefined },
    /** The study config's `practice` section. */
    practice: { type: OBJECT, default: undefined },
    /** The study config's `agent` section. */
    agent: { type: OBJECT, default: undefined },
    /** The study config's `trust_rating` section: the slider's texts, and whether a rating opens each mission. */
    trust_rating: { type: OBJECT, default: undefined },
    /** Which mission: its position in the session, 0, 1 or 2, or "practice". */
    slot: { type: COMPLEX, default: 0 },
    /** The agent's strategy (a name of the study design's `strategies`); the practice plays `practice.strategy`. */
    strategy: { type: STRING, default: null },
    /** The sites' seed; null: the study's (`mission.seeds`, `practice.seed`), else a fresh one. */
    seed: { type: INT, default: null },
    /** The participant's preference before the mission, 0 (saving time) to 100 (saving health), as a slider gives it; not for the practice. */
    preference: { type: FLOAT, default: null },
    /** The study config's `locale` (BCP 47): the language of the mission's words, its number formats and text direction; null: English. */
    locale: { type: STRING, default: null },
    /** The study config's `strings`: its texts for the interface strings' keys (docs/study.md); null: none. */
    strings: { type: OBJECT, default: null },
    /** The choice keys (`{use, without}`, the study config's `choice_keys`); null: U and N. */
    choice_keys: { type: OBJECT, default: null },
    /** Whether the recommended choice button is outlined (`mission_display.highlight_recommendation`). */
    highlight_recommendation: { type: BOOL, default: true },
    /** The mission screen's heading; null: "Mission n of 3" (or "Practice"). */
    title: { type: STRING, default: null },
    /** Where the wasm module is (trustaware_bg.wasm); null: next to web/pkg/trustaware.js. */
    wasm_url: { type: STRING, default: null },
  },
  data: {
    /** "practice" or the mission's position (0-2). */
    slot: { type: COMPLEX },
    /** The sites' seed the mission played. */
    seed: { type: INT },
    /** The `mission_start` event's data: seed, strategy, sites, reported preference, initial rating. */
    mission_start: { type: OBJECT },
    /** One `TrialRecord` per site played, in order (a practice site's `mission` is null). */
    trials: { type: COMPLEX, array: true, nested: TRIAL_RECORD },
    /** The mission's `event` records (`clock_paused`; under simulation `simulated_participant`). */
    events: { type: COMPLEX, array: true },
    ...MISSION_SUMMARY,
  },
});

/** The simulated person's seed of each jsPsych instance: one person across its missions. */
const personSeeds = new WeakMap();

/**
 * The human each simulated person (by seed) of each jsPsych instance ended their last mission
 * with: the next mission's human carries trust from it (the wasm SimulatedHuman decides how much).
 * @type {WeakMap<object, Map<number, import('../pkg/trustaware.js').SimulatedHuman>>}
 */
const lastHumans = new WeakMap();

/** Takes (the caller then owns it) the last human of `seed` in `jsPsych`, if any. */
function takeLastHuman(jsPsych, seed) {
  const humans = lastHumans.get(jsPsych);
  const h = humans?.get(seed);
  humans?.delete(seed);
  return h;
}

/** Keeps `human` as the last of `seed` in `jsPsych` (freeing the one it replaces). */
function keepLastHuman(jsPsych, seed, human) {
  if (!lastHumans.has(jsPsych)) lastHumans.set(jsPsych, new Map());
  const humans = lastHumans.get(jsPsych);
  humans.get(seed)?.free();
  if (human) humans.set(seed, human); else humans.delete(seed);
}

/**
 * Why a trial's parameters cannot be played, as `{field, reason}` (the study page's own
 * config errors: the wasm Study's for the missions, practice and agent).
 */
function parameterProblems(trial, strategies) {
  const problems = sectionProblems(trial, Study);
  const { slot } = trial;
  if (!(slot === 'practice' || [0, 1, 2].includes(slot))) problems.push({ field: 'slot', reason: `must be 0, 1, 2 or "practice", got ${JSON.stringify(slot)}` });
  if (slot !== 'practice') {
    if (!strategies.includes(trial.strategy)) problems.push({ field: 'strategy', reason: `must be one of ${strategies.join(', ')}, got ${JSON.stringify(trial.strategy)}` });
    const p = trial.preference;
    if (typeof p !== 'number' || !(p >= 0 && p <= 100)) problems.push({ field: 'preference', reason: `must be a number from 0 to 100 (the preference slider's response), got ${JSON.stringify(p)}` });
  }
  return problems;
}

/**
 * The wasm Study of the trial's parameters; when they cannot be played, the page's list of
 * problems on the screen and an Error whose `problems` lists them.
 */
function checkedStudy(trial, screens) {
  const problems = parameterProblems(trial, studyDesign().strategies);
  if (problems.length > 0) {
    screens.configErrors(problems, 'the trustaware-mission trial\'s parameters');
    throw Object.assign(new Error(`trustaware-mission: ${problems.map((p) => `${p.field}: ${p.reason}`).join('; ')}`), { problems });
  }
  return new Study({ mission: trial.mission, practice: trial.practice, agent: trial.agent });
}

class TrustawareMissionPlugin {
  static info = info;

  /** @param {any} jsPsych */
  constructor(jsPsych) {
    this.jsPsych = jsPsych;
  }

  /** A participant plays the mission on `display_element`. */
  trial(display_element, trial, on_load) {
    return this.play(trial, { root: display_element, onLoad: on_load });
  }

  /**
   * jsPsych's simulation: the model's simulated person plays. `simulation_options.person_seed`
   * names the person (default: one drawn from jsPsych's randomization, the same for every
   * mission of the experiment); `simulation_options.speed` speeds up a `visual` run's screens.
   */
  simulate(trial, simulation_mode, simulation_options, load_callback) {
    if (!personSeeds.has(this.jsPsych)) personSeeds.set(this.jsPsych, this.jsPsych.randomization.randomInt(0, 2 ** 31));
    const person = { seed: simulation_options.person_seed ?? personSeeds.get(this.jsPsych), visual: simulation_mode === 'visual' };
    const root = this.jsPsych.getDisplayElement();
    return this.play(trial, { root, onLoad: load_callback, person, speed: person.visual ? simulation_options.speed ?? 1 : 1e9 });
  }

  /**
   * Plays the mission; resolves with the trial's data. `person` (under simulation) is the
   * simulated person's `{seed, visual}`.
   */
  async play(trial, { root, onLoad, person = null, speed = 1 }) {
    await init(trial.wasm_url ? { module_or_path: trial.wasm_url } : undefined);
    buildVersion = appVersion();
    // The screens mark jsPsych's display element (data-screen, data-phase, ...; lang and dir);
    // the marks go with the trial, so the next plugin's screen is jsPsych's own again.
    const marks = new Set(Object.keys(root.dataset));
    const before = { lang: root.getAttribute('lang'), dir: root.getAttribute('dir') };
    const unmark = () => {
      for (const k of Object.keys(root.dataset)) if (!marks.has(k)) delete root.dataset[k];
      for (const [name, value] of Object.entries(before)) if (value === null) root.removeAttribute(name); else root.setAttribute(name, value);
    };
    const screens = new ScreensView(root);
    const study = checkedStudy(trial, screens);
    // The study's language on the trial's screens only (jsPsych's next screens keep their own).
    const { lang, dir } = useStudyStrings({ locale: trial.locale ?? undefined, strings: trial.strings ?? undefined });
    Object.assign(root, { lang, dir });
    const slot = trial.slot;
    const practice = slot === 'practice';
    const timers = new Timers(speed);
    const events = [];
    const responseTimes = person ? { drawn: [], take() { return this.drawn.shift() ?? 0; } } : undefined;
    // A simulated person's fresh seeds are its own (the study page's for the same person).
    const fresh = person && !practice ? SimulatedHuman.missionSeed(person.seed, slot) : randomSeed();
    const seed = trial.seed ?? study.seed(slot, fresh);
    const ui = this.screensFor({ root, screens, trial, study, slot, person, timers, events, responseTimes });
    onLoad?.();
    try {
      const engine = study.mission(slot, practice ? trial.practice.strategy : trial.strategy, seed);
      const rating = practice ? undefined : await initialTrust(ui.slider, trial.trust_rating, slot);
      const start = engine.begin(practice ? undefined : trial.preference / 100, rating === undefined ? undefined : rating / 100);
      const st = { slot, seed, engine: engine.snapshot() };
      engine.free();
      const trials = [];
      const player = new MissionPlayer({
        study, view: ui.mission, page: ui.page, visibility: person ? null : documentVisibility(),
        timers, Stopwatch, mission: trial.mission, trustRating: trial.trust_rating,
        hiddenTab: study.briefing().hidden_tab, responseTimes,
        onTrial: (record) => trials.push(record), onEvent: (event) => events.push(event), persist: () => {},
      });
      const title = trial.title ?? (practice ? t('practice.title') : t('mission.title', { mission_number: slot + 1 }));
      const summary = await player.play(st, { title });
      return { slot, seed, mission_start: start, trials, events, ...summary, ...(practice ? { mission: null } : {}) };
    } finally {
      ui.stop();
      timers.cancelAll();
      study.free();
      unmark();
    }
  }

  /**
   * The screens the mission asks on: the study page's own views on `root`, with the simulated
   * person at them for a `visual` simulation; for `data-only`, the person's answers with no
   * screen. `stop()` ends the simulated person.
   */
  screensFor({ root, screens, trial, study, slot, person, timers, events, responseTimes }) {
    const record = (name, data) => events.push({ name, ...data });
    const memory = SimulatedHuman.defaultTrustMemory();
    if (person && !person.visual) {
      const human = new SimulatedHuman(study, person.seed, slot, takeLastHuman(this.jsPsych, person.seed), memory);
      record('simulated_participant', whoIsSimulated(SimulatedHuman, human, person.seed, slot, memory));
      const answers = personAnswers(human);
      return {
        slider: () => Promise.resolve(answers.rating()), page: () => Promise.resolve(),
        mission: new HeadlessMissionView(answers, (ms) => responseTimes.drawn.push(ms)),
        stop: () => keepLastHuman(this.jsPsych, person.seed, human),
      };
    }
    const mission = new MissionView(root, screens, { highlightRecommendation: trial.highlight_recommendation, keys: choiceKeys({ choice_keys: trial.choice_keys ?? undefined }) });
    const sim = person ? startSimulatedParticipant({
      root, SimulatedHuman, study, timers, seed: person.seed, slot: () => slot, storage: memoryStorage(), key: 'person',
      memory, previous: takeLastHuman(this.jsPsych, person.seed) ?? null,
      record, onResponseTime: (ms) => responseTimes.drawn.push(ms),
    }) : null;
    return {
      slider: (o) => screens.slider(o), page: (o) => screens.page(o), mission,
      stop: () => { if (sim) keepLastHuman(this.jsPsych, person.seed, sim.handOver()); },
    };
  }
}

/** Whether the page is hidden (another tab, a minimised window), for `mission.hidden_tab`. */
function documentVisibility() {
  return {
    hidden: () => document.hidden,
    onChange: (fn) => {
      const listener = () => fn(document.hidden);
      document.addEventListener('visibilitychange', listener);
      return () => document.removeEventListener('visibilitychange', listener);
    },
  };
}

/** Storage for the simulated person of one trial (the page keeps it for reloads; a trial need not). */
function memoryStorage() {
  const items = new Map();
  return { getItem: (k) => items.get(k) ?? null, setItem: (k, v) => { items.set(k, v); } };
}

export default TrustawareMissionPlugin;
