// URL parameters: the platform's ids (recorded as they appear), the participant's identity,
// and the page's own switches (?study=, ?simulate=1, &speed=N), checked before use.

export const PLATFORM_PARAMS = ['PROLIFIC_PID', 'STUDY_ID', 'SESSION_ID', 'workerId', 'assignmentId',
  'hitId', 'turkSubmitTo', 'sona_id', 'participant', 'pid'];

/** Everything the page reads from its URL. */
export function parseParams(search) {
  const q = new URLSearchParams(search);
  const platformIds = {};
  for (const name of PLATFORM_PARAMS) {
    const v = q.get(name);
    if (v !== null && v !== '') platformIds[name] = v.slice(0, 256);
  }
  const speedRaw = Number(q.get('speed') ?? '1');
  const study = studyPath(q.get('study'));
  return {
    platformIds,
    all: Object.fromEntries(q.entries()),
    // What the URL asks for; resolveSimulate decides whether it applies.
    simulate: q.get('simulate') === '1',
    // What the URL asks for; resolveSpeed decides whether it applies.
    speedRequested: q.has('speed') ? q.get('speed').slice(0, 32) : null,
    speedValue: Number.isFinite(speedRaw) && speedRaw >= 0.001 && speedRaw <= 1e6 ? speedRaw : 1,
    studyUrl: study.url,
    studyProblem: study.problem,
    simSeed: q.has('sim_seed') ? Number(q.get('sim_seed')) : null,
  };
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
  if (platformIds.PROLIFIC_PID) return { platform: 'prolific', id: platformIds.PROLIFIC_PID };
  if (platformIds.workerId) return { platform: 'mturk', id: platformIds.workerId };
  if (platformIds.sona_id) return { platform: 'sona', id: platformIds.sona_id };
  if (platformIds.participant) return { platform: 'lab', id: platformIds.participant };
  if (platformIds.pid) return { platform: 'lab', id: platformIds.pid };
  return { platform: 'anonymous', id: storedAnonId || makeId() };
}

/** A redirect URL with `{name}` replaced by the URL-encoded value of a URL parameter or `code`. */
export function buildRedirect(template, params, code) {
  if (!template) return '';
  const values = { ...params, code: code ?? '' };
  return template.replace(/\{(\w+)\}/g, (m, k) => (k in values ? encodeURIComponent(values[k]) : ''));
}
