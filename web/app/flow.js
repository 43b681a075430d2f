// The study flow: consent, demographics, pre-study questionnaires, instructions, the
// comprehension check, practice (and its summary), three missions (preference, initial trust,
// the sites, the mission's summary, post-mission questionnaires, a break), debrief, completion.
// Plain logic: it never touches `document`; it asks `ui` (the views, or anything with the same
// methods) and records through `queue`. A mission's rules (health, the clock,
// agreements, performance, the records) are the wasm mission engine's, not this file's. Its
// state is saved after every step, so a reload resumes at the same screen, the same site and
// the same clock.
// @ts-check
import { fill, formatClock, resolveItem } from './config.js';
import { MissionPlayer, initialTrust } from './mission-player.js';
import { PLATFORM_PARAMS } from './params.js';
// `tr` is the interface strings' t(): a local `t` here is a config section (summary, trust_rating).
import { choiceKeys, keyLabel, t as tr } from './strings.js';

/**
 * What a participant who declines does on their platform (the study's
 * `consent.declined_on_platform` overrides each): keys of the interface strings.
 */
export const DECLINED_ON_PLATFORM = {
  prolific: 'declined.prolific',
  mturk: 'declined.mturk',
  sona: 'declined.sona',
};

export class StudyFlow {
  /**
   * @param {object} o
   * @param {object} o.config       a validated study config
   * @param {object} o.ui           screens: consent, page, message, slider, questionnaire, mission, finishing, ...
   * @param {{study: import('../pkg/trustaware.js').Study, randomSeed: () => number, fallbackOrder: (id: string) => import('../pkg/types.js').Strategy[], design: import('../pkg/types.js').StudyDesign}} o.wasm
   *   the study's missions (a wasm `Study` of the config) and the study design from the module
   * @param {{load(): object|null, save(state: object): void}} o.store
   * @param {import('./queue.js').RecordQueue} o.queue
   * @param {object} o.endpoint     an endpoint adapter (endpoints/index.js)
   * @param {import('./timers.js').Timers} o.timers
   * @param {object} o.env          {participant, platformIds, simulated, speed, responseTimes and missionSeed(m) (under simulation), configHash, appVersion, notices, client, makeSessionId}
   * @param {typeof import('./timers.js').Stopwatch} o.Stopwatch
   */
  constructor({ config, ui, wasm, store, queue, endpoint, timers, env, Stopwatch }) {
    this.config = config; this.ui = ui; this.wasm = wasm; this.store = store; this.queue = queue;
    this.endpoint = endpoint; this.timers = timers; this.env = env; this.Stopwatch = Stopwatch;
    this.state = store.load() ?? { v: 1, step: 0, answered: {} };
    /** @type {import('../pkg/types.js').Briefing | null} */
    this.briefingCache = null;
    /** The mission being played ("practice" or 0-2; null before the practice), for the simulated participant. */
    /** @type {'practice'|number|null} */
    this.slot = null;
  }

  save() { this.store.save(this.state); }

  /**
   * The study's steps in order, each a function (a reload resumes at `state.step`, the index):
   * consent, session, demographics, pre-study questionnaires, instructions, the comprehension
   * check, practice, then per mission its sites and summary screen, post-mission
   * questionnaires, its summary record and (between missions) the break, then debrief and
   * completion.
   * @returns {Array<() => any>} each returns 'stop' to end the study there
   */
  steps() {
    const c = this.config;
    /** @type {Array<() => any>} */
    const steps = [() => this.step_consent(), () => this.step_session(), () => this.step_questionnaire(c.demographics, null)];
    c.pre_questionnaires.forEach((q) => steps.push(() => this.step_questionnaire(q, null)));
    steps.push(() => this.step_instructions());
    if (c.comprehension) steps.push(() => this.step_comprehension());
    if (c.practice.num_sites > 0) steps.push(() => this.step_practice());
    for (let m = 0; m < 3; m++) {
      steps.push(() => this.step_mission(m));
      c.post_mission_questionnaires.forEach((q) => steps.push(() => this.step_questionnaire(q, m)));
      steps.push(() => this.step_summary(m));
      if (m < 2 && c.mission_break.max_s > 0) steps.push(() => this.step_break(m));
    }
    steps.push(() => this.step_debrief(), () => this.step_complete());
    return steps;
  }

  /** Runs the study from wherever the saved state left it. */
  async run() {
    if (this.state.declined) return this.declined();
    if (this.state.alreadyCompleted) return this.alreadyCompleted();
    // A participant who completed before (another browser, or cleared storage) is told so
    // before consent; an endpoint that cannot say lets the study go on.
    if (this.state.step === 0 && !this.state.session && !this.env.simulated && this.endpoint.completedBefore) {
      const done = await this.endpoint.completedBefore({ studyId: this.config.study_id, participant: this.env.participant });
      if (done === true) {
        this.state.alreadyCompleted = true;
        this.save();
        return this.alreadyCompleted();
      }
    }
    const steps = this.steps();
    if (this.state.session) this.endpoint.resume(this.state.session.sessionId, this.env.participant, this.state.session);
    if (this.state.session && this.state.step > 1) {
      this.queue.attach(this.endpoint, -1);
      this.recordNotices(); // this load's notices (a reload may differ: storage, ignored switches)
    }
    while (this.state.step < steps.length) {
      const outcome = await steps[this.state.step]();
      if (outcome === 'stop') return;
      this.state.step += 1;
      this.save();
    }
  }

  async step_consent() {
    const agreed = await this.ui.consent(this.config.consent);
    if (!agreed) {
      this.state.declined = true;
      this.save();
      return this.declined() ?? 'stop';
    }
    return undefined;
  }

  declined() {
    const c = this.config.consent;
    // What to do on the participant's platform, so the place goes back to the pool.
    const onPlatform = c.declined_on_platform?.[this.env.participant?.platform] ?? platformText(this.env.participant?.platform);
    this.ui.message({ title: c.declined_title, paragraphs: [c.declined_message, ...(onPlatform ? [onPlatform] : [])], name: 'declined' });
    if (c.decline_redirect_url) this.ui.redirect(c.decline_redirect_url, this.config.completion.redirect_delay_s ?? 5);
    return 'stop';
  }

  /** Opens (or resumes) the session at the endpoint; learns the condition order. */
  async step_session() {
    const env = this.env;
    let started;
    for (let attempt = 0; ; attempt++) {
      try {
        started = await this.endpoint.start({
          studyId: this.config.study_id,
          participant: { ...env.participant, ...(env.simulated ? { simulated: true } : {}) },
          configHash: env.configHash, client: env.client, makeSessionId: env.makeSessionId,
          // A reload before this step was saved: resume the session this browser opened.
          resume: this.state.session,
        });
        break;
      } catch (e) {
        // The session cannot be opened: tell the participant, keep trying with backoff.
        this.ui.message({ title: tr('connecting.title'), paragraphs: [tr('connecting.message', { error: e.message })], name: 'connecting' });
        await this.timers.sleep(Math.min(30000, 1000 * 2 ** attempt));
      }
    }
    if (started.participant) env.participant = started.participant;
    // Platform ids the endpoint saw and the page's URL did not (JATOS keeps the study link's).
    for (const name of PLATFORM_PARAMS) {
      const v = started.platformIds?.[name];
      if (typeof v === 'string' && v !== '' && !(name in env.platformIds)) env.platformIds = { ...env.platformIds, [name]: v.slice(0, 256) };
    }
    if (started.completed) return this.alreadyCompleted();
    const { latin_square: latinSquare, strategies } = this.wasm.design;
    let order = started.conditionOrder;
    if (Number.isInteger(order)) order = latinSquare[order % 3];
    if (!Array.isArray(order) || order.length !== 3 || strategies.some((s) => !order.includes(s))) {
      order = this.wasm.fallbackOrder(String(env.participant.id));
    }
    if (this.config.conditions.counterbalance === 'fixed') order = [...this.config.conditions.strategies];
    // The token is the session's write secret: kept with it, so only this browser writes to it.
    this.state.session = {
      sessionId: started.sessionId, order, orderSource: started.conditionOrder !== undefined && started.conditionOrder !== null ? 'endpoint' : 'fallback',
      ...(started.sessionToken ? { sessionToken: started.sessionToken } : {}),
      // The collector deals the missions' seeds, and replays the missions on them at the end.
      ...(started.missionSeeds ? { missionSeeds: started.missionSeeds } : {}),
    };
    this.save();
    // This browser has no state for the session, but the endpoint may hold records of it (the
    // participant began in another browser or device, or storage was cleared). The study starts
    // again from the beginning; its records are numbered after the stored ones, so nothing
    // collides with them and nothing is lost (the analysis sees the restart as an event).
    const nextSeq = Number.isInteger(started.nextSeq) ? started.nextSeq
      : (started.resumed && started.ackedThrough >= 0 ? started.ackedThrough + 1 : 0);
    this.queue.rebase(nextSeq);
    this.queue.attach(this.endpoint, started.ackedThrough);
    this.queue.push('session_meta', {
      platform_ids: env.platformIds, condition_order: order, config_hash: env.configHash,
      app_version: env.appVersion, user_agent: env.client.user_agent,
      window: { width: env.client.width, height: env.client.height },
      simulated: env.simulated, speed: env.speed, hidden_tab: this.briefing().hidden_tab,
    });
    if (nextSeq > 0) {
      this.queue.push('event', { name: 'restarted_without_local_state', server_next_seq: nextSeq, server_acked_through: started.ackedThrough });
    } else if (started.attempt > 0) {
      // The collector opened a new attempt (this browser had no token for the earlier one).
      this.queue.push('event', { name: 'new_attempt', attempt: started.attempt });
    }
    const keys = choiceKeys(this.config);
    this.queue.push('event', { name: 'interface', locale: this.config.locale ?? 'en', choice_keys: { use: keys.use, without: keys.without } });
    this.recordNotices();
    return undefined;
  }

  /** The participant completed the study (in this or another browser): nothing more to do. */
  alreadyCompleted() {
    this.ui.message({ title: tr('already_completed.title'), paragraphs: [tr('already_completed.message')], name: 'already-completed' });
    return 'stop';
  }

  /** Records what the page noticed before the session was open (storage, ignored switches). */
  recordNotices() {
    for (const notice of this.env.notices ?? []) this.queue.push('event', notice);
  }

  async step_questionnaire(q, mission) {
    const items = q.items.map((raw) => resolveItem(q, raw));
    const progress = mission === null ? null : tr('questionnaire.after_mission', { mission_number: mission + 1 });
    const pageSize = q.page_size ?? this.config.questionnaire_page_size;
    const answer = await this.ui.questionnaire({ title: q.title, intro: q.intro, items, progress, pageSize, now: () => this.timers.now() / this.env.speed });
    const rec = { instrument: q.instrument, items: answer.items, duration_ms: answer.duration_ms };
    if (mission !== null) rec.mission = mission;
    this.queue.push('questionnaire', rec);
  }

  /** The study's numbers (trustaware::study::Briefing, from the wasm Study), asked once. */
  briefing() {
    return (this.briefingCache ??= this.wasm.study.briefing());
  }

  /**
   * The values the config texts' placeholders are filled from: the briefing's numbers, nothing
   * computed here; `hidden_tab` is rendered as what the clock does ("stops", "keeps running"),
   * `use_key` and `without_key` as the choice buttons show the keys.
   */
  texts() {
    const b = this.briefing();
    const keys = choiceKeys(this.config);
    return { ...b, hidden_tab: tr(b.hidden_tab === 'pause' ? 'hidden_tab.pause' : 'hidden_tab.run'), use_key: keyLabel(keys.use), without_key: keyLabel(keys.without) };
  }

  async step_instructions() {
    const i = this.config.instructions;
    const values = this.texts();
    const next = tr(!this.config.comprehension && this.config.practice.num_sites > 0 ? 'button.start_practice' : 'button.continue');
    await this.ui.page({ title: fill(i.title, values), paragraphs: i.paragraphs.map((p) => fill(p, values)), button: next, name: 'instructions' });
  }

  /**
   * The comprehension check: every question on one screen; each attempt is an `event`
   * `comprehension_attempt` with the answers given and whether each was right. A wrong answer
   * is explained; with `required` it is asked again (the right ones kept) until all are right,
   * without it the explanations are shown once and the study goes on.
   */
  async step_comprehension() {
    const k = this.config.comprehension;
    const values = this.texts();
    const st = this.state.comprehension ??= { attempt: 0, feedback: {} };
    const questions = k.questions.map((q) => ({ id: q.id, text: fill(q.text, values), options: q.options.map((o) => ({ value: o.value, label: fill(o.label, values) })) }));
    const screen = { title: fill(k.title, values), intro: k.intro ? fill(k.intro, values) : undefined, questions, now: () => this.timers.now() / this.env.speed };
    for (;;) {
      const answer = await this.ui.comprehension({ ...screen, feedback: st.feedback, final: false });
      st.attempt += 1;
      const answers = k.questions.filter((q) => q.id in answer.answers).map((q) => ({ id: q.id, value: answer.answers[q.id], correct: answer.answers[q.id] === q.correct }));
      for (const a of answers) {
        const q = k.questions.find((x) => x.id === a.id);
        st.feedback[a.id] = a.correct ? { value: a.value, correct: true } : { value: a.value, correct: false, explanation: fill(q.explanation, values) };
      }
      const allCorrect = k.questions.every((q) => st.feedback[q.id]?.correct);
      this.queue.push('event', { name: 'comprehension_attempt', attempt: st.attempt, answers, all_correct: allCorrect, duration_ms: answer.duration_ms });
      this.save();
      if (allCorrect) return;
      if (!k.required) {
        await this.ui.comprehension({ ...screen, feedback: st.feedback, final: true });
        return;
      }
    }
  }

  /**
   * What a mission's (or the practice's) summary screen shows, from the engine's summary and
   * view only: `{values}` for the texts' placeholders and `{stats}` for the screen. The team's
   * score is shown after a mission unless `summary.show_score` is false (the paper's protocol:
   * participants know only their dual goal); the `mission_summary` record keeps it either way.
   */
  results(engine, practice) {
    const s = engine.summary();
    const v = engine.view();
    const values = {
      sites_searched: s.sites, sites_total: v.num_sites, health_left: v.health, health_left_pct: s.health_left_pct,
      time_left: v.time_left_s === undefined || v.time_left_s === null ? '—' : formatClock(v.time_left_s), time_spent_pct: s.time_spent_pct,
    };
    const score = !practice && this.config.summary.show_score !== false;
    if (!practice) Object.assign(values, { preference: Math.round(s.reported_health_weight * 100) });
    if (score) Object.assign(values, { performance: Math.round(s.performance) });
    const stats = { sitesSearched: s.sites, sitesTotal: v.num_sites, health: v.health, initialHealth: v.initial_health, timeLeft: values.time_left, endedBy: s.ended_by ?? null, performance: score ? values.performance : null };
    return { values, stats };
  }

  async step_practice() {
    const p = this.config.practice;
    this.slot = 'practice';
    const st = this.state.practice ??= { slot: 'practice', strategy: p.strategy, seed: p.seed, phase: 'sites' };
    if (!st.engine) {
      const engine = this.wasm.study.mission('practice', st.strategy, st.seed);
      engine.begin(undefined, undefined);
      st.engine = engine.snapshot();
      engine.free?.();
      this.save();
    }
    const summary = await this.playMission(st, { practice: true, title: tr('practice.title') });
    if (!st.told) {
      this.queue.push('event', { name: 'practice_done', sites: summary.sites, time_spent_s: summary.elapsed_s });
      st.told = true;
      this.save();
    }
    const engine = this.wasm.study.restore(st.engine);
    const { values, stats } = this.results(engine, true);
    engine.free?.();
    const t = this.config.summary;
    const all = { ...this.texts(), ...values };
    await this.ui.missionSummary({ title: fill(t.practice_title, all), paragraphs: t.practice_paragraphs.map((p) => fill(p, all)), stats, name: 'practice-done' });
    delete st.engine;
  }

  async step_mission(m) {
    const c = this.config;
    const order = this.state.session.order;
    this.state.missions ??= {};
    let st = this.state.missions[m];
    this.slot = m;
    if (!st) {
      // The collector's seeds when it dealt them (it replays the missions on them); a
      // simulated person's fresh seeds are its own (the pilot's for the same person; the
      // collector takes a pilot session's seeds as played); else the page's own.
      const dealt = this.state.session?.missionSeeds?.[m];
      const seed = this.wasm.study.seed(m, this.env.missionSeed?.(m) ?? dealt ?? this.wasm.randomSeed());
      st = this.state.missions[m] = { slot: m, strategy: order[m], seed, phase: 'preference' };
      this.save();
    }
    const values = { ...this.texts(), mission_number: m + 1 };
    if (st.phase === 'preference') {
      const pref = c.preference;
      const v = await this.ui.slider({ title: fill(pref.title, values), prompt: fill(pref.prompt, values), left: pref.left_label, right: pref.right_label, name: 'preference' });
      st.preference = v / 100;
      st.phase = 'initial_trust';
      this.save();
    }
    if (st.phase === 'initial_trust') {
      const v = await initialTrust((o) => this.ui.slider(o), c.trust_rating, m);
      const engine = this.wasm.study.mission(m, st.strategy, st.seed);
      const start = engine.begin(st.preference, v === undefined ? undefined : v / 100);
      st.engine = engine.snapshot();
      engine.free?.();
      st.phase = 'sites';
      this.queue.push('event', { name: 'mission_start', ...start });
      this.save();
    }
    if (st.phase === 'sites') {
      await this.playMission(st, { practice: false, title: tr('mission.title', { mission_number: m + 1 }) });
      st.phase = 'results';
      this.save();
    }
    if (st.phase === 'results') {
      const engine = this.wasm.study.restore(st.engine);
      const { values: results, stats } = this.results(engine, false);
      engine.free?.();
      const t = this.config.summary;
      const all = { ...values, ...results };
      await this.ui.missionSummary({ title: fill(t.title, all), paragraphs: t.paragraphs.map((p) => fill(p, all)), stats, name: 'mission-summary' });
      st.phase = 'done';
      this.save();
    }
  }

  /**
   * The break between missions: the participant continues when ready; the screen counts down
   * `mission_break.max_s` and then asks them to continue. An `event` `mission_break` records how
   * long it lasted (real ms).
   */
  async step_break(m) {
    const b = this.config.mission_break;
    const values = { ...this.texts(), mission_number: m + 1, next_mission: m + 2, break_min: b.max_s / 60, break_s: b.max_s };
    const shownAt = this.timers.now();
    const realAt = this.timers.realNow();
    const left = () => Math.max(0, b.max_s - (this.timers.now() - shownAt) / 1000);
    const done = this.ui.breakScreen({ title: fill(b.title, values), paragraphs: b.paragraphs.map((p) => fill(p, values)), maxS: b.max_s, left: formatClock(b.max_s) });
    const tick = this.timers.every(1000, () => this.ui.breakLeft(formatClock(left()), left() === 0));
    await done;
    tick();
    const durationMs = Math.round(this.timers.realNow() - realAt);
    this.queue.push('event', { name: 'mission_break', after_mission: m, duration_ms: durationMs, max_s: b.max_s, over_max: left() === 0 });
  }

  /**
   * Plays the sites of a mission (or the practice) from where its engine's snapshot left off,
   * through the MissionPlayer (mission-player.js, shared with the jsPsych plugin): each site's
   * record is queued (a practice site's as an `event` `practice_trial`), the state saved as it
   * changes. Returns the mission's summary.
   */
  playMission(st, { practice, title }) {
    const player = new MissionPlayer({
      study: this.wasm.study, view: this.ui.mission, page: (o) => this.ui.page(o), visibility: this.ui.visibility,
      timers: this.timers, Stopwatch: this.Stopwatch, mission: this.config.mission, trustRating: this.config.trust_rating,
      hiddenTab: this.briefing().hidden_tab, responseTimes: this.env.responseTimes,
      onTrial: (trial) => (practice ? this.queue.push('event', { name: 'practice_trial', ...trial }) : this.queue.push('trial', trial)),
      onEvent: (event) => this.queue.push('event', event),
      persist: () => this.save(),
    });
    return player.play(st, { title });
  }

  step_summary(m) {
    const st = this.state.missions[m];
    if (st.engine) {
      const engine = this.wasm.study.restore(st.engine);
      this.queue.push('mission_summary', engine.summary());
      engine.free?.();
    }
    delete st.engine; // no longer needed; keeps browser storage small
  }

  async step_debrief() {
    const d = this.config.debrief;
    await this.ui.page({ title: d.title, paragraphs: d.paragraphs, button: tr('button.finish'), name: 'debrief' });
  }

  /**
   * Completion: waits until every record is acknowledged (or, if the endpoint stays unreachable
   * for saving.fallback_after_s, until the participant has downloaded the data), then shows the
   * completion code and/or redirects.
   */
  async step_complete() {
    const c = this.config;
    const fallbackMs = (c.saving?.fallback_after_s ?? 90) * 1000;
    this.ui.finishing({ title: tr('saving.title'), onRetry: () => this.queue.retryNow() });
    let downloaded = this.state.downloaded ?? false;
    let code = this.state.completionCode ?? null;
    if (!this.state.completionDone) {
      while (!downloaded) {
        const ok = this.queue.pending === 0 || await this.queue.flush();
        if (ok && this.queue.pending === 0) {
          try {
            const r = await this.endpoint.complete();
            code = r.completionCode;
            break;
          } catch (e) {
            // Another attempt of this participant (another browser) completed first.
            if (e.status === 409 && e.body?.field === 'participant') {
              this.state.alreadyCompleted = true;
              this.save();
              return this.alreadyCompleted();
            }
            this.queue.firstFailureAt ??= this.timers.now();
            this.queue.lastError = e.message;
          }
        }
        const failing = this.queue.failingFor();
        this.ui.finishingStatus(tr('saving.still_trying', { pending: this.queue.pending }));
        if (failing !== null && failing > fallbackMs) {
          await this.ui.downloadFallback({
            contact: c.researcher_contact, filename: `trustaware-${c.study_id}-${this.state.session.sessionId}.json`,
            intro: tr('download.unreachable'),
            makeBlob: () => this.dataBlob(), codeAfter: !this.endpoint.givesCode && !!c.completion.code,
          });
          downloaded = true;
          this.queue.push('event', { name: 'download_fallback' });
          break;
        }
        await this.timers.sleep(2000);
      }
      if (this.endpoint.needsDownload && !downloaded) {
        await this.ui.downloadFallback({
          contact: c.researcher_contact, filename: `trustaware-${c.study_id}-${this.state.session.sessionId}.json`,
          intro: tr('download.local'), makeBlob: () => this.dataBlob(),
          codeAfter: !!c.completion.code,
        });
        downloaded = true;
      }
      this.state.completionDone = true;
      this.state.downloaded = downloaded;
      // The page config's code is only for endpoints that give none (DataPipe, JATOS,
      // download); a collector's code is earned from the collector, or there is none.
      this.state.completionCode = code || (this.endpoint.givesCode ? null : c.completion.code) || null;
      this.save();
    }
    const finalCode = this.state.completionCode;
    const redirect = this.ui.buildRedirect(c.completion.redirect_url, finalCode);
    this.ui.completion({ title: tr('completion.title'), code: finalCode, redirectUrl: redirect, delaySeconds: c.completion.redirect_delay_s ?? 5 });
    this.ui.studyCompleted({ code: finalCode, records: this.queue.all() });
    if (redirect) this.ui.redirect(redirect, c.completion.redirect_delay_s ?? 5);
  }

  dataBlob() {
    const body = { study_id: this.config.study_id, session_id: this.state.session.sessionId, participant: this.env.participant, records: this.queue.all() };
    return new Blob([JSON.stringify(body, null, 1)], { type: 'application/json' });
  }
}

/** What a participant who declines does on `platform`, in the study's language (none for others). */
function platformText(platform) {
  return Object.hasOwn(DECLINED_ON_PLATFORM, platform) ? tr(DECLINED_ON_PLATFORM[platform]) : undefined;
}
