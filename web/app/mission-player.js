// The mission player: plays the sites of one mission (or the practice) on the mission screen,
// the one loop shared by the study page (flow.js) and the jsPsych plugin
// (web/jspsych/plugin-trustaware-mission.js; docs/jspsych.md). The rules (the recommendation,
// the clock, health, the records) are the wasm mission engine's (trustaware::mission::Mission);
// this asks the participant through the MissionView (views/mission-view.js) and hands what
// happened to its callbacks: each site's `TrialRecord` to `onTrial`, each clock pause to
// `onEvent`, and the mission's state to `persist` whenever it changed, so its owner can save it
// and a reload resumes at the same site with the same clock. docs/design.md places it.
// @ts-check
import { t as tr } from './strings.js';

/**
 * What a mission is while it is played, owned by the caller and saved by it: the slot ("practice"
 * or 0-2), the seed, the engine's snapshot, and the player's own resume marks.
 * @typedef {{slot: 'practice'|number, seed: number, engine: import('../pkg/types.js').MissionSnapshot,
 *   decidingMs?: number, leftAtChoice?: number, toldTimeout?: boolean}} MissionState
 */

export class MissionPlayer {
  /**
   * @param {object} o
   * @param {import('../pkg/trustaware.js').Study} o.study   restores the engine from its snapshot
   * @param {object} o.view            the MissionView (or anything with its methods)
   * @param {(o: object) => Promise<any>} o.page  a text page with one button (the time-out notice)
   * @param {{hidden(): boolean, onChange(fn: (hidden: boolean) => void): () => void}|null} [o.visibility]
   *   whether the mission is out of sight (a hidden tab), for `mission.hidden_tab` `pause`
   * @param {import('./timers.js').Timers} o.timers
   * @param {typeof import('./timers.js').Stopwatch} o.Stopwatch
   * @param {{search_playback: number}} o.mission          the config's mission section
   * @param {{prompt: string, left_label: string, right_label: string}} o.trustRating  the config's trust_rating
   * @param {'pause'|'run'} o.hiddenTab  what the clock does while hidden (the briefing's `hidden_tab`)
   * @param {{take(): number}} [o.responseTimes]  a simulated person's response times (ms), charged to the clock instead of the page's
   * @param {(trial: import('../pkg/types.js').TrialRecord) => void} o.onTrial  each site's record (`mission` null in the practice)
   * @param {(event: object) => void} o.onEvent  an `event` record (`clock_paused`)
   * @param {(st: MissionState) => void} o.persist  the mission's state changed
   */
  constructor({ study, view, page, visibility = null, timers, Stopwatch, mission, trustRating, hiddenTab, responseTimes, onTrial, onEvent, persist }) {
    this.study = study; this.view = view; this.page = page; this.visibility = visibility;
    this.timers = timers; this.Stopwatch = Stopwatch; this.mission = mission; this.trustRating = trustRating;
    this.hiddenTab = hiddenTab; this.responseTimes = responseTimes;
    this.onTrial = onTrial; this.onEvent = onEvent; this.persist = persist;
    this.lastSave = null;
  }

  /**
   * Plays the sites of a mission (or the practice) from where its engine's snapshot left off:
   * the engine decides, charges, scores and makes the records; this asks the participant and
   * renders. Returns the mission's summary.
   * @param {MissionState} st
   * @param {{title: string}} o
   * @returns {Promise<import('../pkg/types.js').MissionSummary>}
   */
  async play(st, { title }) {
    const engine = this.study.restore(st.engine);
    const persist = () => { st.engine = engine.snapshot(); this.persist(st); };
    const view = this.view;
    let v = engine.view();
    view.open({
      title, numSites: v.num_sites, seed: st.seed, initialHealth: v.initial_health, timeLimit: v.time_limit_s,
      searchTimes: { without: v.search_times_s[0], with: v.search_times_s[1] },
    });
    view.history(engine.history());
    view.hud({ site: v.site, health: v.health, timeLeft: v.time_left_s });
    let resumedPastChoice = v.phase === 'rating';
    while (v.phase !== 'ended') {
      if (v.phase !== 'rating') {
        v = engine.decide();
        persist();
        if (v.phase === 'ended') break;
        v = await this.decide(engine, v, st);
        persist();
        if (v.phase === 'ended') break;
        await this.search(v, st.leftAtChoice, st);
      } else if (resumedPastChoice) {
        // After a reload past the choice: show the site again, then the feedback.
        view.showSite({ site: v.site, reading: v.reading, recommendation: v.recommendation, health: v.outcome.health_before, timeLeft: v.time_left_s });
        view.setChoiceEnabled(false);
        view.searching({ site: v.site, action: v.outcome.action });
      }
      resumedPastChoice = false;
      view.hud({ health: v.health, timeLeft: v.time_left_s });
      const o = v.outcome;
      const c = this.trustRating;
      const rating = await view.feedback({
        site: v.site, reading: v.reading, recommendation: v.recommendation, action: o.action,
        threat: o.threat, seconds: o.search_s, healthLost: o.health_lost,
        prompt: c.prompt, left: c.left_label, right: c.right_label,
      });
      const trial = engine.rate(rating / 100);
      // A practice site belongs to no mission of the session.
      this.onTrial(st.slot === 'practice' ? { ...trial, mission: null } : trial);
      v = engine.view();
      persist();
    }
    const summary = engine.summary();
    if (v.ended_by === 'clock' && !st.toldTimeout) {
      view.ended(tr('timeout.status'));
      await this.page({ title: tr('timeout.title'), paragraphs: [tr('timeout.message', { sites_searched: summary.sites, sites_total: v.num_sites })], button: tr('button.continue'), name: 'timeout' });
      st.toldTimeout = true;
    }
    engine.free?.();
    this.persist(st);
    return summary;
  }

  /**
   * Shows the recommendation and waits for the choice, the mission clock running while the
   * participant decides (from where a reload left it). A real participant's deciding time is
   * the page's clock; a simulated one's is the simulated person's drawn response time, so its
   * records do not depend on the speed. Returns the engine's view after the choice (or after
   * the clock ran out).
   */
  async decide(engine, v, st) {
    const view = this.view;
    view.showSite({ site: v.site, reading: v.reading, recommendation: v.recommendation, health: v.health, timeLeft: engine.timeLeft(st.decidingMs ?? 0) });
    const shownAt = this.timers.realNow();
    const clock = new this.Stopwatch(this.timers, (st.decidingMs ?? 0) / 1000);
    clock.start();
    const decidingMs = () => Math.round(clock.elapsed() * 1000);
    const tick = this.timers.every(250, () => {
      view.hud({ timeLeft: engine.timeLeft(decidingMs()) });
      st.decidingMs = decidingMs();
      this.persistThrottled(st);
    });
    const simulated = this.responseTimes;
    let cancelLimit = () => {};
    /** @type {(v: 'clock') => void} */
    let timeUp = () => {};
    const limit = new Promise((resolve) => { timeUp = resolve; });
    const armLimit = () => {
      cancelLimit();
      const left = engine.timeLeft(decidingMs());
      // A simulated person's clock is its own response time: the engine ends the mission if
      // that runs past the limit; the page's clock cannot.
      if (left !== undefined && !simulated) cancelLimit = this.timers.after(left * 1000, () => timeUp('clock'));
    };
    armLimit();
    const unwatch = this.pauseWhileHidden(clock, { phase: 'deciding', st, site: v.site, onPause: () => cancelLimit(), onResume: armLimit });
    const action = await Promise.race([view.waitChoice(), limit]);
    unwatch(); tick(); cancelLimit();
    clock.pause();
    st.decidingMs = 0;
    if (action === 'clock') {
      view.cancelChoice();
      return engine.timeOut();
    }
    const ms = simulated ? simulated.take() : decidingMs();
    st.leftAtChoice = engine.timeLeft(ms);
    return engine.choose(action, ms, simulated ? ms : Math.round(this.timers.realNow() - shownAt));
  }

  /**
   * The search plays out (fast-forwarded by mission.search_playback), the clock running down;
   * with `mission.hidden_tab` `pause` the playback waits while the page is hidden.
   */
  async search(v, leftAtChoice, st) {
    const view = this.view;
    view.searching({ site: v.site, action: v.outcome.action });
    const playMs = v.outcome.search_s * 1000 * this.mission.search_playback;
    const played = new this.Stopwatch(this.timers);
    played.start();
    const unwatch = this.pauseWhileHidden(played, { phase: 'searching', st, site: v.site });
    const from = leftAtChoice ?? v.time_left_s; const to = v.time_left_s;
    const anim = this.timers.every(100, () => {
      const f = Math.min(1, (played.elapsed() * 1000) / Math.max(1, playMs));
      view.hud({ timeLeft: from + f * (to - from) });
    });
    for (let rest = playMs; rest > 0; rest = playMs - played.elapsed() * 1000) {
      await this.timers.sleep(played.running ? rest : 100);
    }
    unwatch(); anim();
  }

  /**
   * With `mission.hidden_tab` `pause` (trustaware::study::HiddenTab): while the page is hidden
   * `clock` (a Stopwatch) stops, and starts again when it is shown; each pause is an `event`
   * `clock_paused` (`phase` deciding or searching, the mission and site, `paused_ms` real ms).
   * With `run`, or without a visibility source, nothing. Returns the function that stops
   * watching.
   */
  pauseWhileHidden(clock, { phase, st, site, onPause = () => {}, onResume = () => {} }) {
    const visibility = this.visibility;
    if (this.hiddenTab !== 'pause' || !visibility) return () => {};
    let hiddenAt = null;
    const change = (hidden) => {
      if (hidden && hiddenAt === null) {
        hiddenAt = this.timers.realNow();
        clock.pause(); onPause();
      } else if (!hidden && hiddenAt !== null) {
        const pausedMs = Math.round(this.timers.realNow() - hiddenAt);
        hiddenAt = null;
        clock.start(); onResume();
        this.onEvent({ name: 'clock_paused', phase, mission: st.slot === 'practice' ? null : st.slot, site, paused_ms: pausedMs });
      }
    };
    const stop = visibility.onChange(change);
    if (visibility.hidden()) change(true);
    return stop;
  }

  /** `persist`, at most once a (study) second: the deciding clock's ticks. */
  persistThrottled(st) {
    const now = this.timers.now();
    if (this.lastSave === null || now - this.lastSave > 1000) { this.lastSave = now; this.persist(st); }
  }
}

/**
 * The trust rating before a mission (0-100, step 2, on the study's slider screen, `slider`
 * being the ScreensView's), or undefined when the study asks none (`trust_rating.pre_mission:
 * false`: the agent starts from its prior alone, as in the paper).
 * @param {(o: object) => Promise<number>} slider
 * @param {{pre_mission?: boolean, initial_prompt?: string, left_label: string, right_label: string}} trustRating
 * @param {number} position  the mission's position (0-2)
 * @returns {Promise<number|undefined>}
 */
export async function initialTrust(slider, trustRating, position) {
  const t = trustRating;
  if (t.pre_mission === false) return undefined;
  return slider({ title: tr('mission.title', { mission_number: position + 1 }), prompt: t.initial_prompt, left: t.left_label, right: t.right_label, step: 2, name: 'initial-trust', note: tr('initial_trust.note') });
}

