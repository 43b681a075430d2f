// The settings of a sweep: defaults and the paper's presets, parsing, the URL form and the
// `SweepSpec` the wasm `Simulation` takes. Plain logic, no DOM. The axis syntax, the strategies
// and the CSV columns are the core's, from the wasm module (initialized by main.js).
import { humanColumns, parseAxis, strategies, summaryColumns, sweepCsvPreamble } from '../pkg-analysis/analysis.js';
import { SIZES } from './plots.js';

/** Every setting, as the form and the URL hold it (strings for axes, numbers otherwise). */
export const DEFAULTS = Object.freeze({
  preset: 'heatmap',
  strategies: ['non-adaptive'],
  wr: '0:0.05:1',
  wh: '0:0.05:1',
  d: '0.3,0.7',
  sims: 10,
  sites: 40,
  seed: 0,
  kappa: 0.2,
  discount: 0.9,
  health_cost: 10,
  time_cost: 10,
  group: 'all',
  metric: 'end_trust',
  size: 'screen',
  /** Keep one row per simulated human too (a second CSV). */
  per_human: false,
});

/** The paper's simulation figures (docs/reproduction.md); each overrides the defaults. */
export const PRESETS = {
  heatmap: {
    label: 'Paper: trust heatmap over the two weights (non-adaptive, d = 0.3 and 0.7)',
    strategies: ['non-adaptive'], wr: '0:0.05:1', wh: '0:0.05:1', d: '0.3,0.7', sims: 10,
  },
  threat: {
    label: 'Paper: trust against the threat level (non-adaptive; one panel per human weight, one line per robot weight)',
    strategies: ['non-adaptive'], wr: '0.2,0.8,1', wh: '0.2,0.9', d: '0:0.1:1', sims: 20,
  },
  adaptive: {
    label: 'Paper: adaptive against non-adaptive learner over the human\'s weight (w_r = 0.5)',
    strategies: ['non-adaptive', 'adaptive'], wr: '0.5', wh: '0:0.05:1', d: '0.3,0.7', sims: 20,
  },
  'adaptive-threat': {
    label: 'Paper: adaptive against non-adaptive learner over the threat level (w_r = 0.5, w_h = 0.3 and 0.7)',
    strategies: ['non-adaptive', 'adaptive'], wr: '0.5', wh: '0.3,0.7', d: '0:0.1:1', sims: 20,
  },
  custom: { label: 'Custom' },
};

export const GROUPS = ['all', 'bayesian-decision-maker', 'disbeliever', 'oscillator'];

/** A field's problem, naming the field (the form shows it beside the input). */
export class SettingsError extends Error {
  constructor(field, message) {
    super(`${field}: ${message}`);
    this.name = 'SettingsError';
    this.field = field;
  }
}

const NUMBER_FIELDS = {
  sims: { min: 1, max: 100000, integer: true },
  sites: { min: 1, max: 10000, integer: true },
  seed: { min: 0, max: 2 ** 53 - 1, integer: true },
  kappa: { min: 0, max: 1e6 },
  discount: { min: 0, max: 1 },
  health_cost: { min: 0, max: 1e9 },
  time_cost: { min: 0, max: 1e9 },
};

/** Settings from a preset name: the defaults, then the preset. */
export function presetSettings(name) {
  const { label, ...over } = PRESETS[name] ?? {};
  return { ...DEFAULTS, ...over, preset: PRESETS[name] ? name : 'custom' };
}

/**
 * The `SweepSpec` for the wasm `Simulation` (and the same sweep as the `trustaware simulate`
 * command from `cliCommand`). Throws a SettingsError naming the field.
 */
export function toSpec(s) {
  if (!s.strategies.length) throw new SettingsError('strategies', 'choose at least one strategy');
  const names = strategies().map((st) => st.name);
  for (const st of s.strategies) if (!names.includes(st)) throw new SettingsError('strategies', `unknown strategy ${st}`);
  // The core's parser, so the page's cells (and so their seeds) are the CLI's.
  const axis = (field) => {
    let values;
    try {
      values = parseAxis(String(s[field]));
    } catch (e) {
      throw new SettingsError(field, e.message);
    }
    for (const v of values) if (v < 0 || v > 1) throw new SettingsError(field, `${v} is not in [0, 1]`);
    return values;
  };
  const threat_levels = axis('d');
  const robot_health_weights = axis('wr');
  const human_health_weights = axis('wh');
  for (const [field, rule] of Object.entries(NUMBER_FIELDS)) {
    const v = s[field];
    if (!Number.isFinite(v) || v < rule.min || v > rule.max || (rule.integer && !Number.isInteger(v))) {
      throw new SettingsError(field, `must be ${rule.integer ? 'an integer' : 'a number'} in [${rule.min}, ${rule.max}], got ${v}`);
    }
  }
  if (!GROUPS.includes(s.group)) throw new SettingsError('group', `unknown group ${s.group}`);
  if (!SIZES[s.size]) throw new SettingsError('size', `unknown figure size ${s.size}`);
  return {
    strategies: [...s.strategies],
    threat_levels,
    robot_health_weights,
    human_health_weights,
    sims: s.sims,
    num_sites: s.sites,
    seed: s.seed,
    agent: {
      strategy: s.strategies[0],
      num_sites: s.sites,
      robot_health_weight: 0.5,
      threat_prior: 0.5,
      kappa: s.kappa,
      discount: s.discount,
      costs: { health: s.health_cost, time: s.time_cost },
    },
    group: s.group,
    initial_rating: true,
  };
}

/** The native command that runs the same sweep (same cells, same seeds, same numbers). */
export function cliCommand(s) {
  const parts = ['trustaware simulate', `--strategy ${s.strategies.join(',')}`,
    `--robot-health-weight ${s.wr}`, `--human-health-weight ${s.wh}`, `--threat-level ${s.d}`,
    `--sims ${s.sims}`, `--sites ${s.sites}`, `--seed ${s.seed}`];
  if (s.kappa !== DEFAULTS.kappa) parts.push(`--kappa ${s.kappa}`);
  if (s.discount !== DEFAULTS.discount) parts.push(`--discount ${s.discount}`);
  if (s.health_cost !== DEFAULTS.health_cost) parts.push(`--health-cost ${s.health_cost}`);
  if (s.time_cost !== DEFAULTS.time_cost) parts.push(`--time-cost ${s.time_cost}`);
  if (s.group !== DEFAULTS.group) parts.push(`--group ${s.group}`);
  return parts.join(' ');
}

/** The URL query for the settings: only what differs from the defaults, plus the preset. */
export function toQuery(s) {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(s)) {
    const def = DEFAULTS[k];
    const value = Array.isArray(v) ? v.join(',') : String(v);
    const defValue = Array.isArray(def) ? def.join(',') : String(def);
    if (k === 'preset' || value !== defValue) q.set(k, value);
  }
  return q.toString();
}

/** Settings from a URL query (unknown keys ignored; missing keys from the preset or defaults). */
export function fromQuery(search) {
  const q = new URLSearchParams(search);
  const s = presetSettings(q.get('preset') ?? DEFAULTS.preset);
  for (const k of Object.keys(DEFAULTS)) {
    if (!q.has(k) || k === 'preset') continue;
    const raw = q.get(k);
    if (k === 'strategies') s[k] = raw.split(',').filter(Boolean);
    else if (typeof DEFAULTS[k] === 'number') s[k] = Number(raw);
    else if (typeof DEFAULTS[k] === 'boolean') s[k] = raw === 'true';
    else s[k] = raw;
  }
  return s;
}

/**
 * The rows as the CLI's CSV: the core's `#` provenance lines for `spec` (version, settings,
 * participants file, each column's unit), then the header and column order of
 * `CellSummary::COLUMNS`, or with `perHuman` of `HumanRow::COLUMNS` (`simulate --per-human`).
 */
export function toCsv(rows, spec, perHuman = false) {
  const columns = perHuman ? humanColumns() : summaryColumns();
  const table = [columns.join(','), ...rows.map((r) => columns.map((c) => String(r[c])).join(','))];
  return `${sweepCsvPreamble(spec, perHuman)}${table.join('\n')}\n`;
}
