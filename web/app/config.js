// The study config: loading, validation (a list of {field, reason} for the researcher) and its
// hash. Every text, timing, count and choice of the study lives in the config
// (web/studies/default.json; docs/study.md documents each field).

export const INSTRUMENTS = ['demographics', 'propensity_to_trust', 'personality', 'decision_style',
  'muir_trust', 'reliance_intentions', 'nasa_tlx', 'custom'];
const PER_MISSION = ['muir_trust', 'reliance_intentions', 'nasa_tlx', 'custom'];
const ITEM_TYPES = ['slider', 'likert', 'choice', 'number', 'text'];
const ENDPOINTS = ['collector', 'datapipe', 'jatos', 'postmessage', 'download'];

/** The keys each config object may hold; any other is reported as an unknown field. */
const TOP_KEYS = ['schema_version', 'study_id', 'title', 'researcher_contact', 'min_screen', 'endpoint', 'saving',
  'completion', 'consent', 'demographics', 'pre_questionnaires', 'instructions', 'practice', 'mission', 'conditions',
  'agent', 'preference', 'trust_rating', 'post_mission_questionnaires', 'debrief', 'allow_speed', 'allow_simulation',
  'questionnaire_page_size'];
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
const ORIGIN = /^https?:\/\/[A-Za-z0-9.-]+(?::\d{1,5})?$/;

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
 * Checks a parsed config; returns a list of problems `{field, reason}` (empty when valid).
 * Fields are dotted paths into the config (`mission.num_sites`, `pre_questionnaires[1].items[3].id`).
 * `wasm` is the loaded module's `{Study, design}`: the missions, the practice and the agent are
 * checked by the Rust study itself (trustaware::study::StudyMissions, which plays them), and
 * the strategy names come from it.
 */
export function validateConfig(c, { Study, design }) {
  const STRATEGIES = design.strategies;
  const problems = [];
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

  if (!isObj(c)) { bad('(file)', 'must be a JSON object'); return problems; }
  known(c, '', TOP_KEYS);
  if (c.allow_simulation !== undefined && typeof c.allow_simulation !== 'boolean') bad('allow_simulation', 'must be true or false (true lets ?simulate=1 run the simulated participant, for piloting; leave it out for a real study)');
  if (c.allow_speed !== undefined && typeof c.allow_speed !== 'boolean') bad('allow_speed', 'must be true or false (true lets ?speed= apply without ?simulate=1, for piloting)');
  num(c.schema_version, 'schema_version', 1, 1, { integer: true });
  if (typeof c.study_id !== 'string' || !/^[A-Za-z0-9._-]{1,128}$/.test(c.study_id)) {
    bad('study_id', 'must be 1 to 128 characters of A-Z a-z 0-9 . _ -');
  }
  str(c.title, 'title');
  if (c.min_screen !== undefined && c.min_screen !== null && obj(c.min_screen, 'min_screen')) {
    num(c.min_screen.width, 'min_screen.width', 0, 10000, { integer: true });
    num(c.min_screen.height, 'min_screen.height', 0, 10000, { integer: true });
    str(c.min_screen.message, 'min_screen.message');
    known(c.min_screen, 'min_screen', ['width', 'height', 'message']);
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
    url(c.completion.redirect_url, 'completion.redirect_url');
    num(c.completion.redirect_delay_s, 'completion.redirect_delay_s', 0, 600, { optional: true });
    if (c.completion.parent_origin !== undefined && c.completion.parent_origin !== null && c.completion.parent_origin !== '') origin(c.completion.parent_origin, 'completion.parent_origin');
    known(c.completion, 'completion', ['code', 'redirect_url', 'redirect_delay_s', 'parent_origin']);
  }
  if (obj(c.consent, 'consent')) {
    known(c.consent, 'consent', ['title', 'paragraphs', 'agree_label', 'decline_label', 'declined_title', 'declined_message', 'decline_redirect_url']);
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
  if (isObj(c.mission) && isObj(c.practice) && isObj(c.agent)) {
    try {
      new Study({ mission: c.mission, practice: c.practice, agent: c.agent }).free();
    } catch (e) {
      bad(e.field || '(missions)', e.reason ?? e.message);
    }
  } else {
    for (const k of ['mission', 'practice', 'agent']) obj(c[k], k);
  }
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
  if (obj(c.trust_rating, 'trust_rating')) {
    for (const k of ['initial_prompt', 'prompt', 'left_label', 'right_label']) str(c.trust_rating[k], `trust_rating.${k}`);
    known(c.trust_rating, 'trust_rating', ['initial_prompt', 'prompt', 'left_label', 'right_label']);
  }
  if (obj(c.debrief, 'debrief')) { str(c.debrief.title, 'debrief.title'); texts(c.debrief.paragraphs, 'debrief.paragraphs'); known(c.debrief, 'debrief', ['title', 'paragraphs']); }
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

/** `{name}` placeholders in config text filled from `values` (unknown ones left as they are). */
export function fill(text, values) {
  return String(text).replace(/\{(\w+)\}/g, (m, k) => (k in values ? String(values[k]) : m));
}
