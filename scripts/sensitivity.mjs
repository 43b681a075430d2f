#!/usr/bin/env node
// The sensitivity study of docs/reproduction.md ("Why misalignment matters at low risk"): runs
// `trustaware simulate` under each modelling choice the paper leaves open, one change at a time
// from our default (and a few combinations), and writes
//
//   docs/sensitivity/cells.csv        every cell of every variant (the CLI's columns, plus `variant`)
//   docs/sensitivity/trust-vs-d.svg   aligned against misaligned pairs over d, one panel per variant
//   the checks per variant, as a table between the sensitivity markers of docs/reproduction.md
//
// Everything is seeded (--seed 0), so the same binary writes the same files.
//
//   bash scripts/build && node scripts/sensitivity.mjs    (--check: compare, write nothing)
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const BIN = process.env.TRUSTAWARE_BIN ?? join(ROOT, 'target', 'release', 'trustaware');
/** `--check`: write nothing, and exit 1 naming each file or block the binary would change
 * (tests/e2e/docs-numbers.test.mjs runs it so). */
const CHECK = process.argv.includes('--check');
const stale = [];
/** Writes `text` to `path`, or under --check notes that it differs from what is there. */
function put(path, text) {
  if (!CHECK) { writeFileSync(path, text); return; }
  let old = null;
  try { old = readFileSync(path, 'utf8'); } catch { /* missing: stale */ }
  if (old !== text) stale.push(path);
}
const OUT = join(ROOT, 'docs', 'sensitivity');
mkdirSync(OUT, { recursive: true });

/** The grid every variant runs: the non-adaptive learner, the paper's four regions at 0.1/0.9
 * plus the extreme weight 1 on both sides, d over the whole range. */
const GRID = ['--strategy', 'non-adaptive', '--robot-health-weight', '0.1,0.9,1',
  '--human-health-weight', '0.1,0.9,1', '--threat-level', '0:0.1:1', '--sims', '100', '--seed', '0'];
/** The default study's setting (robot weight 0.7, d = 23/40), both learners over w_h. */
const STUDY = ['--strategy', 'non-adaptive,adaptive', '--robot-health-weight', '0.7',
  '--human-health-weight', '0:0.1:1', '--threat-level', '0.575', '--sims', '100', '--seed', '0'];

/** name -> [what it changes, extra flags]. The first is our default. */
const VARIANTS = [
  ['default', 'our default: observed outcome, ties succeed, kappa 1, Beta ratings, sensor Beta(28,4)/Beta(4,28), H = C = 10', []],
  ['expected-rule', 'the human judges by expected reward at the reading', ['--human-rule', 'expected']],
  ['strict-ties', 'a tie counts as a failure', ['--human-rule', 'observed-strict']],
  ['human-kappa-0.2', 'the human chooses with kappa 0.2 (as the agent assumes)', ['--human-kappa', '0.2']],
  ['human-kappa-5', 'the human chooses with kappa 5 (near-rational)', ['--human-kappa', '5']],
  ['no-rating-noise', 'ratings are the trust mean, no noise', ['--rating-noise', 'none']],
  ['rating-noise-0.2', 'ratings are the mean plus N(0, 0.2) noise', ['--rating-noise', 'normal:0.2']],
  ['prior-x0.25', 'initial trust weighs a quarter as much (alpha0, beta0 x 0.25)', ['--prior-scale', '0.25']],
  ['prior-x4', 'initial trust weighs four times as much (alpha0, beta0 x 4)', ['--prior-scale', '4']],
  ['sharp-sensor', 'a sharper drone: Beta(30,2) / Beta(2,30)', ['--reading-threat', '30,2', '--reading-clear', '2,30']],
  ['blurry-sensor', 'a blurrier drone: Beta(12,4) / Beta(4,12)', ['--reading-threat', '12,4', '--reading-clear', '4,12']],
  ['costs-5-15', 'the page\'s raw units: H = 5 health, C = 15 s', ['--health-cost', '5', '--time-cost', '15']],
  ['costs-15-5', 'health dear: H = 15, C = 5', ['--health-cost', '15', '--time-cost', '5']],
  ['prior-x4-expected', 'firm initial trust and the expected-reward rule', ['--prior-scale', '4', '--human-rule', 'expected']],
  ['prior-x4-sharp', 'firm initial trust and the sharper drone', ['--prior-scale', '4', '--reading-threat', '30,2', '--reading-clear', '2,30']],
  ['posterior-belief', 'the agent believes P(threat | reading, d) under the drone, not the reading itself', ['--threat-belief', 'posterior']],
  ['posterior-blurry', 'the posterior belief with a drone that can be wrong (concentration 8: Beta(6.4,1.6) / Beta(1.6,6.4))', ['--threat-belief', 'posterior', '--reading-threat', '6.4,1.6', '--reading-clear', '1.6,6.4']],
  ['reading-blurry', 'the reading belief with the same drone (concentration 8)', ['--reading-threat', '6.4,1.6', '--reading-clear', '1.6,6.4']],
];

function simulate(args) {
  return execFileSync(BIN, ['simulate', ...args, '--format', 'json', '--quiet'], { encoding: 'utf8', maxBuffer: 1 << 28 })
    .trim().split('\n').map((l) => JSON.parse(l));
}

const near = (a, b) => Math.abs(a - b) < 1e-9;
const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
const f2 = (x) => (Number.isFinite(x) ? x.toFixed(2) : 'n/a');
const at = (rows, wr, wh, d) => rows.find((r) => near(r.robot_health_weight, wr) && near(r.human_health_weight, wh) && near(r.threat_level, d))?.end_trust_mean ?? NaN;
const ALIGNED = [[0.1, 0.1], [0.9, 0.9]];
const MISALIGNED = [[0.1, 0.9], [0.9, 0.1]];
const pairMean = (rows, pairs, d) => mean(pairs.map(([wr, wh]) => at(rows, wr, wh, d)));
const DS = Array.from({ length: 11 }, (_, i) => i / 10);

/** The paper's claims as checks on one variant's grid, with the thresholds we read them by. */
function checks(rows, study) {
  const gap = (d) => pairMean(rows, ALIGNED, d) - pairMean(rows, MISALIGNED, d);
  const alignedMin = Math.min(...DS.map((d) => Math.min(...ALIGNED.map(([r, h]) => at(rows, r, h, d)))));
  const misFall = Math.min(...MISALIGNED.map(([r, h]) => at(rows, r, h, 0.1) - at(rows, r, h, 1)));
  const extreme = mean([0.1, 0.2, 0.3, 0.4].map((d) => at(rows, 1, 0.9, d)));
  const byW = (s) => study.filter((r) => r.strategy === s).sort((a, b) => a.human_health_weight - b.human_health_weight);
  const adaptive = byW('adaptive');
  const nonAdaptive = byW('non-adaptive');
  const lead = adaptive.map((r, i) => r.end_trust_mean - nonAdaptive[i].end_trust_mean);
  const worst = lead.reduce((m, v, i) => (v < lead[m] ? i : m), 0);
  return {
    low_gap: gap(0.3),
    high_gap: gap(0.7),
    aligned_min: alignedMin,
    misaligned_fall: misFall,
    extreme_low_d: extreme,
    adaptive_worst: lead[worst],
    adaptive_worst_at: adaptive[worst].human_health_weight,
    // 1.4: misalignment "not very influential" at low risk: the gap at d = 0.3 under 0.1.
    claim_1_4: gap(0.3) < 0.1,
    // 1.3: much larger at d = 0.7: at least twice the low-risk gap and over 0.3.
    claim_1_3: gap(0.7) > 0.3 && gap(0.7) > 2 * gap(0.3),
    // 2.1: aligned pairs keep trust at every d: never below 0.8.
    claim_2_1: alignedMin >= 0.8,
    // 2.2: misaligned pairs lose trust as d grows: each falls by more than 0.3 from 0.1 to 1.
    claim_2_2: misFall > 0.3,
    // 2.3: both extremely risk-averse (1, 0.9): generally low at low-to-middle d, under 0.5.
    claim_2_3: extreme < 0.5,
    // The paper's user study: the adaptive learner at least as good for every w_h (within 0.02).
    adaptive_never_behind: lead[worst] >= -0.02,
  };
}

/** The adaptive learner against both others in the default study's setting (d = 23/40), over
 * the robot's weight and the cost scale: where is it at least as good for every w_h? */
const SETTINGS = [];
for (const [h, c] of [[10, 10], [15, 5], [5, 15]]) for (const wr of [0.5, 0.7, 0.9]) SETTINGS.push({ h, c, wr });
function settingRow({ h, c, wr }) {
  const rows = simulate(['--strategy', 'non-learner,non-adaptive,adaptive', '--robot-health-weight', String(wr),
    '--human-health-weight', '0:0.1:1', '--threat-level', '0.575', '--sims', '100', '--seed', '0',
    '--health-cost', String(h), '--time-cost', String(c)]);
  const of = (s, w) => rows.find((r) => r.strategy === s && near(r.human_health_weight, w)).end_trust_mean;
  const ws = [...new Set(rows.map((r) => r.human_health_weight))].sort((a, b) => a - b);
  const lead = ws.map((w) => of('adaptive', w) - Math.max(of('non-learner', w), of('non-adaptive', w)));
  const worst = lead.reduce((m, v, i) => (v < lead[m] ? i : m), 0);
  const cells = [0.1, 0.3, 0.5, 0.7, 0.9].map((w) => `${f2(of('non-learner', w))} / ${f2(of('non-adaptive', w))} / ${f2(of('adaptive', w))}`);
  return `| ${h} | ${c} | ${wr} | ${cells.join(' | ')} | ${f2(lead[worst])} (${ws[worst]}) | ${lead[worst] >= -0.02 ? 'yes' : 'no'} |`;
}

const results = [];
const csv = [];
let header = null;
for (const [name, what, flags] of VARIANTS) {
  const t0 = Date.now();
  const rows = simulate([...GRID, ...flags]);
  const study = simulate([...STUDY, ...flags]);
  const c = checks(rows, study);
  results.push({ name, what, flags, rows, c });
  for (const r of [...rows, ...study]) {
    header ??= ['variant', ...Object.keys(r)];
    csv.push([name, ...Object.keys(r).map((k) => r[k])].join(','));
  }
  console.error(`sensitivity: ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
}
put(join(OUT, 'cells.csv'), `${header.join(',')}\n${csv.join('\n')}\n`);

const CLAIMS = [['claim_1_3', '1.3'], ['claim_1_4', '1.4'], ['claim_2_1', '2.1'], ['claim_2_2', '2.2'], ['claim_2_3', '2.3'], ['adaptive_never_behind', 'adaptive']];
const md = [
  `Grid: \`trustaware simulate ${GRID.join(' ')}\`; study setting: \`trustaware simulate ${STUDY.join(' ')}\`; each variant adds its flags.`,
  '',
  '| variant | flags | gap d = 0.3 | gap d = 0.7 | aligned min | misaligned fall | (1, 0.9) at d <= 0.4 | adaptive - non-adaptive, worst (w_h) | claims held |',
  '|---|---|---|---|---|---|---|---|---|',
  ...results.map(({ name, flags, c }) => `| ${name} | ${flags.length ? `\`${flags.join(' ')}\`` : '(none)'} | ${f2(c.low_gap)} | ${f2(c.high_gap)} | ${f2(c.aligned_min)} | ${f2(c.misaligned_fall)} | ${f2(c.extreme_low_d)} | ${f2(c.adaptive_worst)} (${c.adaptive_worst_at}) | ${CLAIMS.filter(([k]) => c[k]).map(([, l]) => l).join(', ') || 'none'} |`),
  '',
];
const settings = [
  '`trustaware simulate --strategy non-learner,non-adaptive,adaptive --robot-health-weight WR --human-health-weight 0:0.1:1 --threat-level 0.575 --sims 100 --seed 0 --health-cost H --time-cost C`; end-of-mission trust, non-learner / non-adaptive / adaptive:',
  '',
  '| H | C | w_r | w_h = 0.1 | 0.3 | 0.5 | 0.7 | 0.9 | adaptive - best other, worst (w_h) | adaptive at least as good (within 0.02) |',
  '|---|---|---|---|---|---|---|---|---|---|',
  ...SETTINGS.map((x) => { const t0 = Date.now(); const row = settingRow(x); console.error(`sensitivity: setting H=${x.h} C=${x.c} w_r=${x.wr} (${((Date.now() - t0) / 1000).toFixed(1)} s)`); return row; }),
];

/** Replaces the block between `<!-- NAME:begin ... -->` and `<!-- NAME:end -->` of docs/reproduction.md. */
function writeBlock(name, lines) {
  const DOC = join(ROOT, 'docs', 'reproduction.md');
  const begin = `<!-- ${name}:begin (written by scripts/sensitivity.mjs) -->`;
  const end = `<!-- ${name}:end -->`;
  const doc = readFileSync(DOC, 'utf8');
  const [head, rest] = doc.split(begin);
  if (rest === undefined || !rest.includes(end)) throw new Error(`docs/reproduction.md lacks the markers ${begin} ... ${end}`);
  const text = `${head}${begin}\n${lines.join('\n').trim()}\n${end}${rest.split(end)[1]}`;
  if (CHECK) { if (text !== doc) stale.push(`docs/reproduction.md (${name})`); } else writeFileSync(DOC, text);
}
writeBlock('sensitivity', md);
writeBlock('adaptive-settings', settings);
put(join(OUT, 'trust-vs-d.svg'), figure(results));
if (CHECK) {
  if (stale.length > 0) {
    console.error(`sensitivity: the binary gives other numbers than ${stale.join(', ')}: run node scripts/sensitivity.mjs`);
    process.exit(1);
  }
  console.error('sensitivity: every table, the cells and the figure are what the binary gives');
} else {
  console.log(md.join('\n'));
}

/** Small multiples: per variant, the mean end-of-mission trust of the aligned and of the
 * misaligned pairs against d, with the d = 0.3 line marked. */
function figure(variants) {
  const cols = 5;
  const pw = 150;
  const ph = 110;
  const m = { l: 34, t: 22, b: 26 };
  const rowsN = Math.ceil(variants.length / cols);
  const W = cols * (pw + m.l + 8) + 10;
  const H = rowsN * (ph + m.t + m.b) + 40;
  const font = 'font-family="Helvetica, Arial, sans-serif"';
  const out = [`<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${W} ${H}" width="${W}" height="${H}" role="img" aria-labelledby="t">`,
    `<title id="t">End-of-mission trust of aligned (blue) and misaligned (orange) weight pairs against the threat level d, one panel per modelling variant</title>`,
    `<rect width="${W}" height="${H}" fill="#fff"/>`];
  variants.forEach(({ name, rows }, i) => {
    const x0 = (i % cols) * (pw + m.l + 8) + m.l;
    const y0 = Math.floor(i / cols) * (ph + m.t + m.b) + m.t;
    const X = (d) => x0 + d * pw;
    const Y = (t) => y0 + (1 - t) * ph;
    out.push(`<text x="${x0 + pw / 2}" y="${y0 - 7}" text-anchor="middle" font-size="11" ${font}>${name}</text>`);
    out.push(`<rect x="${x0}" y="${y0}" width="${pw}" height="${ph}" fill="none" stroke="#999"/>`);
    out.push(`<line x1="${X(0.3)}" y1="${y0}" x2="${X(0.3)}" y2="${y0 + ph}" stroke="#bbb" stroke-dasharray="3 3"/>`);
    for (const t of [0, 0.5, 1]) out.push(`<text x="${x0 - 4}" y="${Y(t) + 3}" text-anchor="end" font-size="9" ${font}>${t}</text>`);
    for (const d of [0, 0.5, 1]) out.push(`<text x="${X(d)}" y="${y0 + ph + 11}" text-anchor="middle" font-size="9" ${font}>${d}</text>`);
    for (const [pairs, colour] of [[ALIGNED, '#0072B2'], [MISALIGNED, '#D55E00']]) {
      const pts = DS.map((d) => `${X(d).toFixed(1)},${Y(pairMean(rows, pairs, d)).toFixed(1)}`).join(' ');
      out.push(`<polyline points="${pts}" fill="none" stroke="${colour}" stroke-width="1.8"/>`);
    }
  });
  const ly = H - 14;
  out.push(`<text x="10" y="${ly}" font-size="11" ${font}><tspan fill="#0072B2">━ aligned pairs (0.1, 0.1), (0.9, 0.9)</tspan>   <tspan fill="#D55E00">━ misaligned pairs (0.1, 0.9), (0.9, 0.1)</tspan>   x: threat level d (dashed: d = 0.3), y: end-of-mission trust</text>`);
  out.push('</svg>');
  return `<?xml version="1.0" encoding="UTF-8"?>\n${out.join('\n')}\n`;
}
