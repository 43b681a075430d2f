#!/usr/bin/env node
// The tables of docs/reproduction.md's sections 1, 2, 3a and 3b, from the `trustaware simulate`
// command each section states (seed 0), written between the section's `repro-table:NAME`
// markers. tests/e2e/docs-numbers.test.mjs makes them again with the binary and compares them
// with the doc, so a table cannot drift from what the binary gives.
//
//   bash scripts/build && node scripts/reproduction-tables.mjs
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
export const DOC = join(ROOT, 'docs', 'reproduction.md');

/** Each table: the simulate flags its section states, and how its rows are made. */
export const TABLES = {
  weights: ['--strategy', 'non-adaptive', '--robot-health-weight', '0:0.05:1', '--human-health-weight', '0:0.05:1',
    '--threat-level', '0.3,0.7', '--sims', '10', '--sites', '40', '--seed', '0'],
  pairs: ['--strategy', 'non-adaptive', '--robot-health-weight', '0.2,0.8,1', '--human-health-weight', '0.2,0.9',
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
const f2 = (x) => x.toFixed(2);
const trust = (r) => r.end_trust_mean;

/** Section 1: mean end-of-mission trust by region, per threat level. */
function weights(rows) {
  const out = [
    '| d | aligned, risk-taking | aligned, risk-averse | risk-averse human, risk-taking robot | risk-taking human, risk-averse robot | `w_r = 1`, `w_h` in (0.5, 1) |',
    '|---|---|---|---|---|---|',
  ];
  for (const d of [0.3, 0.7]) {
    const at = rows.filter((r) => near(r.threat_level, d));
    const region = (pick) => f2(mean(at.filter(pick).map(trust)));
    const lo = (w) => w <= 0.5 + 1e-9;
    out.push(`| ${d} | ${[
      region((r) => lo(r.robot_health_weight) && lo(r.human_health_weight)),
      region((r) => !lo(r.robot_health_weight) && r.robot_health_weight < 1 - 1e-9 && !lo(r.human_health_weight)),
      region((r) => lo(r.robot_health_weight) && !lo(r.human_health_weight)),
      region((r) => !lo(r.robot_health_weight) && lo(r.human_health_weight)),
      region((r) => near(r.robot_health_weight, 1) && !lo(r.human_health_weight) && r.human_health_weight < 1 - 1e-9),
    ].join(' | ')} |`);
  }
  return out;
}

const DS = [0, 0.2, 0.4, 0.6, 0.8, 1];

/** Section 2: trust against d for one weight pair per region. */
function pairs(rows) {
  const out = ['| `w_r` | `w_h` | region | d = 0 | 0.2 | 0.4 | 0.6 | 0.8 | 1 |', '|---|---|---|---|---|---|---|---|---|'];
  const named = [[0.2, 0.2, 'aligned, risk-taking'], [0.8, 0.9, 'aligned, risk-averse'], [0.2, 0.9, 'risk-averse human, risk-taking robot'],
    [0.8, 0.2, 'risk-taking human, risk-averse robot'], [1, 0.9, 'both extremely risk-averse'], [1, 0.2, 'risk-taking human, extremely risk-averse robot']];
  for (const [wr, wh, name] of named) {
    const cells = DS.map((d) => f2(trust(rows.find((r) => near(r.robot_health_weight, wr) && near(r.human_health_weight, wh) && near(r.threat_level, d)))));
    out.push(`| ${wr} | ${wh} | ${name} | ${cells.join(' | ')} |`);
  }
  return out;
}

/** Section 3a: the learners over the human's weight, summarized below and above 0.5. */
function learnersWeight(rows) {
  const out = ['| d | strategy | mean over `w_h < 0.5` | mean over `w_h > 0.5` | lowest over `w_h > 0.5` |', '|---|---|---|---|---|'];
  for (const d of [0.3, 0.7]) {
    for (const s of ['non-adaptive', 'adaptive']) {
      const at = rows.filter((r) => r.strategy === s && near(r.threat_level, d));
      const below = at.filter((r) => r.human_health_weight < 0.5 - 1e-9).map(trust);
      const above = at.filter((r) => r.human_health_weight > 0.5 + 1e-9).map(trust);
      out.push(`| ${d} | ${s} | ${f2(mean(below))} | ${f2(mean(above))} | ${f2(Math.min(...above))} |`);
    }
  }
  return out;
}

/** Section 3b: the learners against d for the paper's two human weights. */
function learnersThreat(rows) {
  const out = ['| strategy | `w_h` | d = 0 | 0.2 | 0.4 | 0.6 | 0.8 | 1 |', '|---|---|---|---|---|---|---|---|'];
  for (const wh of [0.3, 0.7]) {
    for (const s of ['non-adaptive', 'adaptive']) {
      const cells = DS.map((d) => f2(trust(rows.find((r) => r.strategy === s && near(r.human_health_weight, wh) && near(r.threat_level, d)))));
      out.push(`| ${s} | ${wh} | ${cells.join(' | ')} |`);
    }
  }
  return out;
}

const MAKERS = { weights, pairs, 'learners-weight': learnersWeight, 'learners-threat': learnersThreat };

/** Every table as the binary gives it today: name -> its Markdown lines. */
export function tables(bin) {
  return Object.fromEntries(Object.entries(TABLES).map(([name, flags]) => [name, MAKERS[name](simulate(bin, flags))]));
}

/** The block of table `name` as the doc holds it between its markers. */
export const block = (name, lines) => `<!-- repro-table:${name} (written by scripts/reproduction-tables.mjs) -->\n${lines.join('\n')}\n<!-- repro-table:${name}:end -->`;
export const blockPattern = (name) => new RegExp(`<!-- repro-table:${name} [^]*?<!-- repro-table:${name}:end -->`);

function main() {
  const bin = process.env.TRUSTAWARE_BIN ?? join(ROOT, 'target', 'release', 'trustaware');
  let text = readFileSync(DOC, 'utf8');
  for (const [name, lines] of Object.entries(tables(bin))) {
    if (!blockPattern(name).test(text)) throw new Error(`docs/reproduction.md has no repro-table:${name} markers`);
    text = text.replace(blockPattern(name), block(name, lines));
  }
  writeFileSync(DOC, text);
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main();
