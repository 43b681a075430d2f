// The simulation page's "Plan a study" view: a power analysis of a study config (`trustaware
// power`, docs/planning.md) run in the page's workers (runner.js's runPower). The core decides
// everything: the grid syntax, the checks, the seeds, the tests, the merged counts, the CSV
// and SVG (the analysis module's PowerPlan); this module reads the form and the URL, and renders
// the core's estimate as tables. Its design check panel runs `trustaware check` the same way
// (runner.js's runCheck, the analysis module's CheckPlan) and shows the core's report: its text
// lines and its warnings, as the core words them.
import { checkDefaults, powerDefaults, strategies } from '../pkg-analysis/analysis.js';
import { runCheck, runPower, Cancelled } from './runner.js';
import { download, formatSeconds, markView } from './view.js';

const $ = (id) => document.getElementById(id);

/** The design check's own settings (the rest are the power form's), `check_` in the URL. */
const CHECK_TEXT = ['grid'];
const CHECK_NUMBER = ['participants', 'replications', 'target', 'seed'];
const CHECK_KEYS = [...CHECK_TEXT, ...CHECK_NUMBER];

/** The form's starting values: the default study, as designed, with the CLI's defaults (`trustaware power --help` and `trustaware check --help`, from the core). */
export const planDefaults = () => {
  const c = checkDefaults();
  return { study: 'default', ...powerDefaults(), null: '', check: Object.fromEntries(CHECK_KEYS.map((k) => [k, c[k]])) };
};
const TEXT = ['participants', 'targets', 'health_weight'];
const NUMBER = ['replications', 'alpha', 'seed', 'preference_noise', 'trust_memory'];
const KEYS = ['study', ...TEXT, ...NUMBER, 'null'];

let running = null;
let finished = null; // { plan, settings }
let checking = null;

/** Settings from a query string (`?view=plan&participants=...&check_grid=...`), the defaults for the rest. */
export function planFromQuery(search) {
  const q = new URLSearchParams(search);
  const s = planDefaults();
  for (const k of KEYS) if (q.has(k)) s[k] = NUMBER.includes(k) ? Number(q.get(k)) : q.get(k);
  for (const k of CHECK_KEYS) if (q.has(`check_${k}`)) s.check[k] = CHECK_NUMBER.includes(k) ? Number(q.get(`check_${k}`)) : q.get(`check_${k}`);
  return s;
}

/** The query string of `s` (a file's config cannot travel in a link: `study=file` says so). */
export function planQuery(s) {
  const q = new URLSearchParams({ view: 'plan' });
  for (const k of KEYS) q.set(k, String(s[k]));
  for (const k of CHECK_KEYS) q.set(`check_${k}`, String(s.check[k]));
  return q.toString();
}

/** The CheckPlan options of settings `s`: the check's own, with the study's alpha and health weight. */
function checkOptions(s) {
  return {
    participants: s.check.participants, grid: s.check.grid, replications: s.check.replications,
    alpha: s.alpha, target: s.check.target, seed: s.check.seed, health_weight: s.health_weight,
    trust_memory: s.trust_memory,
  };
}

/** The same check as a command line. */
function checkCommand(s) {
  const study = s.study === 'file' ? 'YOUR-STUDY.json' : `web/studies/${s.study}.json`;
  return `trustaware check --study ${study} --participants ${s.check.participants} --grid ${s.check.grid} `
    + `--replications ${s.check.replications} --alpha ${s.alpha} --target ${s.check.target} --seed ${s.check.seed} `
    + `--health-weight ${s.health_weight} --trust-memory ${s.trust_memory}`;
}

/** The PowerPlan options of settings `s`. */
function options(s) {
  return {
    participants: s.participants, replications: s.replications, alpha: s.alpha,
    targets: s.targets.split(',').map((t) => Number(t.trim())), seed: s.seed,
    health_weight: s.health_weight, preference_noise: s.preference_noise, trust_memory: s.trust_memory,
    null: s.null || null,
  };
}

/** The same analysis as a command line. */
function cliCommand(s) {
  const study = s.study === 'file' ? 'YOUR-STUDY.json' : `web/studies/${s.study}.json`;
  const flags = [`--study ${study}`, `--participants ${s.participants}`, `--replications ${s.replications}`,
    `--alpha ${s.alpha}`, `--target ${s.targets}`, `--seed ${s.seed}`, `--health-weight ${s.health_weight}`,
    `--preference-noise ${s.preference_noise}`, `--trust-memory ${s.trust_memory}`];
  if (s.null) flags.push(`--null ${s.null}`);
  return `trustaware power ${flags.join(' ')} --format csv`;
}

function fill(s) {
  $('plan-study').value = s.study;
  $('plan-file').disabled = s.study !== 'file';
  for (const k of [...TEXT, ...NUMBER, 'null']) $(`plan-${k}`).value = String(s[k]);
  for (const k of CHECK_KEYS) $(`check-${k}`).value = String(s.check[k]);
}

function read() {
  const s = { study: $('plan-study').value, null: $('plan-null').value };
  for (const k of TEXT) s[k] = $(`plan-${k}`).value.trim();
  for (const k of NUMBER) s[k] = $(`plan-${k}`).value.trim() === '' ? NaN : Number($(`plan-${k}`).value);
  s.check = {};
  for (const k of CHECK_TEXT) s.check[k] = $(`check-${k}`).value.trim();
  for (const k of CHECK_NUMBER) s.check[k] = $(`check-${k}`).value.trim() === '' ? NaN : Number($(`check-${k}`).value);
  return s;
}

function sync() {
  const s = read();
  $('plan-file').disabled = s.study !== 'file';
  history.replaceState(null, '', `?${planQuery(s)}`);
  $('plan-cli').textContent = cliCommand(s);
  $('check-cli').textContent = checkCommand(s);
  const share = new URL(location.href);
  share.search = `${planQuery(s)}&run=1`;
  $('plan-share').href = share.toString();
  return s;
}

function setStatus(state, message) {
  $('plan-status').dataset.state = state;
  $('plan-status').textContent = message;
}

function setRunning(on) {
  $('plan-run').disabled = on;
  $('plan-cancel').disabled = !on;
  $('plan-form').setAttribute('aria-busy', String(on));
}

function showError(field, message) {
  for (const el of $('plan-form').querySelectorAll('[aria-invalid="true"]')) el.removeAttribute('aria-invalid');
  $('plan-error').textContent = message ?? '';
  const input = field && $(`plan-${field.split('.')[0] === 'study' ? 'study' : field}`);
  if (input && message) {
    input.setAttribute('aria-invalid', 'true');
    input.focus();
  }
}

function showProgress(p) {
  $('plan-progress').max = p.total;
  $('plan-progress').value = p.done;
  const left = Number.isFinite(p.remainingMs) ? `, about ${formatSeconds(p.remainingMs)} left` : '';
  setStatus('running', `Running ${p.total} replications on ${p.workers} worker${p.workers === 1 ? '' : 's'}: ${Math.floor((100 * p.done) / p.total)}%${left}.`);
}

async function studyText(s) {
  if (s.study !== 'file') {
    const r = await fetch(`studies/${s.study}.json`);
    if (!r.ok) throw new Error(`could not load studies/${s.study}.json: HTTP ${r.status}`);
    return r.text();
  }
  const file = $('plan-file').files?.[0];
  if (!file) throw Object.assign(new Error('choose a study config file'), { field: 'file' });
  return file.text();
}

/** One line per hypothesis: its verdict, as the core words it (the smallest N per target, "not
 * reached by N = ...", "the simulated effect runs the other way" or "not simulated"). */
function showHypotheses(estimate) {
  const list = $('plan-hypotheses');
  list.replaceChildren();
  for (const h of estimate.hypotheses) {
    const li = document.createElement('li');
    li.dataset.hypothesis = h.hypothesis;
    li.dataset.state = h.test == null ? 'not-simulated' : h.in_direction ? 'in-direction' : 'other-way';
    const name = document.createElement('strong');
    name.textContent = h.hypothesis;
    li.append(name, `: ${h.verdict}`);
    list.append(li);
  }
}

/** One table per measure: power +- its Monte Carlo SE per N and test (a hypothesis' pair: in
 * its direction, the sign errors in brackets), then the smallest N. */
function showTables(estimate) {
  const box = $('plan-tables');
  box.replaceChildren();
  for (const m of estimate.measures) {
    const table = document.createElement('table');
    table.className = 'power';
    table.dataset.measure = m.measure;
    table.createCaption().textContent = m.label;
    const head = table.createTHead().insertRow();
    for (const t of [{ test: 'N' }, ...m.tests]) {
      const th = document.createElement('th');
      th.scope = 'col';
      th.textContent = t.test;
      if (t.hypothesis) th.title = t.hypothesis;
      head.append(th);
    }
    const body = table.createTBody();
    estimate.participants.forEach((n, i) => {
      const row = body.insertRow();
      const th = document.createElement('th');
      th.scope = 'row';
      th.textContent = String(n);
      row.append(th);
      for (const t of m.tests) {
        const p = t.power[i];
        row.insertCell().textContent = `${p.power.toFixed(3)} ± ${p.mc_se.toFixed(3)}${t.hypothesis ? ` [${p.sign_errors.toFixed(3)}]` : ''}`;
      }
    });
    for (const [k, target] of m.tests[0].smallest_n.map((x) => x.target).entries()) {
      const row = body.insertRow();
      const th = document.createElement('th');
      th.scope = 'row';
      th.textContent = `N for ${Math.round(100 * target)}%`;
      row.append(th);
      for (const t of m.tests) row.insertCell().textContent = t.smallest_n[k].participants == null ? 'not reached' : String(t.smallest_n[k].participants);
    }
    box.append(table);
  }
}

async function run() {
  if (running) return;
  const s = sync();
  showError(null, null);
  $('plan-results').hidden = true;
  finished?.plan.free();
  finished = null;
  setRunning(true);
  setStatus('running', 'Starting the workers…');
  const started = performance.now();
  try {
    running = runPower(await studyText(s), options(s), { onProgress: showProgress });
    const workers = running.size;
    const plan = await running.done;
    finished = { plan, settings: s };
    $('plan-progress').value = $('plan-progress').max;
    const elapsed = performance.now() - started;
    $('plan-status').dataset.elapsedMs = String(Math.round(elapsed));
    setStatus('done', `Done: ${plan.replications} replications of ${plan.participants.length} designs in ${formatSeconds(elapsed)} on ${workers} worker${workers === 1 ? '' : 's'}.`);
    $('plan-curves').innerHTML = plan.svg();
    const estimate = plan.estimate();
    showHypotheses(estimate);
    showTables(estimate);
    $('plan-results').hidden = false;
  } catch (e) {
    if (e instanceof Cancelled) setStatus('cancelled', 'Cancelled; the workers were stopped.');
    else if (e.field !== undefined && running === null) { showError(e.field, e.message); setStatus('idle', 'Ready.'); }
    else setStatus('error', `The power analysis failed: ${e.message}`);
  } finally {
    running = null;
    setRunning(false);
  }
}

function setCheckStatus(state, message) {
  $('check-status').dataset.state = state;
  $('check-status').textContent = message;
}

function setChecking(on) {
  $('check-run').disabled = on;
  $('check-cancel').disabled = !on;
  $('check-form').setAttribute('aria-busy', String(on));
}

/** A bad setting of the check: its input marked (the check's own, or the power form's it shares). */
function showCheckError(field, message) {
  for (const el of document.querySelectorAll('#check-form [aria-invalid="true"], #plan-form [aria-invalid="true"]')) el.removeAttribute('aria-invalid');
  $('check-error').textContent = message ?? '';
  if (!field || !message) return;
  const top = field.split('.')[0].replace(/\[.*$/, '');
  const id = top === 'study' || top === 'file' ? 'plan-study' : CHECK_KEYS.includes(top) ? `check-${top}` : `plan-${top}`;
  const input = $(id);
  if (input) {
    input.setAttribute('aria-invalid', 'true');
    input.focus();
  }
}

/** The core's check: its warnings as a list (field and sentence), its text lines as they are. */
function showCheck(check, text) {
  const list = $('check-warnings');
  list.replaceChildren();
  for (const w of check.warnings) {
    const li = document.createElement('li');
    li.dataset.field = w.field;
    const code = document.createElement('code');
    code.textContent = w.field;
    li.append(code, `: ${w.message}`);
    list.append(li);
  }
  if (check.warnings.length === 0) list.append(Object.assign(document.createElement('li'), { textContent: 'None.' }));
  $('check-report').textContent = text.join('\n');
  $('check-results').hidden = false;
}

async function runDesignCheck() {
  if (checking) return;
  const s = sync();
  showCheckError(null, null);
  $('check-results').hidden = true;
  setChecking(true);
  setCheckStatus('running', 'Starting the workers…');
  const started = performance.now();
  let plan = null;
  try {
    const name = s.study === 'file' ? ($('plan-file').files?.[0]?.name ?? 'your study') : `studies/${s.study}.json`;
    checking = runCheck(await studyText(s), checkOptions(s), {
      onProgress: (p) => {
        $('check-progress').max = p.total;
        $('check-progress').value = p.done;
        const left = Number.isFinite(p.remainingMs) ? `, about ${formatSeconds(p.remainingMs)} left` : '';
        setCheckStatus('running', `Running ${p.total} simulated studies per N on ${p.workers} worker${p.workers === 1 ? '' : 's'}: ${Math.floor((100 * p.done) / p.total)}%${left}.`);
      },
    });
    const workers = checking.size;
    plan = await checking.done;
    setCheckStatus('running', 'Running the large pilot and writing the report…');
    await new Promise((resolve) => { setTimeout(resolve, 0); });
    const { check, text } = plan.report(name);
    showCheck(check, text);
    const elapsed = performance.now() - started;
    $('check-status').dataset.elapsedMs = String(Math.round(elapsed));
    setCheckStatus('done', `Done: ${check.replications} simulated studies per N in ${formatSeconds(elapsed)} on ${workers} worker${workers === 1 ? '' : 's'}; ${check.warnings.length} problem${check.warnings.length === 1 ? '' : 's'} found.`);
  } catch (e) {
    if (e instanceof Cancelled) setCheckStatus('cancelled', 'Cancelled; the workers were stopped.');
    else if (e.field !== undefined && checking === null) { showCheckError(e.field, e.message); setCheckStatus('idle', 'Ready.'); }
    else setCheckStatus('error', `The design check failed: ${e.message}`);
  } finally {
    plan?.free();
    checking = null;
    setChecking(false);
  }
}

/** Shows the view, its settings from the URL; runs at once with `run=1`. */
export function startPlan() {
  $('sweep-view').hidden = true;
  $('plan-view').hidden = false;
  markView('plan');
  const nul = $('plan-null');
  nul.append(new Option('the study as designed (each condition its strategy)', ''));
  for (const { name, label } of strategies()) nul.append(new Option(`null: ${label} in all three conditions`, name));
  const autoRun = new URLSearchParams(location.search).get('run') === '1';
  const autoCheck = new URLSearchParams(location.search).get('check') === '1';
  fill(planFromQuery(location.search));
  sync();
  setRunning(false);
  setStatus('idle', 'Ready.');
  setChecking(false);
  setCheckStatus('idle', 'Ready.');
  $('plan-form').addEventListener('input', () => sync());
  $('check-form').addEventListener('input', () => sync());
  $('check-form').addEventListener('submit', (e) => { e.preventDefault(); runDesignCheck(); });
  $('check-cancel').addEventListener('click', () => checking?.cancel());
  $('plan-form').addEventListener('submit', (e) => { e.preventDefault(); run(); });
  $('plan-cancel').addEventListener('click', () => running?.cancel());
  $('plan-csv').addEventListener('click', () => finished && download('trustaware-power.csv', 'text/csv', finished.plan.csv()));
  $('plan-svg').addEventListener('click', () => finished && download('trustaware-power.svg', 'image/svg+xml', finished.plan.svg()));
  if (autoRun) run();
  if (autoCheck) runDesignCheck();
}
