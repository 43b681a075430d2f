#!/usr/bin/env node
// Regenerates the paper's simulation figures for docs/reproduction.md: runs each preset of the
// simulation page (web/sim/settings.js) with the native CLI, renders it with the page's own
// plotting code (web/sim/plots.js) at the journal double-column size (7 in) and writes
// docs/figures/<preset>.svg; prints the numbers the document quotes as Markdown tables. The plots
// take the strategies' order and labels from the wasm module, as on the page, so it is loaded
// here too. With `--png DIR` it also writes DIR/<preset>-<size>.png at 300 dpi for every size,
// rendered by Chromium (playwright-core) as the page's PNG download renders them.
//
//   bash scripts/build && node scripts/figures.mjs [--png DIR]
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';
import init from '../web/pkg-analysis/analysis.js';
import { presetSettings, cliCommand } from '../web/sim/settings.js';
import { figuresFor, fmt, forRaster, SIZES } from '../web/sim/plots.js';

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const BIN = join(ROOT, 'target', 'release', 'trustaware');
const OUT = join(ROOT, 'docs', 'figures');
mkdirSync(OUT, { recursive: true });
await init({ module_or_path: readFileSync(join(ROOT, 'web', 'pkg-analysis', 'analysis_bg.wasm')) });
const pngAt = process.argv.indexOf('--png');
const PNG_DIR = pngAt >= 0 ? resolve(process.argv[pngAt + 1] ?? '') : null;
const browser = PNG_DIR ? await launchChromium() : null;
if (PNG_DIR) mkdirSync(PNG_DIR, { recursive: true });

/** Debian's Chromium through playwright-core (scripts/node_modules), as the e2e tests run it. */
async function launchChromium() {
  const { chromium } = createRequire(join(ROOT, 'scripts', 'package.json'))('playwright-core');
  return chromium.launch({
    executablePath: '/usr/bin/chromium', headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
  });
}

/** A figure as a 300 dpi PNG: its pixel-sized SVG, screenshotted at its own size. */
async function writePng(figure, file) {
  const { svg, width, height } = forRaster(figure, 300);
  const page = await browser.newPage({ viewport: { width, height } });
  await page.setContent(`<body style="margin:0">${svg}</body>`);
  await page.locator('svg').screenshot({ path: file });
  await page.close();
}

// preset -> the figure of the page that shows it
const FIGURES = { heatmap: 'heatmap', threat: 'threat', adaptive: 'strategies', 'adaptive-threat': 'threat' };

const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
const pick = (rows, f) => rows.filter(f).map((r) => r.end_trust_mean);

for (const [preset, figureId] of Object.entries(FIGURES)) {
  const s = presetSettings(preset);
  const command = cliCommand(s);
  const args = command.split(' ').slice(1).concat(['--format', 'json', '--quiet']);
  const t0 = Date.now();
  const rows = execFileSync(BIN, args, { encoding: 'utf8', maxBuffer: 1 << 28 })
    .trim().split('\n').map((l) => JSON.parse(l));
  const seconds = (Date.now() - t0) / 1000;
  const figureAt = (size) => {
    const figures = figuresFor(rows, { tooltips: false, size });
    if (figures.length !== 1 || figures[0].id !== figureId) {
      throw new Error(`preset ${preset} gave figures [${figures.map((f) => f.id)}], not only ${figureId}`);
    }
    return figures[0];
  };
  const fig = figureAt('double');
  if (PNG_DIR) for (const size of Object.keys(SIZES)) await writePng(figureAt(size), join(PNG_DIR, `${preset}-${size}.png`));
  const file = join(OUT, `${preset}.svg`);
  writeFileSync(file, `<?xml version="1.0" encoding="UTF-8"?>\n${fig.svg}\n`);
  console.log(`\n## ${preset}: ${rows.length} cells, ${seconds.toFixed(1)} s -> docs/figures/${preset}.svg (${Math.round(fig.svg.length / 1024)} KB)`);
  console.log(`    ${command}`);
  if (preset === 'heatmap') {
    const averse = (w) => w > 0.5;
    console.log('\n| d | aligned, risk-taking | aligned, risk-averse | risk-averse human, risk-taking robot | risk-taking human, risk-averse robot | w_r = 1, w_h in (0.5, 1) |');
    console.log('|---|---|---|---|---|---|');
    for (const d of [0.3, 0.7]) {
      const at = (fr, fh) => fmt(mean(pick(rows, (r) => r.threat_level === d && fr(r.robot_health_weight) && fh(r.human_health_weight))));
      console.log(`| ${d} | ${at((w) => !averse(w), (w) => !averse(w))} | ${at((w) => averse(w) && w < 1, (w) => averse(w))} | ${at((w) => !averse(w), averse)} | ${at(averse, (w) => !averse(w))} | ${at((w) => w === 1, (w) => averse(w) && w < 1)} |`);
    }
  } else if (preset === 'threat' || preset === 'adaptive-threat') {
    const ds = [0, 0.2, 0.4, 0.6, 0.8, 1];
    console.log(`\n| strategy | w_r | w_h | ${ds.map((d) => `d = ${d}`).join(' | ')} |`);
    console.log(`|---|---|---|${ds.map(() => '---').join('|')}|`);
    const keys = [...new Set(rows.map((r) => `${r.strategy}|${r.robot_health_weight}|${r.human_health_weight}`))];
    for (const k of keys) {
      const [st, wr, wh] = k.split('|');
      const v = ds.map((d) => fmt(pick(rows, (r) => `${r.strategy}|${r.robot_health_weight}|${r.human_health_weight}` === k && Math.abs(r.threat_level - d) < 1e-9)[0]));
      console.log(`| ${st} | ${wr} | ${wh} | ${v.join(' | ')} |`);
    }
  } else if (preset === 'adaptive') {
    console.log('\n| d | strategy | mean over w_h < 0.5 | mean over w_h > 0.5 | min over w_h > 0.5 |');
    console.log('|---|---|---|---|---|');
    for (const d of [0.3, 0.7]) {
      for (const st of ['non-adaptive', 'adaptive']) {
        const lo = pick(rows, (r) => r.threat_level === d && r.strategy === st && r.human_health_weight < 0.5);
        const hi = pick(rows, (r) => r.threat_level === d && r.strategy === st && r.human_health_weight > 0.5);
        console.log(`| ${d} | ${st} | ${fmt(mean(lo))} | ${fmt(mean(hi))} | ${fmt(Math.min(...hi))} |`);
      }
    }
  }
}
await browser?.close();
