#!/usr/bin/env node
// The tables of docs/reproduction.md, from the command each section states (seed 0: the
// `trustaware simulate` sweeps of sections 1 to 3b, `trustaware plan` for "One mechanism",
// `trustaware pilot` for the trace of 3.2, and docs/sensitivity/cells.csv for the numbers the
// sensitivity section's sentences quote), written between the section's `repro-table:NAME`
// markers; and the rule that ties the verdicts' prose to them: every number a section's
// sentences quote is a cell of one of the tables that section draws on (SECTIONS below), as the
// binary makes them today.
//
//   bash scripts/build && node scripts/reproduction-tables.mjs
//
// writes the tables, then lists each number of the prose that is no cell (and exits 1 if there
// is one), so a changed binary shows at once which sentences to reword.
// tests/e2e/docs-numbers.test.mjs makes the tables again with the binary, compares them with the
// doc and applies the same rule to its prose (`proseMismatches`).
//
// The convention the rule reads the prose by: a setting (an axis value such as `d = 0.3`, a flag,
// a formula's constant) is written in code (backticks), or is a weight pair `(w_r, w_h)` of the
// section's axes; a number in plain text is a result, and must be a cell. A section's few
// written-down constants in plain text (thresholds such as "within 0.02") are listed with it.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
export const DOC = join(ROOT, 'docs', 'reproduction.md');
const CELLS = join(ROOT, 'docs', 'sensitivity', 'cells.csv');
const DEFAULT_STUDY = join(ROOT, 'web', 'studies', 'default.json');

/** The `trustaware simulate` flags of each section's sweep (the commands the doc shows). */
export const SWEEPS = {
  weights: ['--strategy', 'non-adaptive', '--robot-health-weight', '0:0.05:1', '--human-health-weight', '0:0.05:1',
    '--threat-level', '0.3,0.7', '--sims', '10', '--sites', '40', '--seed', '0'],
  pairs: ['--strategy', 'non-adaptive', '--robot-health-weight', '0.2,0.8,1', '--human-health-weight', '0.2,0.9',
    '--threat-level', '0:0.1:1', '--sims', '20', '--sites', '40', '--seed', '0'],
  extreme: ['--strategy', 'non-adaptive', '--robot-health-weight', '1', '--human-health-weight', '0.9,1',
    '--threat-level', '0:0.1:1', '--sims', '20', '--sites', '40', '--seed', '0'],
  'learners-weight': ['--strategy', 'non-adaptive,adaptive', '--robot-health-weight', '0.5', '--human-health-weight', '0:0.05:1',
    '--threat-level', '0.3,0.7', '--sims', '20', '--sites', '40', '--seed', '0'],
  'learners-threat': ['--strategy', 'non-adaptive,adaptive', '--robot-health-weight', '0.5', '--human-health-weight', '0.3,0.7',
    '--threat-level', '0:0.1:1', '--sims', '20', '--sites', '40', '--seed', '0'],
};

function simulate(bin, flags) {
  return execFileSync(bin, ['simulate', ...flags, '--format', 'json', '--quiet'], { encoding: 'utf8', maxBuffer: 1 << 28 })
    .trim().split('\n').map((l) => JSON.parse(l));
}

const near = (a, b) => Math.abs(a - b) < 1e-9;
const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
/** Two decimals, and no `-0.00`. */
const f2 = (x) => { const s = x.toFixed(2); return s === '-0.00' ? '0.00' : s; };
const f3 = (x) => x.toFixed(3);
const pct = (x) => `${Math.round(100 * x)}%`;
const trust = (r) => r.end_trust_mean;
/** The index of the smallest (`sign` 1) or largest (`sign` -1) of `xs`, the first on a tie. */
const argBest = (xs, sign) => xs.reduce((m, v, i) => (sign * v < sign * xs[m] ? i : m), 0);
const D_GRID = Array.from({ length: 11 }, (_, i) => i / 10);
const dHeader = (lead) => [`| ${lead} | ${D_GRID.map((d, i) => (i === 0 ? `d = ${d}` : `${d}`)).join(' | ')} |`,
  `|${'---|'.repeat(lead.split('|').length + D_GRID.length)}`];
/** The end-of-mission trust of the cells `pick` selects, in the order of d. */
const overD = (rows, pick) => D_GRID.map((d) => rows.find((r) => pick(r) && near(r.threat_level, d)));

// ---- "One mechanism": the reading from which the planner recommends the RARV ----------------

/** The planning problem of "One mechanism": 40 sites, the trust state and the estimate it names. */
const PLAN = { num_sites: 40, trust: { alpha: 60, beta: 37, ws: 13, wf: 18 }, human_health_weight: 0.9, threat_prior: 0.3 };
const PLAN_WEIGHTS = [0.2, 0.9, 0.95, 1];
const PLAN_SITES = [0, 20, 39]; // 0-based: sites 1, 21 and 40
const READING_STEP = 0.005;
/** A clear site's reading, Beta(4, 28) (`trustaware simulate`'s default `--reading-clear`). */
const CLEAR = [4, 28];

/** P(X >= t) for X ~ Beta(a, b) with whole a and b: P(Binomial(a + b - 1, t) <= a - 1). */
function betaSurvival([a, b], t) {
  const n = a + b - 1;
  let sum = 0;
  let c = 1; // C(n, k)
  for (let k = 0; k <= a - 1; k++) {
    sum += c * t ** k * (1 - t) ** (n - k);
    c = (c * (n - k)) / (k + 1);
  }
  return sum;
}

function thresholds(bin) {
  const plan = (site, wr, reading) => JSON.parse(execFileSync(bin, ['plan'], {
    encoding: 'utf8',
    input: JSON.stringify({ ...PLAN, site, robot_health_weight: wr, threat_reading: reading }),
  })).recommendation;
  const readings = Array.from({ length: Math.round(1 / READING_STEP) + 1 }, (_, i) => i * READING_STEP);
  const out = [
    '| `w_r` | one-site rule, `(1 - w_r) / w_r` | site 1 | site 21 | site 40 |',
    '|---|---|---|---|---|',
  ];
  for (const wr of PLAN_WEIGHTS) {
    const rule = (1 - wr) / wr;
    const cells = [rule >= 1 ? 'none (above 1)' : `${f3(rule)} (${pct(betaSurvival(CLEAR, rule))})`];
    for (const site of PLAN_SITES) {
      const recs = readings.map((r) => plan(site, wr, r));
      const first = recs.indexOf(1);
      if (first >= 0 && recs.slice(first).some((x) => x !== 1)) {
        throw new Error(`trustaware plan: w_r = ${wr} at site ${site + 1} recommends the RARV at ${readings[first]} but not at every higher reading: the table's "from this reading" no longer holds`);
      }
      cells.push(first < 0 ? 'none' : `${f3(readings[first])} (${pct(betaSurvival(CLEAR, readings[first]))})`);
    }
    out.push(`| ${wr} | ${cells.join(' | ')} |`);
  }
  return out;
}

// ---- Section 1 ------------------------------------------------------------------------------

const lo = (w) => w <= 0.5 + 1e-9;
/** The regions of section 1 (a weight is risk-taking at w <= 0.5). */
const REGIONS = {
  alignedTaking: (r) => lo(r.robot_health_weight) && lo(r.human_health_weight),
  alignedAverse: (r) => !lo(r.robot_health_weight) && r.robot_health_weight < 1 - 1e-9 && !lo(r.human_health_weight),
  averseHuman: (r) => lo(r.robot_health_weight) && !lo(r.human_health_weight),
  takingHuman: (r) => !lo(r.robot_health_weight) && lo(r.human_health_weight),
  extremeRobot: (r) => near(r.robot_health_weight, 1) && !lo(r.human_health_weight) && r.human_health_weight < 1 - 1e-9,
  bothOne: (r) => near(r.robot_health_weight, 1) && near(r.human_health_weight, 1),
};
const regionMeans = (rows, d) => {
  const at = rows.filter((r) => near(r.threat_level, d));
  return Object.fromEntries(Object.entries(REGIONS).map(([k, pick]) => [k, mean(at.filter(pick).map(trust))]));
};

/** Section 1: mean end-of-mission trust by region, per threat level. */
function weights(rows) {
  const out = [
    '| d | aligned, risk-taking | aligned, risk-averse | risk-averse human, risk-taking robot | risk-taking human, risk-averse robot | `w_r = 1`, `w_h` in (0.5, 1) | `w_r = 1`, `w_h = 1` |',
    '|---|---|---|---|---|---|---|',
  ];
  for (const d of [0.3, 0.7]) {
    const m = regionMeans(rows, d);
    out.push(`| ${d} | ${[m.alignedTaking, m.alignedAverse, m.averseHuman, m.takingHuman, m.extremeRobot, m.bothOne].map(f2).join(' | ')} |`);
  }
  return out;
}

/** The `p`-quantile of the sorted `xs` (the lower neighbour). */
const quantile = (xs, p) => xs[Math.floor(p * (xs.length - 1))];

/** Section 1.3: the aligned cells (the mean of the two aligned regions) against each misaligned
 * region; and, for scale, a cell's standard error (its SD over the square root of its humans). */
function weightsGaps(rows) {
  const out = [
    '| d | aligned (mean of the two aligned regions) | gap to the risk-averse human, risk-taking robot | gap to the risk-taking human, risk-averse robot | a cell\'s standard error: median (middle half of the cells) |',
    '|---|---|---|---|---|',
  ];
  for (const d of [0.3, 0.7]) {
    const m = regionMeans(rows, d);
    const aligned = (m.alignedTaking + m.alignedAverse) / 2;
    const se = rows.filter((r) => near(r.threat_level, d)).map((r) => r.end_trust_sd / Math.sqrt(r.sims)).sort((a, b) => a - b);
    out.push(`| ${d} | ${f2(aligned)} | ${f2(aligned - m.averseHuman)} | ${f2(aligned - m.takingHuman)} | ${f2(quantile(se, 0.5))} (${f2(quantile(se, 0.25))} to ${f2(quantile(se, 0.75))}) |`);
  }
  return out;
}

// ---- Section 2 ------------------------------------------------------------------------------

const NAMED_PAIRS = [[0.2, 0.2, 'aligned, risk-taking'], [0.8, 0.9, 'aligned, risk-averse'], [0.2, 0.9, 'risk-averse human, risk-taking robot'],
  [0.8, 0.2, 'risk-taking human, risk-averse robot'], [1, 0.9, 'both extremely risk-averse'], [1, 0.2, 'risk-taking human, extremely risk-averse robot']];
const pairRow = (rows, wr, wh) => overD(rows, (r) => near(r.robot_health_weight, wr) && near(r.human_health_weight, wh));

/** Section 2: trust against d, the whole 0.1 grid, for one weight pair per region. */
function pairs(rows) {
  const out = dHeader('`w_r` | `w_h` | region');
  for (const [wr, wh, name] of NAMED_PAIRS) out.push(`| ${wr} | ${wh} | ${name} | ${pairRow(rows, wr, wh).map(trust).map(f2).join(' | ')} |`);
  return out;
}

/** Section 2: each pair's lowest and highest trust over d, and the steps of the grid where it rises. */
function pairsSummary(rows) {
  const out = [
    '| `w_r` | `w_h` | lowest (at `d`) | highest (at `d`) | steps of the 0.1 grid that rise | the largest rise (from `d` to `d`; its size and standard error) |',
    '|---|---|---|---|---|---|',
  ];
  for (const [wr, wh] of NAMED_PAIRS) {
    const cells = pairRow(rows, wr, wh);
    const t = cells.map(trust);
    const rises = t.slice(1).map((v, i) => v - t[i]);
    const up = rises.filter((x) => x > 0).length;
    const i = argBest(rises, -1);
    // The two cells' humans are independent (a mission's seed includes d): the rise's standard
    // error is the root of the sum of their squared standard errors.
    const se2 = (c) => c.end_trust_sd ** 2 / c.sims;
    const largest = up === 0 ? 'none'
      : `${f2(t[i])} to ${f2(t[i + 1])} (${D_GRID[i]} to ${D_GRID[i + 1]}; a rise of ${f2(rises[i])}, standard error ${f2(Math.sqrt(se2(cells[i]) + se2(cells[i + 1])))})`;
    const lowest = argBest(t, 1);
    const highest = argBest(t, -1);
    out.push(`| ${wr} | ${wh} | ${f2(t[lowest])} (${D_GRID[lowest]}) | ${f2(t[highest])} (${D_GRID[highest]}) | ${up} of ${rises.length} | ${largest} |`);
  }
  return out;
}

/** Section 2.3: the extremely risk-averse robot with `w_h = 0.9` and `w_h = 1`. */
function extreme(rows) {
  const out = dHeader('`w_r` | `w_h`');
  for (const wh of [0.9, 1]) out.push(`| 1 | ${wh} | ${pairRow(rows, 1, wh).map(trust).map(f2).join(' | ')} |`);
  return out;
}

// ---- Section 3a -----------------------------------------------------------------------------

/** Section 3a: the learners over the human's weight, summarized below and above 0.5. */
function learnersWeight(rows) {
  const out = [
    '| d | strategy | mean over `w_h < 0.5` | mean over `w_h > 0.5` | lowest over `w_h > 0.5` (at `w_h`) | lowest and highest over `w_h >= 0.6` |',
    '|---|---|---|---|---|---|',
  ];
  for (const d of [0.3, 0.7]) {
    const means = {};
    for (const s of ['non-adaptive', 'adaptive']) {
      const at = rows.filter((r) => r.strategy === s && near(r.threat_level, d)).sort((a, b) => a.human_health_weight - b.human_health_weight);
      const below = at.filter((r) => r.human_health_weight < 0.5 - 1e-9).map(trust);
      const above = at.filter((r) => r.human_health_weight > 0.5 + 1e-9);
      const upper = above.filter((r) => r.human_health_weight >= 0.6 - 1e-9).map(trust);
      const low = argBest(above.map(trust), 1);
      means[s] = [mean(below), mean(above.map(trust))];
      out.push(`| ${d} | ${s} | ${f2(means[s][0])} | ${f2(means[s][1])} | ${f2(trust(above[low]))} (${above[low].human_health_weight}) | ${f2(Math.min(...upper))} to ${f2(Math.max(...upper))} |`);
    }
    out.push(`| ${d} | adaptive minus non-adaptive | ${f2(means.adaptive[0] - means['non-adaptive'][0])} | ${f2(means.adaptive[1] - means['non-adaptive'][1])} | | |`);
  }
  return out;
}

/** The human weights and people of the traced missions of 3.2. */
export const TRACE = { weights: [0.55, 0.6, 0.8], participants: 40, seed: 0 };

/** Section 3a's setting (40 sites, 28 threats, the paper's drone, robot 0.5, H = C = 10) as a
 * study file: the shipped default study with its mission and agent set to that. */
export function traceStudy() {
  const study = JSON.parse(readFileSync(DEFAULT_STUDY, 'utf8'));
  // 28 threats in 40 sites (d = 0.7), the paper's drone Beta(28, 4), a fresh seed per person,
  // and a clock that never runs out.
  study.mission = { ...study.mission, num_sites: 40, threats_per_mission: 28, drone_concentration: 32, time_limit_s: 86400, seeds: null };
  study.conditions = { strategies: ['non-learner', 'non-adaptive', 'adaptive'], counterbalance: 'latin-square' };
  study.agent = { robot_health_weight: 0.5, kappa: 0.2, discount: 0.9, grid_step: 0.05, performance_rule: 'observed', costs: { health: 10, time: 10 } };
  study.trust_rating = { ...study.trust_rating, pre_mission: true };
  return study;
}

/** Section 3.2: in `trustaware pilot`'s missions of the 3a setting, how often the adaptive
 * learner's adopted weight was at most 0.5, and its end-of-mission trust there. */
function learnersTrace(bin) {
  const dir = mkdtempSync(join(tmpdir(), 'trustaware-trace-'));
  const file = join(dir, 'trace-3a.json');
  writeFileSync(file, JSON.stringify(traceStudy()));
  const out = [
    '| `w_h` | sites where the adopted weight was at most 0.5 | the adaptive learner\'s mean end-of-mission trust |',
    '|---|---|---|',
  ];
  for (const wh of TRACE.weights) {
    // stderr piped: the pilot warns that the agent's costs are not the score's (on purpose here).
    const exp = JSON.parse(execFileSync(bin, ['pilot', '--study', file, '--participants', String(TRACE.participants),
      '--seed', String(TRACE.seed), '--health-weight', String(wh)], { encoding: 'utf8', maxBuffer: 1 << 28, stdio: ['ignore', 'pipe', 'pipe'] }));
    let sites = 0;
    let risky = 0;
    const ends = [];
    for (const s of exp.sessions) {
      for (const { kind, data } of s.records) {
        if (data?.strategy !== 'adaptive') continue;
        if (kind === 'trial') { sites += 1; if (data.agent.robot_health_weight <= 0.5 + 1e-9) risky += 1; }
        if (kind === 'mission_summary') ends.push(data.end_trust);
      }
    }
    out.push(`| ${wh} | ${pct(risky / sites)} | ${f2(mean(ends))} |`);
  }
  rmSync(dir, { recursive: true, force: true });
  return out;
}

// ---- Section 3b -----------------------------------------------------------------------------

const learnerRow = (rows, s, wh) => overD(rows, (r) => r.strategy === s && near(r.human_health_weight, wh));

/** Section 3b: the learners against d, the whole 0.1 grid, for the paper's two human weights. */
function learnersThreat(rows) {
  const out = dHeader('strategy | `w_h`');
  for (const wh of [0.3, 0.7]) {
    for (const s of ['non-adaptive', 'adaptive']) out.push(`| ${s} | ${wh} | ${learnerRow(rows, s, wh).map(trust).map(f2).join(' | ')} |`);
  }
  return out;
}

/** Section 3b: how far apart the learners are, and each one's range over d. */
function learnersThreatSummary(rows) {
  const out = [
    '| `w_h` | largest difference between the learners (at `d`) | adaptive: lowest (at `d`) | adaptive: highest (at `d`) | non-adaptive: lowest (at `d`) |',
    '|---|---|---|---|---|',
  ];
  for (const wh of [0.3, 0.7]) {
    const a = learnerRow(rows, 'adaptive', wh).map(trust);
    const n = learnerRow(rows, 'non-adaptive', wh).map(trust);
    const diff = a.map((v, i) => Math.abs(v - n[i]));
    const at = (xs, i) => `${f2(xs[i])} (${D_GRID[i]})`;
    out.push(`| ${wh} | ${at(diff, argBest(diff, -1))} | ${at(a, argBest(a, 1))} | ${at(a, argBest(a, -1))} | ${at(n, argBest(n, 1))} |`);
  }
  return out;
}

// ---- Sensitivity: numbers its prose reads off docs/sensitivity/cells.csv ---------------------

/** Read from docs/sensitivity/cells.csv (which `node scripts/sensitivity.mjs --check` checks
 * against the binary), with the definitions of scripts/sensitivity.mjs. */
function sensitivityNotes() {
  const [head, ...lines] = readFileSync(CELLS, 'utf8').trim().split('\n');
  const cols = head.split(',');
  const rows = lines.map((l) => Object.fromEntries(l.split(',').map((v, i) => [cols[i], cols[i] === 'variant' || cols[i] === 'strategy' ? v : Number(v)])));
  const variants = [...new Set(rows.map((r) => r.variant))];
  const at = (v, wr, wh, d) => rows.find((r) => r.variant === v && r.strategy === 'non-adaptive' && near(r.robot_health_weight, wr)
    && near(r.human_health_weight, wh) && near(r.threat_level, d)).end_trust_mean;
  const ALIGNED = [[0.1, 0.1], [0.9, 0.9]];
  const MISALIGNED = [[0.1, 0.9], [0.9, 0.1]];
  const gap = (v, d) => mean(ALIGNED.map(([r, h]) => at(v, r, h, d))) - mean(MISALIGNED.map(([r, h]) => at(v, r, h, d)));
  const gaps = variants.map((v) => gap(v, 0.3));
  const lowest = argBest(gaps, 1);
  const highest = argBest(gaps, -1);
  const small = ['strict-ties', 'human-kappa-0.2', 'human-kappa-5', 'no-rating-noise', 'rating-noise-0.2'].map((v) => gap(v, 0.3));
  const base = gap('default', 0.3);
  const alignedCells = ALIGNED.flatMap(([r, h]) => D_GRID.map((d) => ({ r, h, d, t: at('default', r, h, d) })));
  const min = alignedCells[argBest(alignedCells.map((c) => c.t), 1)];
  const fall = MISALIGNED.map(([r, h]) => `(${r}, ${h}): ${f2(at('default', r, h, 0.1))} to ${f2(at('default', r, h, 1))}`);
  // The study setting's rows (robot 0.7, d = 0.575): where the adaptive learner is behind.
  const study = (s) => rows.filter((r) => r.variant === 'default' && r.strategy === s && near(r.robot_health_weight, 0.7))
    .sort((a, b) => a.human_health_weight - b.human_health_weight);
  const nonAdaptive = study('non-adaptive');
  const behind = study('adaptive').filter((r, i) => r.end_trust_mean - nonAdaptive[i].end_trust_mean < -0.02).map((r) => r.human_health_weight);
  return [
    '| what | value |',
    '|---|---|',
    `| the gap at \`d = 0.3\`, lowest and highest over the variants | ${f2(gaps[lowest])} (${variants[lowest]}), ${f2(gaps[highest])} (${variants[highest]}) |`,
    `| the gap at \`d = 0.3\` under the human's kappa, the rating noise and the tie rule | ${f2(Math.min(...small))} to ${f2(Math.max(...small))}; at most ${f2(Math.max(...small.map((g) => Math.abs(g - base))))} from the default's |`,
    `| the default's aligned minimum | ${f2(min.t)}, the pair (${min.r}, ${min.h}) at \`d = ${min.d}\` |`,
    `| the default's misaligned pairs from \`d = 0.1\` to \`d = 1\` | ${fall.join('; ')} |`,
    `| the study setting (\`w_r = 0.7\`): the \`w_h\` where the adaptive learner is behind the non-adaptive one by more than 0.02 | ${behind.join(', ') || 'none'} |`,
  ];
}

// ---- All tables -----------------------------------------------------------------------------

/** Each table: name -> how it is made from the binary (`sweep(name)` runs a section's sweep once). */
const MAKERS = {
  thresholds: (bin) => thresholds(bin),
  weights: (bin, sweep) => weights(sweep('weights')),
  'weights-gaps': (bin, sweep) => weightsGaps(sweep('weights')),
  pairs: (bin, sweep) => pairs(sweep('pairs')),
  'pairs-summary': (bin, sweep) => pairsSummary(sweep('pairs')),
  extreme: (bin, sweep) => extreme(sweep('extreme')),
  'learners-weight': (bin, sweep) => learnersWeight(sweep('learners-weight')),
  'learners-trace': (bin) => learnersTrace(bin),
  'learners-threat': (bin, sweep) => learnersThreat(sweep('learners-threat')),
  'learners-threat-summary': (bin, sweep) => learnersThreatSummary(sweep('learners-threat')),
  'sensitivity-notes': () => sensitivityNotes(),
};

/** Every table as the binary gives it today: name -> its Markdown lines. */
export function tables(bin) {
  const runs = {};
  const sweep = (name) => (runs[name] ??= simulate(bin, SWEEPS[name]));
  return Object.fromEntries(Object.entries(MAKERS).map(([name, make]) => [name, make(bin, sweep)]));
}

/** The block of table `name` as the doc holds it between its markers. */
export const block = (name, lines) => `<!-- repro-table:${name} (written by scripts/reproduction-tables.mjs) -->\n${lines.join('\n')}\n<!-- repro-table:${name}:end -->`;
export const blockPattern = (name) => new RegExp(`<!-- repro-table:${name} [^]*?<!-- repro-table:${name}:end -->`);

// ---- The prose ------------------------------------------------------------------------------

/** The claims' numbers (1.1 ... 3.3): references, not values. */
const CLAIMS = ['1.1', '1.2', '1.3', '1.4', '2.1', '2.2', '2.3', '3.1', '3.2', '3.3'];
const W05 = Array.from({ length: 21 }, (_, i) => i / 20);

/**
 * The sections whose prose is checked: the heading each starts at (up to the next `## `), the
 * tables its sentences may quote (its own and those of the sections it cites; `sensitivity` and
 * `adaptive-settings` are the blocks scripts/sensitivity.mjs writes, read from the doc), a
 * narrower list for some of its `### ` parts (from that heading to the next), the weights of its
 * pairs `(w_r, w_h)`, and the constants it writes in plain text, as phrases.
 */
export const SECTIONS = [
  { heading: '## One mechanism behind several findings', tables: ['thresholds', 'weights'], weights: [0.2, 0.9, 0.95, 1], phrases: [] },
  { heading: '## 1. End-of-mission trust over the two weights', tables: ['weights', 'weights-gaps'], weights: W05, phrases: [],
    parts: { '### 1.2': ['weights'], '### 1.3': ['weights-gaps'], '### 1.4': ['weights', 'weights-gaps', 'pairs'], '### The column `w_r = 1`': ['weights'] } },
  { heading: '## 2. Trust against the threat level', tables: ['pairs', 'pairs-summary', 'extreme'], weights: [0.1, 0.2, 0.8, 0.9, 1], phrases: [],
    parts: { '### 2.1': ['pairs', 'pairs-summary', 'sensitivity-notes'], '### 2.2': ['pairs', 'pairs-summary', 'sensitivity', 'sensitivity-notes'],
      '### 2.3': ['pairs', 'pairs-summary', 'extreme', 'thresholds'] } },
  { heading: '## 3a. Adaptive against non-adaptive learner, over the human\'s weight', tables: ['learners-weight', 'learners-trace'],
    weights: [], phrases: [], parts: { '### 3.1': ['learners-weight'] } },
  { heading: '## 3b. Adaptive against non-adaptive learner, over the threat level', tables: ['learners-threat', 'learners-threat-summary', 'learners-weight'],
    weights: [], phrases: [] },
  { heading: '## Sensitivity', tables: ['sensitivity', 'sensitivity-notes'], weights: [0.1, 0.8, 0.9, 1],
    phrases: ['under 0.1', 'above 0.3', 'below 0.8', 'more than 0.3', 'under 0.5', 'within 0.02'],
    parts: { '### The adaptive learner in the previous default': ['sensitivity', 'adaptive-settings', 'sensitivity-notes'] } },
];

/** A number as the rule compares it: its text, with a minus sign where it is one (not a range's dash). */
const NUMBER = /(?<![\w.])(\d+\.\d+%?|\d+%)(?!\w|\.\d)/g;
function numbers(text) {
  const out = [];
  for (const m of text.matchAll(NUMBER)) {
    const sign = text[m.index - 1] === '-' && !/[\d)]/.test(text[m.index - 2] ?? '') ? '-' : '';
    out.push({ value: sign + m[1], index: m.index });
  }
  return out;
}

/** The section that starts at `heading`, up to the next `## ` heading: its text and offset. */
function section(doc, heading) {
  const start = doc.indexOf(`\n${heading}`);
  if (start < 0) throw new Error(`docs/reproduction.md has no section "${heading}"`);
  const next = doc.indexOf('\n## ', start + 1);
  return { text: doc.slice(start + 1, next < 0 ? doc.length : next), offset: start + 1 };
}

/** The tables of the doc that scripts/sensitivity.mjs writes, as Markdown lines. */
function docBlocks(doc) {
  const out = {};
  for (const name of ['sensitivity', 'adaptive-settings']) {
    const m = doc.match(new RegExp(`<!-- ${name}:begin [^]*?-->\\n([^]*?)<!-- ${name}:end -->`));
    if (m) out[name] = m[1].trim().split('\n');
  }
  return out;
}

/** The numbers of a table's cells (every number of every body row; a multi-number cell gives each). */
function cellNumbers(lines) {
  const out = new Set();
  for (const line of lines.filter((l) => l.startsWith('|') && !/^\|[-|\s]*$/.test(l)).slice(1)) {
    for (const { value } of numbers(line.replaceAll('`', ' '))) out.add(value);
  }
  return out;
}

/** The sentences of a section: no headings, quoted claims, code, tables, images or comments;
 * settings (code spans, weight pairs) and the section's constant phrases blanked. Each blanked
 * character becomes a space, so an index into the result is one into `text`. */
function prose(text, { weights, phrases }) {
  const ws = new Set(weights.map(String));
  const blank = (m) => m.replace(/[^\n]/g, ' ');
  let t = text
    .replace(/<!-- ([\w-]+):begin [^]*?<!-- \1:end -->/g, blank)
    .replace(/<!-- repro-table:([\w-]+) [^]*?<!-- repro-table:\1:end -->/g, blank)
    .replace(/<!--[^]*?-->/g, blank)
    .replace(/^```[^]*?^```/gm, blank)
    .split('\n').map((l) => (/^\s*(#|>|\||!\[)/.test(l) ? blank(l) : l)).join('\n')
    .replace(/`[^`]*`/g, blank)
    .replace(/\((-?[\d.]+), (-?[\d.]+)\)/g, (all, a, b) => (ws.has(a) && ws.has(b) ? blank(all) : all));
  for (const p of phrases) t = t.replaceAll(p, blank(p));
  return t;
}

/** Every number the checked sections' prose quotes as a result: `[{ section, part, tables,
 * value, offset, context }]`: the `### ` part it is in (or the section), the tables it may be a
 * cell of, and `offset`, its place in `doc`. */
export function proseQuotes(doc) {
  const out = [];
  for (const s of SECTIONS) {
    const { text, offset } = section(doc, s.heading);
    const headings = [...text.matchAll(/^###? .*/gm)];
    for (const { value, index } of numbers(prose(text, s))) {
      if (CLAIMS.includes(value)) continue;
      // A minus sign is one character before the digits.
      const at = offset + index - (value.startsWith('-') ? 1 : 0);
      const under = headings.filter((h) => h.index < index).at(-1)[0];
      const part = Object.keys(s.parts ?? {}).find((p) => under.startsWith(p));
      out.push({ section: s.heading, part: part ?? s.heading, tables: part ? s.parts[part] : s.tables, value, offset: at,
        context: doc.slice(Math.max(0, at - 60), at + value.length + 20).replace(/\s+/g, ' ') });
    }
  }
  return out;
}

/** Each number of the checked sections' prose that is no cell of the tables they may quote
 * (`proseQuotes` less those); `made` are the tables as the binary gives them (`tables`). */
export function proseMismatches(doc, made) {
  const pool = { ...docBlocks(doc), ...made };
  const cells = (names) => new Set(names.flatMap((name) => {
    if (!pool[name]) throw new Error(`docs/reproduction.md: no table ${name}`);
    return [...cellNumbers(pool[name])];
  }));
  return proseQuotes(doc).filter(({ tables: names, value }) => !cells(names).has(value));
}

function main() {
  const bin = process.env.TRUSTAWARE_BIN ?? join(ROOT, 'target', 'release', 'trustaware');
  let text = readFileSync(DOC, 'utf8');
  const made = tables(bin);
  for (const [name, lines] of Object.entries(made)) {
    if (!blockPattern(name).test(text)) throw new Error(`docs/reproduction.md has no repro-table:${name} markers`);
    text = text.replace(blockPattern(name), block(name, lines));
  }
  writeFileSync(DOC, text);
  const bad = proseMismatches(text, made);
  for (const { part, tables: names, value, context } of bad) console.error(`${part}: ${value} is no cell of ${names.join(', ')}: ...${context}...`);
  if (bad.length > 0) process.exit(1);
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main();
