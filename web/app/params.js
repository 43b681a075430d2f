// URL parameters: the platform's ids (recorded as they appear), the participant's identity,
// the completion redirect back to the platform, and the page's own switches (?study=,
// ?simulate=1, &speed=N), checked before use. The platforms' parameters are in docs/study.md
// ("Platforms and embedding") and, for the survey platforms, docs/embedding.md.

/**
 * The URL parameters recorded as the platform's ids: the recruitment platforms' own names, and
 * the names docs/embedding.md has each survey platform send (LimeSurvey's `{TOKEN}` /
 * `{SAVEDID}`, SoSci Survey's `%caseToken%` / `%reference%`, REDCap's `[record-name]`).
 */
export const PLATFORM_PARAMS = ['PROLIFIC_PID', 'STUDY_ID', 'SESSION_ID', 'workerId', 'assignmentId',
  'hitId', 'turkSubmitTo', 'sona_id', 'participant', 'pid',
  'ls_token', 'ls_savedid', 'ls_sid', 'sosci_case', 'sosci_ref', 'redcap_record', 'redcap_project'];

/** The longest platform id the page accepts (the collector's limit, trustaware::record::MAX_ID_LEN). */
export const MAX_PLATFORM_ID = 256;

/**
 * Which platform id names the participant, in order: the first present wins. A survey
 * platform's own id comes before the generic `participant` / `pid`.
 */
const IDENTITY = [['PROLIFIC_PID', 'prolific'], ['workerId', 'mturk'], ['sona_id', 'sona'],
  ['ls_token', 'limesurvey'], ['ls_savedid', 'limesurvey'], ['sosci_case', 'sosci'], ['redcap_record', 'redcap'],
  ['participant', 'lab'], ['pid', 'lab']];

/** Every platform a participant can come from (`participant.platform`), `anonymous` last. */
export const PLATFORMS = [...new Set([...IDENTITY.map(([, platform]) => platform), 'anonymous'])];

/** Everything the page reads from its URL. */
export function parseParams(search) {
  const q = new URLSearchParams(search);
  const platformIds = {};
  const platformProblems = [];
  for (const name of PLATFORM_PARAMS) {
    const v = q.get(name);
    if (v === null || v === '') continue;
    const problem = platformIdProblem(name, v);
    if (problem) platformProblems.push(problem); else platformIds[name] = v;
  }
  const speedRaw = Number(q.get('speed') ?? '1');
  const study = studyPath(q.get('study'));
  return {
    platformIds,
    platformProblems,
    all: Object.fromEntries(q.entries()),
    // What the URL asks for; resolveSimulate decides whether it applies.
    simulate: q.get('simulate') === '1',
    // What the URL asks for; resolveSpeed decides whether it applies.
    speedRequested: q.has('speed') ? q.get('speed').slice(0, 32) : null,
    speedValue: Number.isFinite(speedRaw) && speedRaw >= 0.001 && speedRaw <= 1e6 ? speedRaw : 1,
    studyUrl: study.url,
    studyProblem: study.problem,
    simSeed: q.has('sim_seed') ? Number(q.get('sim_seed')) : null,
    // The simulated person's trust memory between missions (checked by the wasm SimulatedHuman).
    simMemory: q.has('sim_memory') ? Number(q.get('sim_memory')) : null,
  };
}

/**
 * A platform id the page refuses (`{field, reason}`), or null: longer than
 * [`MAX_PLATFORM_ID`] characters, or holding a control character (a link built wrong, or
 * made to break the data). Never cut to fit: a cut id would be another participant's.
 */
export function platformIdProblem(name, value) {
  const n = [...value].length;
  if (n > MAX_PLATFORM_ID) return { field: name, reason: `the ${name} URL parameter is ${n} characters long; a platform id may have at most ${MAX_PLATFORM_ID}` };
  if (/[\u0000-\u001f\u007f-\u009f]/.test(value)) return { field: name, reason: `the ${name} URL parameter holds a control character (a line break, a tab, ...); a platform id may not` };
  return null;
}

export const DEFAULT_STUDY = 'studies/default.json';

/**
 * `?study=`: only a relative path under `studies/` (segments of `A-Z a-z 0-9 . _ -`, none
 * starting with a dot; so no scheme, no `//`, no `..`, no `%`-escapes), so a link cannot make
 * the page run a config from another site or outside the study folder.
 * Returns `{url, problem}`; `problem` (for the config-error list) when it is refused.
 */
export function studyPath(raw) {
  if (raw === null || raw === undefined || raw === '') return { url: DEFAULT_STUDY, problem: null };
  const segment = '[A-Za-z0-9_-][A-Za-z0-9._-]{0,127}';
  if (raw.length <= 512 && new RegExp(`^studies/(?:${segment}/)*${segment}$`).test(raw)) return { url: raw, problem: null };
  return {
    url: null,
    problem: { field: 'study', reason: 'the ?study= URL parameter must be a relative path under studies/ (like studies/mine.json): no scheme, no //, no .., no % escapes' },
  };
}

/**
 * Whether the simulated participant runs: `?simulate=1` applies only when the study config
 * allows it (`allow_simulation: true`, a pilot setting, off by default); on a deployed study it
 * is ignored (`ignored`), so nobody can let the page finish the study for them. The collector
 * also gives a simulated session no live code and does not count it for the balance.
 */
export function resolveSimulate(params, config) {
  if (!params.simulate) return { simulate: false, ignored: null };
  if (config?.allow_simulation === true) return { simulate: true, ignored: null };
  return { simulate: false, ignored: '1' };
}

/**
 * The speed the page runs at: `?speed=N` applies only with `?simulate=1` (once
 * resolveSimulate let it apply: pass its result as `params.simulate`) or when the study config
 * allows it (`allow_speed: true`, for piloting); a real participant's link with a
 * speed is run at 1 and the ignored value recorded (`ignored`).
 */
export function resolveSpeed(params, config) {
  if (params.speedRequested === null) return { speed: 1, ignored: null };
  if (params.simulate || config?.allow_speed === true) return { speed: params.speedValue, ignored: null };
  return { speed: 1, ignored: params.speedRequested };
}

/**
 * The participant: `{platform, id}` from the platform's ids, or an anonymous id kept in the
 * browser (`makeId` is called once per browser and study).
 */
export function identify(platformIds, storedAnonId, makeId) {
  const found = IDENTITY.find(([name]) => platformIds[name]);
  if (found) return { platform: found[1], id: platformIds[found[0]] };
  return { platform: 'anonymous', id: storedAnonId || makeId() };
}

/**
 * The completion redirect: `template` (`completion.redirect_url`) with `{name}` replaced by the
 * URL-encoded value of a URL parameter or `code`. A template that starts with a placeholder
 * (`{redcap_return}&code={code}`) starts with a link the platform handed over (REDCap pipes a
 * participant's own survey link): that value is taken whole, and only when it is an http(s) URL
 * at `origin` (`completion.redirect_origin`), so a link cannot send the participant and the
 * code to another site. Refused (see redirectProblem), the redirect is '' and the completion
 * screen shows the code.
 */
export function buildRedirect(template, params, code, origin) {
  if (!template) return '';
  const { base, rest, problem } = handedBack(template, params, origin);
  if (problem) return '';
  const values = { ...params, code: code ?? '' };
  return base + rest.replace(/\{(\w+)\}/g, (m, k) => (k in values ? encodeURIComponent(values[k]) : ''));
}

/** Why buildRedirect refuses this page's redirect (`{field, reason}`), or null. */
export function redirectProblem(template, params, origin) {
  return template ? handedBack(template, params, origin).problem : null;
}

/** A template's handed-over start (`base`, '' when it has none), the rest, or the problem. */
function handedBack(template, params, origin) {
  const lead = /^\{(\w+)\}/.exec(template);
  if (!lead || lead[1] === 'code') return { base: '', rest: template, problem: null };
  const name = lead[1];
  const refuse = (reason) => ({ base: '', rest: '', problem: { field: 'completion.redirect_url', reason } });
  const value = params[name];
  if (!value) return refuse(`starts with {${name}}, but the page's address has no ${name} parameter (the platform's link back)`);
  let url;
  try { url = new URL(value); } catch { return refuse(`{${name}} must be an http(s) URL, got ${JSON.stringify(value.slice(0, 80))}`); }
  if (!/^https?:$/.test(url.protocol) || url.origin !== origin) {
    return refuse(`{${name}} must be a link at ${origin} (completion.redirect_origin), got one at ${url.origin}`);
  }
  return { base: value, rest: template.slice(lead[0].length), problem: null };
}
