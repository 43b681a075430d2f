// The study config: loading, validation (a list of {field, reason} for the researcher) and its
// hash. Every text, timing, count and choice of the study lives in the config
// (web/studies/default.json; docs/study.md documents each field); the page's own words are in
// the catalogue of strings.js, which a config's `strings` override.
import { DEFAULT_CHOICE_KEYS, NAMED_KEYS, STRINGS, t } from './strings.js';
import { PLATFORMS } from './params.js';

export { fill, formatClock } from './strings.js';

export const INSTRUMENTS = ['demographics', 'propensity_to_trust', 'personality', 'decision_style',
  'muir_trust', 'reliance_intentions', 'nasa_tlx', 'custom'];
const PER_MISSION = ['muir_trust', 'reliance_intentions', 'nasa_tlx', 'custom'];
const ITEM_TYPES = ['slider', 'likert', 'choice', 'number', 'text'];
const ENDPOINTS = ['collector', 'datapipe', 'jatos', 'postmessage', 'download'];

/** The keys each config object may hold; any other is reported as an unknown field. */
const TOP_KEYS = ['schema_version', 'study_id', 'title', 'researcher_contact', 'min_screen', 'endpoint', 'saving',
  'completion', 'consent', 'demographics', 'pre_questionnaires', 'instructions', 'practice', 'mission', 'conditions',
  'agent', 'preference', 'trust_rating', 'post_mission_questionnaires', 'debrief', 'allow_speed', 'allow_simulation',
  'mission_display', 'comprehension', 'summary', 'mission_break', 'questionnaire_page_size', 'locale', 'strings', 'choice_keys',
  // The study's directional hypotheses: read by `trustaware power`, `check` and `prereg` and checked by `serve` (Rust's
  // crate::hypothesis); the page plays none of them.
  'hypotheses'];
const ENDPOINT_KEYS = {
  collector: ['type', 'url', 'timeout_ms'],
  datapipe: ['type', 'experiment_id', 'api', 'timeout_ms'],
  jatos: ['type', 'script'],
  postmessage: ['type', 'target_origin', 'timeout_ms'],
  download: ['type'],
};
const ITEM_KEYS = ['id', 'text', 'type', 'required', 'reverse', 'subscale', 'labels', 'min', 'max', 'step', 'left_label', 'right_label', 'options', 'attention'];
/** The keys a questionnaire's `scale` (defaults for every item) may hold: not an item's identity or its check. */
const SCALE_KEYS = ITEM_KEYS.filter((k) => !['id', 'attention'].includes(k));
const OPTION_KEYS = ['value', 'label', 'other'];
/** Item types that may be attention checks: those whose answer is one of a declared few. */
const ATTENTION_TYPES = ['likert', 'choice'];
const QUESTIONNAIRE_KEYS = ['instrument', 'title', 'intro', 'source', 'adapted', 'scale', 'items', 'page_size'];
/** The smallest `completion.parent_field_chars`: room for the summary of a short study. */
export const MIN_PARENT_FIELD_CHARS = 500;
const ORIGIN = /^https?:\/\/[A-Za-z0-9.-]+(?::\d{1,5})?$/;

/**
 * The smallest window (CSS pixels) the study's screens are laid out and tested for; the default
 * when a config leaves `min_screen` out (`null` turns the check off); the message, left out, is
 * the interface string `size.message` in the study's language.
 */
export const DEFAULT_MIN_SCREEN = Object.freeze({
  width: 1024, height: 600,
  message: STRINGS['size.message'],
});

/** The config's `min_screen` with the defaults filled in, or null when the check is off. */
export function minScreen(c) {
  if (c.min_screen === null) return null;
  return { ...DEFAULT_MIN_SCREEN, message: t('size.message'), ...(c.min_screen ?? {}) };
}

/**
 * The placeholders each kind of config text may use besides the study's briefing numbers (the
 * keys of the wasm `Study.briefing()`, trustaware::study::Briefing): a mission's number, and on
 * the summary screens the mission's results from the engine's summary and view. Any other
 * `{name}` in these texts is a config error naming the field and the placeholder.
 */
export const SUMMARY_PLACEHOLDERS = ['sites_searched', 'sites_total', 'health_left', 'health_left_pct', 'time_left', 'time_spent_pct'];
export const PLACEHOLDERS = {
  instructions: ['use_key', 'without_key'],
  comprehension: ['use_key', 'without_key'],
  preference: ['mission_number'],
  summary: ['mission_number', ...SUMMARY_PLACEHOLDERS, 'performance', 'preference'],
  // `summary.show_score: false`: the screen shows no score, so its texts may not either.
  summary_no_score: ['mission_number', ...SUMMARY_PLACEHOLDERS, 'preference'],
  practice_summary: SUMMARY_PLACEHOLDERS,
  mission_break: ['mission_number', 'next_mission', 'break_min', 'break_s'],
};

/** Fetches and parses the config at `url`; throws an Error whose `problems` lists what failed. */
export async function loadConfig(url, fetchImpl = fetch) {
  let res;
  try {
    res = await fetchImpl(url, { cache: 'no-cache' });
  } catch (e) {
    throw configError([{ field: '(file)', reason: `could not load ${url}: ${e.message}` }]);
  }
  if (!res.ok) throw configError([{ field: '(file)', reason: `could not load ${url}: HTTP ${res.status}` }]);
  const text = await res.text();
  let config;
  try {
    config = JSON.parse(text);
  } catch (e) {
    throw configError([{ field: '(file)', reason: `${url} is not valid JSON: ${e.message}` }]);
  }
  return { config, text };
}

export function configError(problems) {
  return Object.assign(new Error(`invalid study config: ${problems.map((p) => `${p.field}: ${p.reason}`).join('; ')}`), { problems });
}

/** `sha256:<hex>` of the config text (FNV-1a when SubtleCrypto is unavailable, e.g. over http). */
export async function hashConfig(text) {
  if (globalThis.crypto?.subtle) {
    const digest = await crypto.subtle.digest('SHA-256', new TextEncoder().encode(text));
    return `sha256:${[...new Uint8Array(digest)].map((b) => b.toString(16).padStart(2, '0')).join('')}`;
  }
  let h = 0x811c9dc5;
  for (let i = 0; i < text.length; i++) h = Math.imul(h ^ text.charCodeAt(i), 0x01000193) >>> 0;
  return `fnv1a:${h.toString(16)}`;
}

/**
 * The checks the config's validation is made of, each adding `{field, reason}` to `problems`
 * (shared by validateConfig and the section checks the jsPsych plugin uses).
 * @param {Array<{field: string, reason: string}>} problems
 */
function checkers(problems) {
  const bad = (field, reason) => problems.push({ field, reason });
  const isObj = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);
  const str = (v, field, { optional = false, empty = false } = {}) => {
    if (v === undefined || v === null) { if (!optional) bad(field, 'is required (text)'); return; }
    if (typeof v !== 'string') bad(field, 'must be text');
    else if (!empty && v.trim() === '') bad(field, 'must not be empty');
  };
  const num = (v, field, lo, hi, { integer = false, optional = false } = {}) => {
    if (v === undefined || v === null) { if (!optional) bad(field, `is required (a number from ${lo} to ${hi})`); return; }
    if (typeof v !== 'number' || !Number.isFinite(v)) { bad(field, 'must be a number'); return; }
    if (integer && !Number.isInteger(v)) bad(field, 'must be a whole number');
    if (v < lo || v > hi) bad(field, `must be from ${lo} to ${hi}, got ${v}`);
  };
  const texts = (v, field) => {
    if (!Array.isArray(v) || v.length === 0) { bad(field, 'must be a list of paragraphs (text)'); return; }
    v.forEach((p, i) => str(p, `${field}[${i}]`));
  };
  const obj = (v, field) => {
    if (!isObj(v)) { bad(field, 'is required (an object)'); return false; }
    return true;
  };
  const url = (v, field) => {
    if (v === undefined || v === null || v === '') return;
    if (typeof v !== 'string' || !/^https?:\/\/[^/]/.test(v)) bad(field, 'must be an http(s) URL or empty');
  };
  // A misspelt key would otherwise be ignored silently (and its default used).
  const known = (o, field, keys) => {
    if (!isObj(o)) return;
    for (const k of Object.keys(o)) if (!keys.includes(k)) bad(field ? `${field}.${k}` : k, 'unknown field');
  };
  const origin = (v, field) => {
    if (v === '*') bad(field, 'must be the parent page\'s origin (like https://yourschool.qualtrics.com), not "*": with "*" any page embedding the study would receive the data and the completion code');
    else if (typeof v !== 'string' || !ORIGIN.test(v)) bad(field, 'must be an origin: http(s)://host[:port], no path');
  };
  return { bad, isObj, str, num, texts, obj, url, known, origin };
}

/** The config's `trust_rating` section (the trust slider's texts and whether a rating opens each mission). */
function trustRating(t, { bad, str, obj, known }) {
  if (!obj(t, 'trust_rating')) return;
  if (t.pre_mission !== undefined && typeof t.pre_mission !== 'boolean') bad('trust_rating.pre_mission', 'must be true or false (true, the default: a trust rating before each mission, given to the agent; false: none, as in the paper)');
  for (const k of ['prompt', 'left_label', 'right_label']) str(t[k], `trust_rating.${k}`);
  str(t.initial_prompt, 'trust_rating.initial_prompt', { optional: t.pre_mission === false });
  known(t, 'trust_rating', ['pre_mission', 'initial_prompt', 'prompt', 'left_label', 'right_label']);
}

/**
 * The missions, practice and agent (`c.mission`, `c.practice`, `c.agent`): one check, the
 * engine's own, the wasm `Study` (its error names the field). Returns the study's briefing, or
 * null when they are not valid.
 */
function missions(c, Study, { bad, isObj, obj }) {
  if (!(isObj(c.mission) && isObj(c.practice) && isObj(c.agent))) {
    for (const k of ['mission', 'practice', 'agent']) obj(c[k], k);
    return null;
  }
  try {
    const study = new Study({ mission: c.mission, practice: c.practice, agent: c.agent });
    const briefing = study.briefing();
    study.free();
    return briefing;
  } catch (e) {
    bad(e.field || '(missions)', e.reason ?? e.message);
    return null;
  }
}

/**
 * The problems of the jsPsych plugin's study parameters (`{mission, practice, agent,
 * trust_rating, choice_keys, locale, strings}`, the study config's own sections; the last three
 * null for the defaults), as validateConfig reports them.
 */
export function sectionProblems(c, Study) {
  const problems = [];
  const check = checkers(problems);
  missions(c, Study, check);
  trustRating(c.trust_rating, check);
  language({ choice_keys: c.choice_keys ?? undefined, locale: c.locale ?? undefined, strings: c.strings ?? undefined }, check.bad);
  return problems;
}

/**
 * Checks a parsed config; returns a list of problems `{field, reason}` (empty when valid).
 * Fields are dotted paths into the config (`mission.num_sites`, `pre_questionnaires[1].items[3].id`).
 * `wasm` is the loaded module's `{Study, design}`: the missions, the practice and the agent are
 * checked by the Rust study itself (trustaware::study::StudyMissions, which plays them), and
 * the strategy names come from it.
 */
export function validateConfig(c, { Study, design }) {
  const STRATEGIES = design.strategies;
  const problems = [];
  const { bad, isObj, str, num, texts, obj, url, known, origin } = checkers(problems);

  if (!isObj(c)) { bad('(file)', 'must be a JSON object'); return problems; }
  known(c, '', TOP_KEYS);
  if (c.allow_simulation !== undefined && typeof c.allow_simulation !== 'boolean') bad('allow_simulation', 'must be true or false (true lets ?simulate=1 run the simulated participant, for piloting; leave it out for a real study)');
  if (c.allow_speed !== undefined && typeof c.allow_speed !== 'boolean') bad('allow_speed', 'must be true or false (true lets ?speed= apply without ?simulate=1, for piloting)');
  num(c.schema_version, 'schema_version', 1, 1, { integer: true });
  if (typeof c.study_id !== 'string' || !/^[A-Za-z0-9._-]{1,128}$/.test(c.study_id)) {
    bad('study_id', 'must be 1 to 128 characters of A-Z a-z 0-9 . _ -');
  }
  str(c.title, 'title');
  language(c, bad);
  if (c.min_screen !== undefined && c.min_screen !== null && obj(c.min_screen, 'min_screen')) {
    num(c.min_screen.width, 'min_screen.width', 0, 10000, { integer: true });
    num(c.min_screen.height, 'min_screen.height', 0, 10000, { integer: true });
    str(c.min_screen.message, 'min_screen.message', { optional: true });
    known(c.min_screen, 'min_screen', ['width', 'height', 'message']);
  }
  if (c.mission_display !== undefined && obj(c.mission_display, 'mission_display')) {
    const d = c.mission_display;
    if (d.highlight_recommendation !== undefined && typeof d.highlight_recommendation !== 'boolean') bad('mission_display.highlight_recommendation', 'must be true or false (true outlines the recommended choice button)');
    known(d, 'mission_display', ['highlight_recommendation']);
  }
  if (obj(c.endpoint, 'endpoint')) {
    const e = c.endpoint;
    if (!ENDPOINTS.includes(e.type)) bad('endpoint.type', `must be one of ${ENDPOINTS.join(', ')}`);
    else known(e, 'endpoint', ENDPOINT_KEYS[e.type]);
    if (e.type === 'collector' && e.url !== undefined && e.url !== '' && (typeof e.url !== 'string' || !/^https?:\/\/[^/]/.test(e.url))) {
      bad('endpoint.url', 'must be "" (the same origin as the page) or an http(s) URL');
    }
    if (e.type === 'datapipe') {
      str(e.experiment_id, 'endpoint.experiment_id');
      if (e.api !== undefined && (typeof e.api !== 'string' || !/^https?:\/\/./.test(e.api))) bad('endpoint.api', 'must be the http(s) URL of the DataPipe API (leave it out for https://pipe.jspsych.org/api)');
    }
    if (e.type === 'jatos' && e.script !== undefined) str(e.script, 'endpoint.script');
    if (['collector', 'datapipe'].includes(e.type)) num(e.timeout_ms, 'endpoint.timeout_ms', 1000, 600000, { optional: true });
    if (e.type === 'postmessage') origin(e.target_origin, 'endpoint.target_origin');
  }
  if (c.saving !== undefined && obj(c.saving, 'saving')) {
    num(c.saving.fallback_after_s, 'saving.fallback_after_s', 5, 3600);
    known(c.saving, 'saving', ['fallback_after_s']);
  }
  if (obj(c.completion, 'completion')) {
    str(c.completion.code, 'completion.code', { optional: true, empty: true });
    redirect(c.completion, url, origin, bad);
    num(c.completion.redirect_delay_s, 'completion.redirect_delay_s', 0, 600, { optional: true });
    if (c.completion.parent_origin !== undefined && c.completion.parent_origin !== null && c.completion.parent_origin !== '') origin(c.completion.parent_origin, 'completion.parent_origin');
    num(c.completion.parent_field_chars, 'completion.parent_field_chars', MIN_PARENT_FIELD_CHARS, 1e6, { integer: true, optional: true });
    known(c.completion, 'completion', ['code', 'redirect_url', 'redirect_origin', 'redirect_delay_s', 'parent_origin', 'parent_field_chars']);
  }
  if (obj(c.consent, 'consent')) {
    known(c.consent, 'consent', ['title', 'paragraphs', 'agree_label', 'decline_label', 'declined_title', 'declined_message', 'decline_redirect_url', 'declined_on_platform']);
    if (c.consent.declined_on_platform !== undefined) {
      if (!isObj(c.consent.declined_on_platform)) bad('consent.declined_on_platform', `must be an object of platform: text (${PLATFORMS.join(', ')})`);
      else {
        known(c.consent.declined_on_platform, 'consent.declined_on_platform', PLATFORMS);
        for (const [k, v] of Object.entries(c.consent.declined_on_platform)) str(v, `consent.declined_on_platform.${k}`, { empty: true });
      }
    }
    for (const k of ['title', 'agree_label', 'decline_label', 'declined_title', 'declined_message']) str(c.consent[k], `consent.${k}`);
    texts(c.consent.paragraphs, 'consent.paragraphs');
    url(c.consent.decline_redirect_url, 'consent.decline_redirect_url');
  }
  const ids = new Set();
  const questionnaire = (q, field, { perMission }) => {
    if (!obj(q, field)) return;
    known(q, field, QUESTIONNAIRE_KEYS);
    if (q.scale !== undefined) { if (isObj(q.scale)) known(q.scale, `${field}.scale`, SCALE_KEYS); else bad(`${field}.scale`, 'must be an object (defaults for every item)'); }
    if (q.page_size !== undefined) num(q.page_size, `${field}.page_size`, 1, 500, { integer: true });
    if (!INSTRUMENTS.includes(q.instrument)) bad(`${field}.instrument`, `must be one of ${INSTRUMENTS.join(', ')}`);
    else if (perMission !== PER_MISSION.includes(q.instrument) && q.instrument !== 'custom') {
      bad(`${field}.instrument`, perMission ? 'is not a per-mission instrument' : 'is asked after each mission; list it in post_mission_questionnaires');
    }
    str(q.title, `${field}.title`);
    str(q.source, `${field}.source`);
    if (typeof q.adapted !== 'boolean') bad(`${field}.adapted`, 'must be true or false (true when the exact published wording is not used)');
    if (!Array.isArray(q.items) || q.items.length === 0) { bad(`${field}.items`, 'must be a non-empty list'); return; }
    const seen = new Set();
    q.items.forEach((raw, i) => {
      const f = `${field}.items[${i}]`;
      if (!isObj(raw)) { bad(f, 'must be an object'); return; }
      known(raw, f, ITEM_KEYS);
      const it = { ...(q.scale ?? {}), ...raw };
      if (typeof it.id !== 'string' || !/^[A-Za-z0-9_.-]{1,64}$/.test(it.id)) bad(`${f}.id`, 'must be 1 to 64 characters of A-Z a-z 0-9 _ . -');
      else if (seen.has(it.id)) bad(`${f}.id`, `duplicate id "${it.id}"`);
      seen.add(it.id);
      str(it.text, `${f}.text`);
      if (it.reverse !== undefined && typeof it.reverse !== 'boolean') bad(`${f}.reverse`, 'must be true or false');
      if (it.subscale !== undefined && (typeof it.subscale !== 'string' || !/^[A-Za-z0-9_.-]{1,64}$/.test(it.subscale))) bad(`${f}.subscale`, 'must be 1 to 64 characters of A-Z a-z 0-9 _ . -');
      const type = it.type ?? 'likert';
      if (!ITEM_TYPES.includes(type)) { bad(`${f}.type`, `must be one of ${ITEM_TYPES.join(', ')}`); return; }
      // The record's rule (crate/src/record.rs): a reverse-keyed answer needs min and max, which only numeric items record.
      if (it.reverse === true && !['likert', 'slider', 'number'].includes(type)) bad(`${f}.reverse`, 'a reverse-keyed item needs min and max (scored as min + max - value): only likert, slider and number items have them');
      if (type === 'slider') {
        num(it.min, `${f}.min`, -1e6, 1e6); num(it.max, `${f}.max`, -1e6, 1e6); num(it.step, `${f}.step`, 1e-6, 1e6);
        if (it.min >= it.max) bad(`${f}.max`, 'must be above min');
      }
      if (type === 'likert' && (!Array.isArray(it.labels) || it.labels.length < 2 || it.labels.length > 11)) bad(`${f}.labels`, 'must list 2 to 11 point labels');
      if (type === 'choice') {
        if (!Array.isArray(it.options) || it.options.length < 2) bad(`${f}.options`, 'must list at least 2 options {value, label}');
        else {
          it.options.forEach((o, j) => {
            str(o?.value, `${f}.options[${j}].value`); str(o?.label, `${f}.options[${j}].label`); known(o, `${f}.options[${j}]`, OPTION_KEYS);
            if (o?.other !== undefined && typeof o.other !== 'boolean') bad(`${f}.options[${j}].other`, 'must be true or false (true shows a text box when this option is chosen)');
          });
          const others = it.options.map((o, j) => (o?.other === true ? j : -1)).filter((j) => j >= 0);
          if (others.length > 1) bad(`${f}.options[${others[1]}].other`, 'only one option may be "other" (the one with the text box)');
        }
      }
      if (type === 'number') {
        num(it.min, `${f}.min`, -1e9, 1e9); num(it.max, `${f}.max`, -1e9, 1e9);
        if (typeof it.min === 'number' && typeof it.max === 'number' && it.min > it.max) bad(`${f}.max`, 'must not be below min');
        if (it.step !== undefined && !(typeof it.step === 'number' && it.step > 0 && it.step <= 1e9)) bad(`${f}.step`, 'must be a number above 0 (1 allows whole numbers only)');
      }
      if (raw.attention !== undefined) attention(raw.attention, it, type, `${f}.attention`);
    });
    ids.add(q.instrument);
  };
  /** An attention check: `{expected}`, one of the item's own answers; the item must be required. */
  const attention = (a, it, type, field) => {
    if (!isObj(a)) { bad(field, 'must be an object {expected} (the answer a reading participant gives)'); return; }
    known(a, field, ['expected']);
    if (!ATTENTION_TYPES.includes(type)) { bad(field, `only ${ATTENTION_TYPES.join(' and ')} items can be attention checks, not ${type}`); return; }
    if (it.required === false) bad(`${field.slice(0, -'.attention'.length)}.required`, 'an attention check must be required (a skipped one would count as failed)');
    if (type === 'likert') {
      const n = Array.isArray(it.labels) ? it.labels.length : 0;
      if (!Number.isInteger(a.expected) || a.expected < 1 || a.expected > n) bad(`${field}.expected`, `must be the number of one of the item's points, 1 to ${n}, got ${JSON.stringify(a.expected)}`);
    } else if (Array.isArray(it.options) && !it.options.some((o) => o?.value === a.expected)) {
      bad(`${field}.expected`, `must be the value of one of the item's options (${it.options.map((o) => JSON.stringify(o?.value)).join(', ')}), got ${JSON.stringify(a.expected)}`);
    }
  };
  num(c.questionnaire_page_size, 'questionnaire_page_size', 1, 500, { integer: true, optional: true });
  questionnaire(c.demographics, 'demographics', { perMission: false });
  if (!Array.isArray(c.pre_questionnaires)) bad('pre_questionnaires', 'must be a list (may be empty)');
  else c.pre_questionnaires.forEach((q, i) => questionnaire(q, `pre_questionnaires[${i}]`, { perMission: false }));
  if (!Array.isArray(c.post_mission_questionnaires)) bad('post_mission_questionnaires', 'must be a list (may be empty)');
  else c.post_mission_questionnaires.forEach((q, i) => questionnaire(q, `post_mission_questionnaires[${i}]`, { perMission: true }));
  if (obj(c.instructions, 'instructions')) { str(c.instructions.title, 'instructions.title'); texts(c.instructions.paragraphs, 'instructions.paragraphs'); known(c.instructions, 'instructions', ['title', 'paragraphs']); }
  // The missions, practice and agent: one check, the engine's own (its error names the field).
  const briefing = missions(c, Study, { bad, isObj, obj });
  if (obj(c.conditions, 'conditions')) {
    const s = c.conditions.strategies;
    known(c.conditions, 'conditions', ['strategies', 'counterbalance']);
    if (!Array.isArray(s) || s.length !== 3 || STRATEGIES.some((x) => !s.includes(x))) bad('conditions.strategies', `must list ${STRATEGIES.join(', ')} (each once)`);
    if (!['latin-square', 'fixed'].includes(c.conditions.counterbalance)) bad('conditions.counterbalance', 'must be "latin-square" or "fixed"');
  }
  if (obj(c.preference, 'preference')) {
    for (const k of ['title', 'prompt', 'left_label', 'right_label']) str(c.preference[k], `preference.${k}`);
    known(c.preference, 'preference', ['title', 'prompt', 'left_label', 'right_label']);
  }
  trustRating(c.trust_rating, { bad, str, obj, known });
  if (c.comprehension !== undefined && c.comprehension !== null && obj(c.comprehension, 'comprehension')) {
    const k = c.comprehension;
    known(k, 'comprehension', ['required', 'title', 'intro', 'questions']);
    if (typeof k.required !== 'boolean') bad('comprehension.required', 'must be true or false (true: a wrong answer is explained and asked again until right; false: explained once, then the study goes on)');
    str(k.title, 'comprehension.title');
    str(k.intro, 'comprehension.intro', { optional: true });
    if (!Array.isArray(k.questions) || k.questions.length === 0) bad('comprehension.questions', 'must be a non-empty list of {id, text, options, correct, explanation}');
    else {
      const seen = new Set();
      k.questions.forEach((q, i) => {
        const f = `comprehension.questions[${i}]`;
        if (!obj(q, f)) return;
        known(q, f, ['id', 'text', 'options', 'correct', 'explanation']);
        if (typeof q.id !== 'string' || !/^[A-Za-z0-9_.-]{1,64}$/.test(q.id)) bad(`${f}.id`, 'must be 1 to 64 characters of A-Z a-z 0-9 _ . -');
        else if (seen.has(q.id)) bad(`${f}.id`, `duplicate id "${q.id}"`);
        seen.add(q.id);
        str(q.text, `${f}.text`);
        str(q.explanation, `${f}.explanation`);
        if (!Array.isArray(q.options) || q.options.length < 2) { bad(`${f}.options`, 'must list at least 2 options {value, label}'); return; }
        const values = new Set();
        q.options.forEach((o, j) => {
          str(o?.value, `${f}.options[${j}].value`); str(o?.label, `${f}.options[${j}].label`); known(o, `${f}.options[${j}]`, ['value', 'label']);
          if (values.has(o?.value)) bad(`${f}.options[${j}].value`, `duplicate value "${o.value}"`);
          values.add(o?.value);
        });
        if (!values.has(q.correct)) bad(`${f}.correct`, `must be the value of one of the options (${[...values].join(', ')})`);
      });
    }
  }
  if (obj(c.summary, 'summary')) {
    known(c.summary, 'summary', ['title', 'paragraphs', 'practice_title', 'practice_paragraphs', 'show_score']);
    if (c.summary.show_score !== undefined && typeof c.summary.show_score !== 'boolean') bad('summary.show_score', `must be true or false (true, the default: a mission's results screen shows the team's score; false: no score, as in the paper, whose participants were told only their dual goal), got ${JSON.stringify(c.summary.show_score)}`);
    str(c.summary.title, 'summary.title'); texts(c.summary.paragraphs, 'summary.paragraphs');
    str(c.summary.practice_title, 'summary.practice_title'); texts(c.summary.practice_paragraphs, 'summary.practice_paragraphs');
  }
  if (obj(c.mission_break, 'mission_break')) {
    known(c.mission_break, 'mission_break', ['max_s', 'title', 'paragraphs']);
    num(c.mission_break.max_s, 'mission_break.max_s', 0, 3600, { integer: true });
    str(c.mission_break.title, 'mission_break.title'); texts(c.mission_break.paragraphs, 'mission_break.paragraphs');
  }
  // Placeholders: only the briefing's numbers and the screen's own values are filled.
  if (briefing !== null) {
    const check = (v, field, kind) => {
      if (typeof v !== 'string') return;
      const allowed = new Set([...Object.keys(briefing), ...PLACEHOLDERS[kind]]);
      for (const [, name] of v.matchAll(/\{(\w+)\}/g)) {
        if (kind === 'summary_no_score' && name === 'performance') bad(field, 'uses {performance}, the team\'s score, which summary.show_score: false does not show; leave it out, or set summary.show_score to true');
        else if (!allowed.has(name)) bad(field, `unknown placeholder {${name}}; this text may use ${[...allowed].map((a) => `{${a}}`).join(' ')}`);
      }
    };
    const each = (list, field, kind) => { if (Array.isArray(list)) list.forEach((p, i) => check(p, `${field}[${i}]`, kind)); };
    check(c.instructions?.title, 'instructions.title', 'instructions');
    each(c.instructions?.paragraphs, 'instructions.paragraphs', 'instructions');
    check(c.preference?.title, 'preference.title', 'preference');
    check(c.preference?.prompt, 'preference.prompt', 'preference');
    const k = isObj(c.comprehension) ? c.comprehension : {};
    check(k.title, 'comprehension.title', 'comprehension');
    check(k.intro, 'comprehension.intro', 'comprehension');
    if (Array.isArray(k.questions)) {
      k.questions.forEach((q, i) => {
        const f = `comprehension.questions[${i}]`;
        check(q?.text, `${f}.text`, 'comprehension');
        check(q?.explanation, `${f}.explanation`, 'comprehension');
        if (Array.isArray(q?.options)) q.options.forEach((o, j) => check(o?.label, `${f}.options[${j}].label`, 'comprehension'));
      });
    }
    const summaryKind = c.summary?.show_score === false ? 'summary_no_score' : 'summary';
    check(c.summary?.title, 'summary.title', summaryKind);
    each(c.summary?.paragraphs, 'summary.paragraphs', summaryKind);
    check(c.summary?.practice_title, 'summary.practice_title', 'practice_summary');
    each(c.summary?.practice_paragraphs, 'summary.practice_paragraphs', 'practice_summary');
    check(c.mission_break?.title, 'mission_break.title', 'mission_break');
    each(c.mission_break?.paragraphs, 'mission_break.paragraphs', 'mission_break');
  }
  if (obj(c.debrief, 'debrief')) { str(c.debrief.title, 'debrief.title'); texts(c.debrief.paragraphs, 'debrief.paragraphs'); known(c.debrief, 'debrief', ['title', 'paragraphs']); }
  return problems;
}

/**
 * `completion.redirect_url`: an http(s) URL with `{name}` placeholders, or one that starts with
 * a placeholder (the platform's own link back, handed over in the page's address: REDCap's
 * survey link), which needs `redirect_origin`, the only origin that link may point to
 * (params.js buildRedirect checks the link against it).
 */
function redirect(completion, url, origin, bad) {
  const { redirect_url: template, redirect_origin: at } = completion;
  const leads = typeof template === 'string' && /^\{(?!code\})\w+\}/.test(template);
  if (!leads) url(template, 'completion.redirect_url');
  if (leads && (at === undefined || at === null || at === '')) {
    bad('completion.redirect_origin', `is required when completion.redirect_url starts with a placeholder (${template.split('}')[0]}}): the origin the platform's link back must be at, like https://redcap.example.edu`);
  } else if (at !== undefined && at !== null && at !== '') {
    if (!leads) bad('completion.redirect_origin', 'applies only to a completion.redirect_url that starts with a placeholder (the platform\'s link back); leave it out');
    else origin(at, 'completion.redirect_origin');
  }
}

/** Platforms that pay per completion: their participants need a code or a redirect back. */
export const PAID_PLATFORMS = { prolific: 'Prolific', mturk: 'Mechanical Turk', sona: 'SONA' };
/** The marker the shipped consent template carries until the approved text replaces it. */
const TEMPLATE_MARK = /\bTEMPLATE\b|\breplace (?:this|with)\b/i;

/**
 * What makes a valid config unfit to go live, for the participant about to start
 * (`platform`: `identify()`'s, from the URL): a consent or contact that still holds the
 * template's placeholder, and a paid platform's participant with no way to get paid (no code
 * from the endpoint or the config, and no redirect back). The page refuses to start on these,
 * or under `allow_simulation` (a pilot) shows them to the researcher as warnings.
 * Returns `{field, reason}` problems.
 */
export function readinessProblems(c, { platform, endpointGivesCode }) {
  const problems = [];
  const consent = c.consent ?? {};
  [consent.title, ...(consent.paragraphs ?? [])].forEach((t, i) => {
    if (typeof t === 'string' && TEMPLATE_MARK.test(t)) {
      problems.push({ field: i === 0 ? 'consent.title' : `consent.paragraphs[${i - 1}]`, reason: 'still holds the template\'s placeholder: replace it with the consent text your ethics board approved' });
    }
  });
  if (typeof c.researcher_contact === 'string' && TEMPLATE_MARK.test(c.researcher_contact)) {
    problems.push({ field: 'researcher_contact', reason: 'still holds the template\'s placeholder: give an address participants can write to' });
  }
  const name = Object.hasOwn(PAID_PLATFORMS, platform) ? PAID_PLATFORMS[platform] : undefined;
  if (name && !c.completion?.redirect_url && !c.completion?.code && !endpointGivesCode) {
    problems.push({ field: 'completion', reason: `this participant comes from ${name}, but the study gives no completion code and no redirect back: set completion.redirect_url (or completion.code), or use the collector endpoint, whose study file holds the code` });
  }
  return problems;
}

/** An item with its questionnaire's shared `scale` applied, and the type defaulted. */
export function resolveItem(q, raw) {
  const it = { ...(q.scale ?? {}), ...raw };
  it.type = it.type ?? 'likert';
  it.required = it.required ?? true;
  if (it.type === 'likert') { it.min = 1; it.max = it.labels.length; }
  return it;
}

/** Keys the page itself answers to (buttons, dialogs, forms): no choice key may be one of them. */
const PAGE_KEYS = ['Enter', ' ', 'Space', 'Spacebar', 'Tab', 'Escape', 'Esc'];

/**
 * The study's language: `locale` (BCP 47), `strings` (overrides of the catalogue's keys, each
 * with only the placeholders of its English text) and `choice_keys` (`{use, without}`: a letter,
 * a digit or an arrow key each, different from each other and from the keys the page uses).
 */
function language(c, bad) {
  if (c.locale !== undefined) {
    try {
      if (typeof c.locale !== 'string' || c.locale === '') throw new RangeError('not text');
      Intl.getCanonicalLocales(c.locale);
    } catch {
      bad('locale', `must be a BCP 47 language tag such as "en", "de-DE" or "ar", got ${JSON.stringify(c.locale)}`);
    }
  }
  if (c.strings !== undefined) {
    if (c.strings === null || typeof c.strings !== 'object' || Array.isArray(c.strings)) bad('strings', 'must be an object of key: text (the keys are listed in docs/study.md)');
    else {
      for (const [k, v] of Object.entries(c.strings)) {
        const field = `strings.${k}`;
        if (!Object.hasOwn(STRINGS, k)) { bad(field, 'unknown field (not a key of the interface strings; docs/study.md lists them)'); continue; }
        if (typeof v !== 'string' || v.trim() === '') { bad(field, 'must be text, not empty'); continue; }
        const allowed = placeholdersOf(STRINGS[k]);
        for (const name of placeholdersOf(v)) {
          if (!allowed.includes(name)) bad(field, `unknown placeholder {${name}}; this text may use ${allowed.length ? allowed.map((a) => `{${a}}`).join(' ') : 'none'}`);
        }
      }
    }
  }
  if (c.choice_keys !== undefined) {
    const k = c.choice_keys;
    if (k === null || typeof k !== 'object' || Array.isArray(k)) { bad('choice_keys', 'must be an object {use, without} (default {"use": "U", "without": "N"})'); return; }
    for (const name of Object.keys(k)) if (!Object.hasOwn(DEFAULT_CHOICE_KEYS, name)) bad(`choice_keys.${name}`, 'unknown field');
    const keys = { ...DEFAULT_CHOICE_KEYS, ...k };
    for (const [name, key] of Object.entries(keys)) {
      const field = `choice_keys.${name}`;
      if (typeof key === 'string' && PAGE_KEYS.includes(key)) bad(field, `"${key}" is used by the page itself (Enter, Space, Tab and Escape work its buttons and dialogs)`);
      else if (typeof key !== 'string' || !(/^[\p{L}\p{N}]$/u.test(key) || Object.hasOwn(NAMED_KEYS, key))) {
        bad(field, `must be one letter or digit, or one of ${Object.keys(NAMED_KEYS).join(', ')}, got ${JSON.stringify(key)}`);
      }
    }
    if (typeof keys.use === 'string' && typeof keys.without === 'string' && keys.use.toLowerCase() === keys.without.toLowerCase()) {
      bad('choice_keys.without', `is the same key as choice_keys.use ("${keys.use}"): each choice needs its own key`);
    }
  }
}

/** The `{name}` placeholders of a text. */
function placeholdersOf(text) {
  return [...String(text).matchAll(/\{(\w+)\}/g)].map((m) => m[1]);
}

/**
 * The catalogue's keys a study in another language leaves out (they are shown in English): a
 * list of `{field, reason}` warnings for the researcher, empty for an English study.
 */
export function missingStrings(c) {
  const locale = typeof c.locale === 'string' ? c.locale : 'en';
  if (/^en\b/i.test(locale)) return [];
  const given = c.strings !== null && typeof c.strings === 'object' ? c.strings : {};
  return Object.keys(STRINGS).filter((k) => !Object.hasOwn(given, k))
    .map((k) => ({ field: `strings.${k}`, reason: `missing for locale ${locale}: shown in English ("${STRINGS[k]}")` }));
}
