#!/usr/bin/env node
// The table the default study's design was chosen from (docs/planning.md, "How the default
// design was chosen"): each candidate design, the shipped default study with its mission units,
// robot weight, decision costs, drone and threat belief replaced, run through `trustaware check`
// for a uniform and a health-skewed (beta:4,2) population, and written as
//
//   docs/planning/design-candidates.csv    one row per design x population x measure
//   the table between the design-candidates markers of docs/planning.md
//
// Everything is seeded, so the same binary writes the same files; tests/e2e/docs-numbers.test.mjs
// re-runs the chosen design's rows with the binary and compares them with the CSV and the table.
//
//   bash scripts/build && node scripts/design-table.mjs
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const BIN = process.env.TRUSTAWARE_BIN ?? join(ROOT, 'target', 'release', 'trustaware');
const DEFAULT = join(ROOT, 'web', 'studies', 'default.json');

/** The settings `trustaware check` runs each candidate with (the test uses the same). */
// Spelled out (they are also `trustaware check`'s defaults), so a change of the defaults does not
// silently change the table.
export const CHECK_ARGS = ['--participants', '24', '--grid', '6:6:96', '--replications', '150', '--seed', '1'];
export const POPULATIONS = ['uniform', 'beta:4,2'];

/** The mission units of the paper's protocol (our previous default) and the balanced ones. */
const PAPER_UNITS = { health_loss: 5, search_time_s: 20, rarv_deploy_s: 15 };
const BALANCED = { health_loss: 2, search_time_s: 5, rarv_deploy_s: 30 };

/** [id, what it is, mission overrides, agent overrides (costs null: derived from the score)]. */
export const CANDIDATES = [
  ['previous', 'the previous default: robot 0.7, costs 10/10, 5 health and 15 s, the paper\'s drone',
    { ...PAPER_UNITS, drone_concentration: 32 }, { robot_health_weight: 0.7, costs: { health: 10, time: 10 } }],
  ['paper-sim', 'the paper\'s simulation setting: robot 0.5, costs 10/10, on the paper\'s units',
    { ...PAPER_UNITS, drone_concentration: 32 }, { robot_health_weight: 0.5, costs: { health: 10, time: 10 } }],
  ['score-0.7', 'the score\'s scale on the paper\'s units (break-even 1/6), robot 0.7',
    { ...PAPER_UNITS, drone_concentration: 32 }, { robot_health_weight: 0.7, costs: null }],
  ['score-0.5', 'the score\'s scale on the paper\'s units (break-even 1/6), robot 0.5',
    { ...PAPER_UNITS, drone_concentration: 32 }, { robot_health_weight: 0.5, costs: null }],
  ['balanced-0.5-k32', 'balanced units (2 health, 30 s: break-even 0.5), robot 0.5, the paper\'s drone',
    { ...BALANCED, drone_concentration: 32 }, { robot_health_weight: 0.5, costs: null }],
  ['balanced-0.5-k8', 'balanced units, robot 0.5, a drone that can be wrong (concentration 8)',
    { ...BALANCED, drone_concentration: 8 }, { robot_health_weight: 0.5, costs: null }],
  ['balanced-0.5-k8-posterior', 'as balanced-0.5-k8, the agent believing P(threat | reading)',
    { ...BALANCED, drone_concentration: 8 }, { robot_health_weight: 0.5, costs: null, threat_belief: 'posterior' }],
  ['balanced-0.7-k8', 'balanced units, robot 0.7, concentration 8',
    { ...BALANCED, drone_concentration: 8 }, { robot_health_weight: 0.7, costs: null }],
  ['balanced-0.3-k8', 'balanced units, robot 0.3, concentration 8',
    { ...BALANCED, drone_concentration: 8 }, { robot_health_weight: 0.3, costs: null }],
];

/** The candidate the shipped default study is. */
export const CHOSEN = 'balanced-0.5-k8';

/** The default study with a candidate's settings. */
export function candidateConfig(base, [, , mission, agent]) {
  const c = structuredClone(base);
  Object.assign(c.mission, mission);
  for (const [k, v] of Object.entries(agent)) {
    if (v === null) delete c.agent[k];
    else c.agent[k] = v;
  }
  if (!('threat_belief' in agent)) delete c.agent.threat_belief;
  return c;
}

/** `trustaware check` of one config file and population, parsed. */
export function runCheck(file, population, bin = BIN) {
  const out = execFileSync(bin, ['check', '--study', file, '--health-weight', population, '--format', 'json', ...CHECK_ARGS],
    { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 1 << 26 });
  return JSON.parse(out);
}

const f3 = (x) => (x === null || x === undefined ? '' : x.toFixed(3));
const f2 = (x) => x.toFixed(2);

/** The CSV rows of one check. */
export function csvRows(id, population, check) {
  return check.measures.map((h) => [
    id, population, f3(check.scale.score), f3(check.scale.decisions), check.drone_concentration,
    check.drone_wrong_side_rate.toExponential(2), check.robot_health_weight, h.measure,
    ...h.means.map(f3), String(h.in_direction), f2(h.power_at_planned),
    f2(h.sign_errors.find(([n]) => n === check.planned)[1]), h.n_for_target ?? '',
  ].join(','));
}

export const CSV_HEADER = 'design,population,break_even_score,break_even_agent,drone_concentration,drone_wrong_side_rate,robot_health_weight,measure,mean_non_learner,mean_non_adaptive,mean_adaptive,in_direction,power_n24,sign_errors_n24,n_for_80';

/** One Markdown row per design x population. */
export function tableRow(id, population, check) {
  const cells = check.measures.map((h) => {
    const lead = h.means[2] - Math.max(h.means[0], h.means[1]);
    const d = h.measure === 'agreements' || h.measure === 'performance' ? 1 : 3;
    const n = h.in_direction ? (h.n_for_target ?? '>96') : 'other way';
    return `${lead >= 0 ? '+' : ''}${lead.toFixed(d)}; ${f2(h.power_at_planned)}; ${n}`;
  });
  const all = check.measures.every((h) => h.in_direction) ? 'yes' : 'no';
  const mark = id === CHOSEN ? ` **(default)**` : '';
  return `| ${id}${mark} | ${population} | ${f3(check.scale.score)} / ${f3(check.scale.decisions)} | ${(100 * check.drone_wrong_side_rate).toPrecision(2)}% | ${cells.join(' | ')} | ${all} |`;
}

export const TABLE_HEADER = [
  '| design | population | break-even: score / agent | drone wrong side of 0.5 | average trust | end-of-mission trust | agreements | performance | all four in the paper\'s direction |',
  '|---|---|---|---|---|---|---|---|---|',
];

function main() {
  const started = Date.now();
  const base = JSON.parse(readFileSync(DEFAULT, 'utf8'));
  const dir = mkdtempSync(join(tmpdir(), 'ta-design-'));
  const csv = [CSV_HEADER];
  const table = [...TABLE_HEADER];
  try {
    for (const cand of CANDIDATES) {
      const file = join(dir, `${cand[0]}.json`);
      writeFileSync(file, JSON.stringify(candidateConfig(base, cand), null, 2));
      for (const pop of POPULATIONS) {
        const check = runCheck(file, pop);
        csv.push(...csvRows(cand[0], pop, check));
        table.push(tableRow(cand[0], pop, check));
        process.stderr.write(`${cand[0]} ${pop}: done\n`);
      }
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
  writeFileSync(join(ROOT, 'docs', 'planning', 'design-candidates.csv'), csv.join('\n') + '\n');
  const legend = CANDIDATES.map(([id, what]) => `- \`${id}\`: ${what}.`).join('\n');
  const block = `<!-- design-candidates:begin (written by scripts/design-table.mjs) -->\n${legend}\n\n${table.join('\n')}\n<!-- design-candidates:end -->`;
  const doc = join(ROOT, 'docs', 'planning.md');
  const text = readFileSync(doc, 'utf8');
  const re = /<!-- design-candidates:begin[^]*?<!-- design-candidates:end -->/;
  if (!re.test(text)) throw new Error('docs/planning.md has no design-candidates markers');
  writeFileSync(doc, text.replace(re, block));
  process.stderr.write(`design table: ${CANDIDATES.length * POPULATIONS.length} checks in ${((Date.now() - started) / 1000).toFixed(0)} s\n`);
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main();
