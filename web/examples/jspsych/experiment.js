// An example jsPsych 8 experiment around the trust-aware mission plugin (docs/jspsych.md):
// jsPsych's own consent (html-button-response), questionnaires (survey-likert for Likert
// scales, html-slider-response for slider scales: the Muir trust, reliance and NASA-TLX items
// of the study config), a practice and three counterbalanced missions
// (web/jspsych/plugin-trustaware-mission.js, the trust slider after each site), saved with
// jsPsych's data module. Every text comes from the study config, loaded at run time.
//
// URL parameters: `study` (the config, default web/studies/default.json), `row` (0-2, the
// Latin-square row of the study design; default random), `simulate` (`visual` or `data-only`:
// jsPsych's simulation mode, the model's simulated person playing), `person` (the simulated
// person's seed, as the study page's `sim_seed`), `speed` (a visual simulation's speed).
import init, { SimulatedHuman, studyDesign } from '../../pkg/trustaware.js';
import TrustawareMission from '../../jspsych/plugin-trustaware-mission.js';
import { fill, resolveItem } from '../../app/config.js';
import { h } from '../../app/views/dom.js';

const g = /** @type {any} */ (globalThis);
const params = new URLSearchParams(location.search);

/** A heading and paragraphs as jsPsych's HTML stimulus (built as text nodes: no markup from the config). */
const html = (title, paragraphs = []) => h('div', { class: 'prose' }, title ? h('h1', {}, title) : null, paragraphs.map((p) => h('p', {}, p))).outerHTML;

/** The instruments the example asks after each mission. */
const AFTER_MISSION = ['muir_trust', 'reliance_intentions', 'nasa_tlx'];

/**
 * A questionnaire of the config as jsPsych trials: its Likert items on one survey-likert page,
 * each slider item an html-slider-response trial; every row carries the instrument and the item ids.
 */
function questionnaire(q, mission) {
  const items = q.items.map((raw) => resolveItem(q, raw));
  const likert = items.filter((it) => it.type === 'likert');
  /** @type {object[]} */
  const trials = [];
  if (likert.length > 0) {
    trials.push({
      type: g.jsPsychSurveyLikert, preamble: html(q.title, q.intro ? [q.intro] : []),
      // Unnamed (responses Q0, Q1, ... in the order of `items`): survey-likert 2.2.0's visual
      // simulation cannot answer named questions.
      questions: likert.map((it) => ({ prompt: it.text, labels: it.labels, required: it.required })),
      data: { instrument: q.instrument, items: likert.map((it) => it.id), mission },
    });
  }
  for (const it of items.filter((x) => x.type === 'slider')) {
    trials.push({
      type: g.jsPsychHtmlSliderResponse, stimulus: html(q.title, [it.text]), labels: [it.left_label, it.right_label],
      min: it.min, max: it.max, step: it.step, slider_start: it.min + Math.round((it.max - it.min) / 2 / it.step) * it.step, require_movement: it.required,
      data: { instrument: q.instrument, item: it.id, mission },
    });
  }
  return trials;
}

async function main() {
  const config = await (await fetch(params.get('study') ?? '../../studies/default.json')).json();
  await init();
  const design = studyDesign();
  const jsPsych = g.initJsPsych({
    on_finish: () => {
      jsPsych.data.get().localSave('json', `trustaware-jspsych-${config.study_id}.json`);
      jsPsych.data.displayData('json');
      document.documentElement.dataset.experiment = 'finished';
    },
  });
  g.experiment = { jsPsych };
  const row = params.has('row') ? Number(params.get('row')) : jsPsych.randomization.randomInt(0, 2);
  if (![0, 1, 2].includes(row)) throw new Error(`row: must be 0, 1 or 2 (a row of the Latin square), got ${JSON.stringify(params.get('row'))}`);
  const order = design.latin_square[row];
  // The simulated person (under simulation): the same one across the trials, as on the study page.
  const personSeed = Number(params.get('person') ?? jsPsych.randomization.randomInt(0, 2 ** 31));
  if (!Number.isSafeInteger(personSeed) || personSeed < 0) throw new Error(`person: must be a whole number from 0 (the simulated person's seed), got ${JSON.stringify(params.get('person'))}`);
  jsPsych.data.addProperties({ study_id: config.study_id, latin_square_row: row });

  const c = config.consent;
  const mission = {
    mission: config.mission, practice: config.practice, agent: config.agent, trust_rating: config.trust_rating,
    choice_keys: config.choice_keys ?? null, locale: config.locale ?? null, strings: config.strings ?? null,
  };
  /** @type {object[]} jsPsych's timeline: one object per trial */
  const timeline = [{
    type: g.jsPsychHtmlButtonResponse, stimulus: html(c.title, c.paragraphs), choices: [c.decline_label, c.agree_label],
    data: { trustaware: 'consent' },
    on_finish: (data) => { if (data.response !== 1) jsPsych.abortExperiment(html(c.declined_title, [c.declined_message])); },
    simulation_options: { data: { response: 1 } }, // the simulated participant agrees
  }];
  if (config.practice.num_sites > 0) timeline.push({ type: TrustawareMission, ...mission, slot: 'practice' });
  order.forEach((strategy, m) => {
    const p = config.preference;
    timeline.push({
      type: g.jsPsychHtmlSliderResponse, stimulus: html(fill(p.title, { mission_number: m + 1 }), [p.prompt]),
      labels: [p.left_label, p.right_label], require_movement: true, data: { trustaware: 'preference', mission: m },
      // The simulated person reports its own preference (the study page's simulated participant's).
      simulation_options: { data: { response: SimulatedHuman.reportedPreference(personSeed, m) } },
    }, {
      type: TrustawareMission, ...mission, slot: m, strategy,
      preference: () => jsPsych.data.get().filter({ trustaware: 'preference', mission: m }).values()[0].response,
    });
    for (const q of config.post_mission_questionnaires.filter((x) => AFTER_MISSION.includes(x.instrument))) timeline.push(...questionnaire(q, m));
  });

  const simulate = params.get('simulate');
  if (simulate === 'visual' || simulate === 'data-only') {
    await jsPsych.simulate(timeline, simulate, { default: { person_seed: personSeed, speed: Number(params.get('speed') ?? 1) } });
  } else {
    await jsPsych.run(timeline);
  }
}

main().catch((e) => {
  console.error(e);
  document.documentElement.dataset.experiment = 'failed';
  document.body.append(h('p', { class: 'card fatal', id: 'experiment-error' }, e.message));
});
