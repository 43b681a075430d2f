// The page's DOM: every selector lives here. The controller (main.js) reads and writes settings,
// progress and figures through these functions and binds handlers with bindX.
import { PRESETS, GROUPS } from './settings.js';

const $ = (id) => document.getElementById(id);
const NUMBER_INPUTS = ['sims', 'sites', 'seed', 'kappa', 'discount', 'health_cost', 'time_cost'];
const TEXT_INPUTS = ['wr', 'wh', 'd'];

/**
 * Fills the select lists and the strategy checkboxes once, from the settings module and the
 * core's `strategies` ([{name, label}]), so the form offers what the logic accepts.
 */
export function init(strategies) {
  const preset = $('preset');
  for (const [name, { label }] of Object.entries(PRESETS)) preset.append(new Option(label, name));
  const group = $('group');
  for (const g of GROUPS) group.append(new Option(g === 'all' ? 'all 45 fitted participants (31/9/5)' : g, g));
  const boxes = $('strategy-boxes');
  for (const { name, label } of strategies) {
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.name = 'strategy';
    box.value = name;
    const wrap = document.createElement('label');
    wrap.append(box, ` ${label}`);
    boxes.append(wrap);
  }
}

/** Puts settings into the form. */
export function fill(s) {
  $('preset').value = s.preset;
  for (const box of document.querySelectorAll('input[name="strategy"]')) box.checked = s.strategies.includes(box.value);
  for (const k of TEXT_INPUTS) $(k).value = s[k];
  for (const k of NUMBER_INPUTS) $(k).value = String(s[k]);
  $('group').value = s.group;
  $('metric').value = s.metric;
}

/** Reads settings from the form (numbers as numbers, NaN if not one). */
export function read() {
  const s = {
    preset: $('preset').value,
    strategies: [...document.querySelectorAll('input[name="strategy"]:checked')].map((b) => b.value),
    group: $('group').value,
    metric: $('metric').value,
  };
  for (const k of TEXT_INPUTS) s[k] = $(k).value.trim();
  for (const k of NUMBER_INPUTS) s[k] = $(k).value.trim() === '' ? NaN : Number($(k).value);
  return s;
}

export function setPreset(name) {
  $('preset').value = name;
}

export function bindPreset(handler) {
  $('preset').addEventListener('change', () => handler($('preset').value));
}

/** Any edit of a field other than the preset. */
export function bindEdit(handler) {
  $('sim-form').addEventListener('input', (e) => { if (e.target.id !== 'preset') handler(e.target.id || e.target.name); });
}

export function bindMetric(handler) {
  $('metric').addEventListener('change', () => handler($('metric').value));
}

export function bindRun(handler) {
  $('sim-form').addEventListener('submit', (e) => { e.preventDefault(); handler(); });
}

export function bindCancel(handler) {
  $('cancel').addEventListener('click', handler);
}

export function bindCsv(handler) {
  $('csv').addEventListener('click', handler);
}

/** Shows a field's problem next to the form and marks the field invalid (or clears it). */
export function showError(field, message) {
  for (const el of document.querySelectorAll('[aria-invalid="true"]')) el.removeAttribute('aria-invalid');
  $('form-error').textContent = message ?? '';
  const input = field && ($(field) ?? document.querySelector(`input[name="${field === 'strategies' ? 'strategy' : field}"]`));
  if (input && message) {
    input.setAttribute('aria-invalid', 'true');
    input.focus();
  }
}

export function showCommand(cli, shareUrl) {
  $('cli').textContent = cli;
  $('share').href = shareUrl;
}

/** Running (form locked, cancel enabled) or not. */
export function setRunning(running) {
  $('run').disabled = running;
  $('cancel').disabled = !running;
  $('sim-form').setAttribute('aria-busy', String(running));
}

const seconds = (ms) => (ms < 10000 ? `${(ms / 1000).toFixed(1)} s` : `${Math.round(ms / 1000)} s`);
const int = (n) => n.toLocaleString('en-US');

/** Progress of a running sweep. */
export function showProgress(p) {
  const bar = $('progress');
  bar.max = p.totalMissions;
  bar.value = p.missionsDone;
  const pct = p.totalMissions ? Math.floor((100 * p.missionsDone) / p.totalMissions) : 0;
  const left = Number.isFinite(p.remainingMs) ? `, about ${seconds(p.remainingMs)} left` : '';
  setStatus('running', `Running ${int(p.totalMissions)} missions (${int(p.numCells)} cells) on ${p.workers} worker${p.workers === 1 ? '' : 's'}: ${pct}%${left}.`);
}

export function setStatus(state, message, elapsedMs) {
  const el = $('status');
  el.dataset.state = state;
  if (elapsedMs !== undefined) el.dataset.elapsedMs = String(Math.round(elapsedMs));
  el.textContent = message;
}

export function showDone({ totalMissions, elapsedMs, workers }) {
  const bar = $('progress');
  bar.value = bar.max;
  setStatus('done', `Done: ${int(totalMissions)} missions in ${seconds(elapsedMs)} on ${workers} worker${workers === 1 ? '' : 's'}.`, elapsedMs);
}

/**
 * Replaces the figures. `figures`: [{id, title, caption, svg}] with SVG strings from plots.js
 * (every text in them is escaped there). `onSvg(id)` downloads one.
 */
export function showFigures(figures, onSvg) {
  const box = $('figures');
  box.replaceChildren();
  $('results').hidden = false;
  if (!figures.length) {
    const p = document.createElement('p');
    p.textContent = 'These axes support no figure (a heatmap needs two or more values on both weight axes; a line plot needs two or more threat levels or human weights and at most 8 lines). The numbers are in the CSV.';
    box.append(p);
  }
  for (const f of figures) {
    const fig = document.createElement('figure');
    fig.className = 'plot';
    fig.dataset.figure = f.id;
    const h = document.createElement('h3');
    h.textContent = f.title;
    const holder = document.createElement('div');
    holder.className = 'svg-holder';
    holder.innerHTML = f.svg;
    const cap = document.createElement('figcaption');
    cap.textContent = f.caption;
    const button = document.createElement('button');
    button.type = 'button';
    button.className = 'download-svg';
    button.textContent = 'Download SVG';
    button.addEventListener('click', () => onSvg(f.id));
    fig.append(h, holder, cap, button);
    box.append(fig);
  }
}

export function clearResults() {
  $('results').hidden = true;
  $('figures').replaceChildren();
}

/** Saves text as a file through a temporary link. */
export function download(filename, type, text) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}
