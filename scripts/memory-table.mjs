#!/usr/bin/env node
// The tables of docs/planning.md, "Memory between missions": how much of a mission's trust the
// simulated people carry into the next (`--trust-memory`), the default chosen against the paper,
// and what the memory does to the default study's power. Two tables, both by the binary:
//
//   calibration  The paper's user study (24 people, DESIGN's means: average trust 0.42 / 0.45 /
//                0.65, end-of-mission trust 0.33 / 0.35 / 0.64 for non-learner / non-adaptive /
//                adaptive) shows the adaptive learner's lead on average trust at 0.72 of its lead
//                on end-of-mission trust. Carried trust anchors a mission's early ratings to the
//                missions before, which shrinks the lead on the average more than the lead at the
//                end: the ratio falls as the memory grows. For each memory on a grid, the
//                paper's protocol (scripts/design-table.mjs' `previous` candidate: robot 0.7,
//                costs 10/10, 5 health and 15 s, the paper's drone) is played by a large pilot
//                (`trustaware check --pilot-participants 2400`) and the ratio taken from the
//                strategies' means; the default is the grid's memory whose ratio is nearest the
//                paper's.
//   power        The shipped default study's `trustaware check` at each memory: per measure, the
//                adaptive learner's lead over the better fixed agent, the directional power at
//                N = 24 and the smallest N reaching 80%, as the design table has them.
//
// Written as docs/planning/memory.csv and the block between the trust-memory markers of
// docs/planning.md. The script fails if the binary's default memory is not the one the
// calibration picks. tests/e2e/docs-numbers.test.mjs re-runs rows with the binary and compares.
//
//   bash scripts/build && node scripts/memory-table.mjs
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { CANDIDATES, candidateConfig } from './design-table.mjs';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const BIN = process.env.TRUSTAWARE_BIN ?? join(ROOT, 'target', 'release', 'trustaware');
const DEFAULT = join(ROOT, 'web', 'studies', 'default.json');
export const CSV = join(ROOT, 'docs', 'planning', 'memory.csv');

/** The paper's user-study means (non-learner, non-adaptive, adaptive), as published. */
export const PAPER = { average_trust: [0.42, 0.45, 0.65], end_trust: [0.33, 0.35, 0.64] };
/** The memories the calibration tries, and those the power table shows. */
export const CALIBRATION_GRID = [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1];
export const POWER_GRID = [0, 0.25, 0.5, 0.75, 1];
/** The calibration's pilot (one large pilot of the paper's protocol per memory). */
export const CALIBRATION_ARGS = ['--participants', '6', '--grid', '6', '--replications', '1', '--pilot-participants', '2400', '--seed', '1'];
/** The power table's check (`trustaware check`'s defaults, spelled out). */
export const POWER_ARGS = ['--participants', '24', '--grid', '6:6:96', '--replications', '150', '--seed', '1'];

/** The adaptive learner's lead over the mean of the two fixed agents. */
const lead = (m) => m[2] - (m[0] + m[1]) / 2;
/** The ratio of the lead on average trust to the lead on end-of-mission trust. */
export const ratio = (avg, end) => lead(avg) / lead(end);
export const PAPER_RATIO = ratio(PAPER.average_trust, PAPER.end_trust);

function check(file, memory, args, bin) {
  return JSON.parse(execFileSync(bin, ['check', '--study', file, '--trust-memory', String(memory), '--format', 'json', ...args],
    { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 1 << 26 }));
}

const means = (c, measure) => c.measures.find((m) => m.measure === measure).means;
const f3 = (x) => x.toFixed(3);

/** The paper's protocol as a config file in `dir`. */
export function paperProtocol(dir) {
  const base = JSON.parse(readFileSync(DEFAULT, 'utf8'));
  const file = join(dir, 'paper-protocol.json');
  writeFileSync(file, JSON.stringify(candidateConfig(base, CANDIDATES.find(([id]) => id === 'previous'))));
  return file;
}

/** One calibration row: the memory, the strategies' mean average and end trust, the ratio. */
export function calibrationRow(file, memory, bin = BIN) {
  const c = check(file, memory, CALIBRATION_ARGS, bin);
  const avg = means(c, 'average_trust');
  const end = means(c, 'end_trust');
  return { memory, avg, end, ratio: ratio(avg, end) };
}

/** One power row per measure of the default study at `memory`. */
export function powerRows(memory, bin = BIN) {
  const c = check(DEFAULT, memory, POWER_ARGS, bin);
  return c.measures.map((h) => ({
    memory, measure: h.measure, lead: h.means[2] - Math.max(h.means[0], h.means[1]), in_direction: h.in_direction,
    power: h.power_at_planned, n80: h.n_for_target,
  }));
}

export const CSV_HEADER = 'table,memory,measure,mean_non_learner,mean_non_adaptive,mean_adaptive,avg_to_end_lead_ratio,lead,in_direction,power_n24,n_for_80';

export function calibrationCsv(r) {
  return [
    `calibration,${r.memory},average_trust,${r.avg.map(f3).join(',')},${f3(r.ratio)},,,,`,
    `calibration,${r.memory},end_trust,${r.end.map(f3).join(',')},${f3(r.ratio)},,,,`,
  ];
}

export function powerCsv(r) {
  return `power,${r.memory},${r.measure},,,,,${f3(r.lead)},${r.in_direction},${r.power.toFixed(2)},${r.n80 ?? ''}`;
}

/** The calibration table's Markdown row. */
export function calibrationLine(r, chosen) {
  const mark = r.memory === chosen ? ' **(default)**' : '';
  return `| ${r.memory}${mark} | ${r.avg.map(f3).join(' / ')} | ${r.end.map(f3).join(' / ')} | ${f3(r.ratio)} |`;
}

/** The power table's Markdown row of one memory (its rows, one per measure). */
export function powerLine(memory, rows) {
  const cell = (r) => `${r.lead >= 0 ? '+' : ''}${r.lead.toFixed(r.measure === 'agreements' || r.measure === 'performance' ? 1 : 3)}; ${r.power.toFixed(2)}; ${r.in_direction ? (r.n80 ?? '>96') : 'other way'}`;
  const by = (m) => cell(rows.find((r) => r.measure === m));
  return `| ${memory} | ${['average_trust', 'end_trust', 'agreements', 'performance'].map(by).join(' | ')} |`;
}

/** The memory of the grid whose ratio is nearest the paper's (the lower on a tie). */
export function chosenMemory(rows) {
  return rows.reduce((best, r) => (Math.abs(r.ratio - PAPER_RATIO) < Math.abs(best.ratio - PAPER_RATIO) ? r : best)).memory;
}

/** The binary's default memory, as `trustaware check` reports it when given none. */
export function binaryDefault(bin = BIN) {
  const c = JSON.parse(execFileSync(bin, ['check', '--study', DEFAULT, '--format', 'json', ...CALIBRATION_ARGS],
    { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 1 << 26 }));
  return c.trust_memory;
}

function main() {
  const started = Date.now();
  const dir = mkdtempSync(join(tmpdir(), 'ta-memory-'));
  let calibration;
  try {
    const file = paperProtocol(dir);
    calibration = CALIBRATION_GRID.map((m) => calibrationRow(file, m));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
  const chosen = chosenMemory(calibration);
  const binary = binaryDefault();
  if (binary !== chosen) {
    throw new Error(`the calibration picks trust memory ${chosen}, the binary's default (trustaware::sim::TRUST_MEMORY) is ${binary}: change one`);
  }
  const power = POWER_GRID.map((m) => powerRows(m));
  const csv = [CSV_HEADER, ...calibration.flatMap(calibrationCsv), ...power.flat().map(powerCsv)];
  writeFileSync(CSV, csv.join('\n') + '\n');
  const block = [
    '<!-- trust-memory:begin (written by scripts/memory-table.mjs) -->',
    `The paper's ratio: ${f3(PAPER_RATIO)}. The paper's protocol, 2,400 simulated people per memory (means of non-learner / non-adaptive / adaptive):`,
    '',
    '| memory | average trust | end-of-mission trust | lead on average / lead at the end |',
    '|---|---|---|---|',
    ...calibration.map((r) => calibrationLine(r, chosen)),
    '',
    'The default study at each memory, 150 simulated studies per N (each cell as in the design table: the adaptive learner\'s lead over the better fixed agent, the directional power at N = 24, the smallest N reaching 80%):',
    '',
    '| memory | average trust | end-of-mission trust | agreements | performance |',
    '|---|---|---|---|---|',
    ...POWER_GRID.map((m, i) => powerLine(m, power[i])),
    '<!-- trust-memory:end -->',
  ].join('\n');
  const doc = join(ROOT, 'docs', 'planning.md');
  const text = readFileSync(doc, 'utf8');
  const re = /<!-- trust-memory:begin[^]*?<!-- trust-memory:end -->/;
  if (!re.test(text)) throw new Error('docs/planning.md has no trust-memory markers');
  writeFileSync(doc, text.replace(re, block));
  process.stderr.write(`memory tables: ${CALIBRATION_GRID.length + POWER_GRID.length} checks in ${((Date.now() - started) / 1000).toFixed(0)} s; default ${chosen}\n`);
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) main();
