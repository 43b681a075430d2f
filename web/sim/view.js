// The page's DOM: every selector lives here. The controller (main.js) reads and writes settings,
// progress and figures through these functions and binds handlers with bindX.
import { PRESETS, GROUPS } from './settings.js';
import { MAX_LINES, MAX_PANELS, SIZES, forRaster } from './plots.js';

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
  const size = $('size');
  for (const [name, { label }] of Object.entries(SIZES)) size.append(new Option(label, name));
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
  $('size').value = s.size;
  $('per_human').checked = s.per_human;
}

/** Reads settings from the form (numbers as numbers, NaN if not one). */
export function read() {
  const s = {
    preset: $('preset').value,
    strategies: [...document.querySelectorAll('input[name="strategy"]:checked')].map((b) => b.value),
    group: $('group').value,
    metric: $('metric').value,
    size: $('size').value,
    per_human: $('per_human').checked,
  };
  for (const k of TEXT_INPUTS) s[k] = $(k).value.trim();
  for (const k of NUMBER_INPUTS) s[k] = $(k).value.trim() === '' ? NaN : Number($(k).value);
  return s;
}

/** Marks the page's current view (`sweep` or `plan`) in the view links. */
export function markView(name) {
  $(`view-${name}`).setAttribute('aria-current', 'page');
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

/** A change of what the figures show or how large (metric, size): they are drawn again. */
export function bindPlot(handler) {
  for (const id of ['metric', 'size']) $(id).addEventListener('change', () => handler());
}

export function bindRun(handler) {
  $('sim-form').addEventListener('submit', (e) => { e.preventDefault(); handler(); });
}

export function bindCancel(handler) {
  $('cancel').addEventListener('click', handler);
}

/** `handler(perHuman)`: the per-cell CSV (false) or the per-human one (true). */
export function bindCsv(handler) {
  $('csv').addEventListener('click', () => handler(false));
  $('csv-humans').addEventListener('click', () => handler(true));
}

/** Offers the per-human CSV only when the run kept those rows. */
export function showHumanCsv(available) {
  $('csv-humans').hidden = !available;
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

/** A duration for the status line: `3.2 s`, `42 s`. */
export const formatSeconds = (ms) => (ms < 10000 ? `${(ms / 1000).toFixed(1)} s` : `${Math.round(ms / 1000)} s`);
const seconds = formatSeconds;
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
 * (every text in them is escaped there). `onDownload(id, format)` downloads one as 'svg' or
 * 'png'.
 */
export function showFigures(figures, onDownload) {
  const box = $('figures');
  box.replaceChildren();
  $('results').hidden = false;
  if (!figures.length) {
    const p = document.createElement('p');
    p.textContent = `These axes support no figure (a heatmap needs three or more values on both weight axes and at most ${MAX_PANELS} panels; a line plot three or more threat levels or human weights, at most ${MAX_PANELS} panels and ${MAX_LINES} lines a panel). The numbers are in the CSV.`;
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
    const buttons = document.createElement('p');
    buttons.className = 'actions';
    for (const [format, label] of [['svg', 'Download SVG'], ['png', 'Download PNG (300 dpi)']]) {
      const button = document.createElement('button');
      button.type = 'button';
      button.className = `download-${format}`;
      button.textContent = label;
      button.addEventListener('click', () => onDownload(f.id, format));
      buttons.append(button);
    }
    fig.append(h, holder, cap, buttons);
    box.append(fig);
  }
}

export function clearResults() {
  $('results').hidden = true;
  $('figures').replaceChildren();
}

/** Saves text or a Blob as a file through a temporary link. */
export function download(filename, type, content) {
  const url = URL.createObjectURL(content instanceof Blob ? content : new Blob([content], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

/**
 * A figure as a PNG Blob at `dpi` (300 for print): its SVG, sized in pixels by plots.js's
 * `forRaster`, drawn on a canvas `widthIn * dpi` pixels wide over a white background.
 */
export async function pngOf(figure, dpi = 300) {
  const { svg, width, height } = forRaster(figure, dpi);
  const url = URL.createObjectURL(new Blob([svg], { type: 'image/svg+xml' }));
  try {
    const img = new Image(width, height);
    img.src = url;
    await img.decode();
    const canvas = document.createElement('canvas');
    canvas.width = width;
    canvas.height = height;
    const ctx = canvas.getContext('2d');
    ctx.fillStyle = '#ffffff';
    ctx.fillRect(0, 0, width, height);
    ctx.drawImage(img, 0, 0, width, height);
    return await new Promise((resolve, reject) => canvas.toBlob((b) => (b ? resolve(b) : reject(new Error('the canvas gave no PNG'))), 'image/png'));
  } finally {
    URL.revokeObjectURL(url);
  }
}
