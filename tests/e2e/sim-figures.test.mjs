// The simulation figures (web/sim/plots.js) and the CSV (web/sim/settings.js) under node, on
// sweeps the native CLI runs: each of the paper's presets gives the paper's panel layout and
// only that figure; axes are linear in the values (an uneven grid drawn uneven, ticks at the
// real values); the heatmap has the robot's weight on x and the human's on y; legends are the
// core's strategy labels; the journal sizes are 3.4 in and 7 in wide with text of at least 7 pt;
// the CSV starts with the CLI's own provenance lines. The page itself (PNG download, size
// choice) is in sim.test.mjs.
//
// Needs `bash scripts/build` first (web/pkg-analysis and target/release/trustaware).
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { BIN, WEB } from './harness.mjs';
import init, { strategies } from '../../web/pkg-analysis/analysis.js';
import { cliCommand, presetSettings, toCsv, toSpec } from '../../web/sim/settings.js';
import { figuresFor, SIZES } from '../../web/sim/plots.js';

before(async () => {
  await init({ module_or_path: readFileSync(join(WEB, 'pkg-analysis', 'analysis_bg.wasm')) });
});

/** The CLI's rows (JSON lines) for `args`. */
const cliRows = (args) => execFileSync(BIN, ['simulate', '--quiet', '--format', 'json', ...args], { encoding: 'utf8', maxBuffer: 1 << 28 })
  .trim().split('\n').map((l) => JSON.parse(l));
/** The CLI's rows for a preset of the page, with fewer humans per cell. */
const presetRows = (name, sims = 2) => cliRows(cliCommand({ ...presetSettings(name), sims }).split(' ').slice(2));

const count = (svg, pattern) => (svg.match(pattern) ?? []).length;
const attrs = (svg, cls, attr) => [...svg.matchAll(new RegExp(`<[a-z]+ class="${cls}"[^>]*>`, 'g'))]
  .map(([tag]) => Object.fromEntries([...tag.matchAll(/([\w-]+)="([^"]*)"/g)].map((m) => [m[1], m[2]])))
  .map((a) => (attr ? a[attr] : a));
const capital = (s) => s.charAt(0).toUpperCase() + s.slice(1);
const label = (name) => capital(strategies().find((s) => s.name === name).label);

// preset -> its one figure, its panels and the series in each panel
const LAYOUT = {
  heatmap: { id: 'heatmap', panels: 2, cells: 21 * 21 },
  threat: { id: 'threat', panels: 2, series: 3 },
  adaptive: { id: 'strategies', panels: 2, series: 2 },
  'adaptive-threat': { id: 'threat', panels: 2, series: 2 },
};

for (const [preset, want] of Object.entries(LAYOUT)) {
  test(`preset ${preset}: only the paper's figure, ${want.panels} panels`, () => {
    const figures = figuresFor(presetRows(preset));
    assert.deepEqual(figures.map((f) => f.id), [want.id]);
    const { svg } = figures[0];
    assert.equal(count(svg, /<g class="panel"/g), want.panels);
    if (want.cells) assert.equal(count(svg, /<rect class="cell"/g), want.panels * want.cells);
    if (want.series) assert.equal(count(svg, /<g class="series"/g), want.panels * want.series);
  });
}

test('the trust-vs-d panels are one per human weight, titled by it; the adaptive-vs-threat preset is the paper\'s 0.3 and 0.7', () => {
  const { svg } = figuresFor(presetRows('adaptive-threat'))[0];
  assert.deepEqual(attrs(svg, 'panel', 'data-panel'), ['0.3', '0.7']);
  assert.match(svg, /class="panel-title"[^>]*>Human&#39;s health weight w<tspan[^]*?= 0\.3</);
});

test('an uneven axis is drawn by value: ticks at the real values, points and cells where the values are', () => {
  // Trust against d on 0, 0.1, 0.5, 1.
  const rows = cliRows(['--robot-health-weight', '0.5', '--human-health-weight', '0.3', '--threat-level', '0,0.1,0.5,1', '--sims', '2', '--sites', '5']);
  const [fig] = figuresFor(rows);
  assert.equal(fig.id, 'threat');
  const ticks = attrs(fig.svg, 'tick-x');
  assert.deepEqual(ticks.map((t) => Number(t['data-value'])), [0, 0.1, 0.5, 1]);
  const x = ticks.map((t) => Number(t.x1));
  const at = (v) => x[0] + v * (x[3] - x[0]);
  // Positions are printed to 0.01 pt.
  for (const [i, v] of [[1, 0.1], [2, 0.5]]) assert.ok(Math.abs(x[i] - at(v)) < 0.02, `tick ${v} at ${x[i]}, want ${at(v)}`);
  // The data points (with a tooltip; the legend's marker has none).
  const dots = [...fig.svg.matchAll(/<circle cx="([\d.]+)"[^>]*><title>/g)].map((m) => Number(m[1]));
  assert.deepEqual(dots, x, 'the points sit on the ticks of their values');

  // A heatmap on robot weights 0, 0.1, 0.5, 1: cells span halfway to the neighbours.
  const heat = cliRows(['--robot-health-weight', '0,0.1,0.5,1', '--human-health-weight', '0,0.5,1', '--threat-level', '0.7', '--sims', '1', '--sites', '3']);
  const [hm] = figuresFor(heat);
  assert.equal(hm.id, 'heatmap');
  const cells = attrs(hm.svg, 'cell').filter((c) => c['data-wh'] === '0');
  const widths = cells.map((c) => Number(c.width) - 0.2);
  // Edges -0.05, 0.05, 0.3, 0.75, 1.25: widths in the ratio 0.1 : 0.25 : 0.45 : 0.5.
  [0.1, 0.25, 0.45, 0.5].forEach((w, i) => assert.ok(Math.abs(widths[i] / widths[0] - w / 0.1) < 0.01, `cell ${i}: ${widths}`));
});

test('the heatmap is oriented as the paper\'s: robot\'s weight on x, human\'s on y, top left = risk-averse human with a risk-taking robot', () => {
  const { svg } = figuresFor(presetRows('heatmap', 1))[0];
  assert.match(svg, /<text class="x-label"[^>]*>Robot&#39;s health weight w<tspan[^>]*>r</);
  assert.match(svg, /<text class="y-label"[^>]*>Human&#39;s health weight w<tspan[^>]*>h</);
  const cells = attrs(svg, 'cell').slice(0, 21 * 21);
  const topLeft = cells.reduce((a, c) => (Number(c.x) + Number(c.y) < Number(a.x) + Number(a.y) ? c : a));
  assert.deepEqual([topLeft['data-wr'], topLeft['data-wh']], ['0', '1']);
});

test('legends name the strategies by the core\'s labels, and nothing else when only the strategy varies', () => {
  const { svg } = figuresFor(presetRows('adaptive'))[0];
  const legend = attrs(svg, 'legend-item', 'data-label');
  assert.deepEqual(legend.slice(0, 2), ['non-adaptive', 'adaptive'].map(label));
  assert.ok(!/robot/.test(legend.join(' ')), `no region or robot wording: ${legend}`);
  // Several robot weights and one strategy: the lines are the robot's weights.
  const threat = attrs(figuresFor(presetRows('threat'))[0].svg, 'legend-item', 'data-label');
  assert.deepEqual(threat.slice(0, 3), ['w^r_h = 0.2', 'w^r_h = 0.8', 'w^r_h = 1']);
});

test('journal sizes: 3.4 in and 7 in wide, drawn in points, no text under 7 pt', () => {
  const rows = presetRows('adaptive');
  for (const [size, widthIn] of [['single', 3.4], ['double', 7]]) {
    assert.equal(SIZES[size].widthIn, widthIn);
    const [fig] = figuresFor(rows, { size });
    assert.equal(fig.widthIn, widthIn);
    const [, vw, , w] = fig.svg.match(/viewBox="0 0 ([\d.]+) ([\d.]+)" width="([\d.]+)in"/);
    assert.equal(Number(w), widthIn);
    assert.ok(Math.abs(Number(vw) - widthIn * 72) < 0.1, 'one user unit is one point');
    const sizes = [...fig.svg.matchAll(/font-size="([\d.]+)"/g)].map((m) => Number(m[1]));
    assert.ok(sizes.length > 20);
    assert.ok(Math.min(...sizes) >= 7, `${size}: smallest text ${Math.min(...sizes)} pt`);
  }
});

test('the CSV starts with the CLI\'s provenance lines, then the CLI\'s header', () => {
  const s = { ...presetSettings('adaptive-threat'), sims: 2, sites: 5, seed: 9, kappa: 0.4, discount: 0.8, health_cost: 7, time_cost: 3, group: 'oscillator' };
  const spec = toSpec(s);
  const rows = cliRows(cliCommand(s).split(' ').slice(2));
  const csv = toCsv(rows, spec).split('\n');
  const native = execFileSync(BIN, ['simulate', ...cliCommand(s).split(' ').slice(2), '--quiet'], { encoding: 'utf8' }).split('\n');
  const comments = (lines) => lines.filter((l) => l.startsWith('#'));
  assert.deepEqual(comments(csv), comments(native));
  for (const line of ['# seed: 9', '# kappa: 0.4', '# discount: 0.8', '# health_cost: 7 (reward units)', '# sims: 2',
    '# participants: oscillator of the 45 fitted participants in crate/data/trust-params-bhat2022.json']) {
    assert.ok(csv.includes(line), `missing ${line}`);
  }
  const first = csv.findIndex((l) => !l.startsWith('#'));
  assert.equal(csv[first], native[first]);
  assert.ok(csv.slice(first).every((l) => !l.startsWith('#')));
});
