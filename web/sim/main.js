// Composes the simulation page: the wasm module (the analysis module, web/pkg-analysis),
// settings <-> form <-> URL, the worker pool, the figures; with `?view=plan` the "Plan a study"
// view (plan.js, its own DOM and controller) instead of the sweep. No DOM access here (view.js
// owns the sweep's); `location` and `history` only for the shareable URL.
import init, { strategies } from '../pkg-analysis/analysis.js';
import * as view from './view.js';
import { cliCommand, fromQuery, presetSettings, toCsv, toQuery, toSpec, PRESETS, SettingsError } from './settings.js';
import { runSweep, wasmModule, Cancelled } from './runner.js';
import { figuresFor } from './plots.js';
import { startPlan } from './plan.js';

let running = null;
let result = null; // { rows, settings, spec, humans (null unless kept) }

const PRESET_KEYS = ['strategies', 'wr', 'wh', 'd', 'sims'];

function shareUrl(s, run) {
  const url = new URL(location.href);
  url.search = `${toQuery(s)}${run ? '&run=1' : ''}`;
  return url.toString();
}

function sync() {
  const s = view.read();
  history.replaceState(null, '', `?${toQuery(s)}`);
  view.showCommand(cliCommand(s), shareUrl(s, true));
  return s;
}

function render() {
  if (!result) return;
  const { metric, size } = view.read();
  const figures = figuresFor(result.rows, { metric, size });
  view.showFigures(figures, async (id, format) => {
    const f = figures.find((x) => x.id === id);
    if (!f) return;
    const name = `trustaware-${id}-${metric}-${size}`;
    if (format === 'svg') view.download(`${name}.svg`, 'image/svg+xml', `<?xml version="1.0" encoding="UTF-8"?>\n${f.svg}\n`);
    else view.download(`${name}.png`, 'image/png', await view.pngOf(f, 300));
  });
}

async function run() {
  if (running) return;
  const s = sync();
  let spec;
  try {
    spec = toSpec(s);
  } catch (e) {
    if (e instanceof SettingsError) { view.showError(e.field, e.message); return; }
    throw e;
  }
  view.showError(null, null);
  view.clearResults();
  view.setRunning(true);
  view.setStatus('running', 'Starting the workers…');
  const started = performance.now();
  try {
    running = runSweep(spec, { onProgress: view.showProgress, humans: s.per_human });
    const workers = running.size;
    const rows = await running.done;
    const elapsedMs = performance.now() - started;
    result = { rows, settings: s, spec, humans: running.humans };
    view.showHumanCsv(Boolean(result.humans));
    view.showDone({ totalMissions: rows.length * spec.sims, elapsedMs, workers });
    render();
  } catch (e) {
    if (e instanceof Cancelled) view.setStatus('cancelled', 'Cancelled; the workers were stopped.');
    else view.setStatus('error', `The simulation failed: ${e.message}`);
  } finally {
    running = null;
    view.setRunning(false);
  }
}

// Read before sync() rewrites the query (which drops `run`).
const autoRun = new URLSearchParams(location.search).get('run') === '1';
// The page's settings, plots and checks call the core, so it loads first (the same compiled
// module the workers get; the Run button stays disabled until then).
try {
  await init({ module_or_path: await wasmModule() });
} catch (e) {
  view.setStatus('error', `Could not load the simulation module: ${e.message}`);
  throw e;
}
if (new URLSearchParams(location.search).get('view') === 'plan') startPlan();
else startSweep();

/** The sweep view: the form from the URL, its handlers; runs at once with `run=1`. */
function startSweep() {
  view.markView('sweep');
  view.init(strategies());
  const initial = fromQuery(location.search);
  view.fill(initial);
  sync();
  view.setRunning(false);
  view.setStatus('idle', 'Ready.');

  view.bindPreset((name) => {
    if (name === 'custom') { sync(); return; }
    const s = presetSettings(name);
    // Keep the settings a preset does not choose (agent, seed, mission length, plot).
    const current = view.read();
    view.fill({ ...current, ...Object.fromEntries(PRESET_KEYS.map((k) => [k, s[k]])), preset: name });
    sync();
  });
  view.bindEdit(() => {
    const s = view.read();
    if (s.preset !== 'custom' && PRESETS[s.preset]) {
      const p = presetSettings(s.preset);
      if (PRESET_KEYS.some((k) => String(p[k]) !== String(s[k]))) view.setPreset('custom');
    }
    sync();
  });
  view.bindPlot(() => { sync(); render(); });
  view.bindRun(run);
  view.bindCancel(() => running?.cancel());
  view.bindCsv((perHuman) => {
    if (!result) return;
    if (perHuman && result.humans) view.download('trustaware-sweep-humans.csv', 'text/csv', toCsv(result.humans, result.spec, true));
    else if (!perHuman) view.download('trustaware-sweep.csv', 'text/csv', toCsv(result.rows, result.spec));
  });

  if (autoRun) run();
}

