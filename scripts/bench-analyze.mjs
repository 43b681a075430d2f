#!/usr/bin/env node
// Benchmark: the whole analysis of a 200-participant export in headless Chromium, as a
// researcher runs it: web/analyze.html from a static server, the file chosen in its file input
// (simulated sessions included, as a pilot's export needs), timed from choosing the file to the
// report shown (the page's status "Report ready" and the report in its frame). Beside it, in
// the same run, the baseline: `trustaware analyze --format html` natively on the same file (wall
// time and max RSS, /usr/bin/time), since this machine's speed varies 4x from day to day and the
// ratio is the figure to read. Memory in the browser, against the file's size: the peak RSS of
// the page's renderer process (VmHWM in /proc: Blink, V8 and the module together, the figure
// comparable with the native max RSS), the analysis module's linear memory after the report
// (wasm memory only grows, so this is its peak; the renderer's peak before the file is chosen
// is printed too, the page's own cost) and the JS heap then (CDP
// Performance.getMetrics; a file's text read by the page is kept outside that heap).
//
//   bash scripts/build && node scripts/bench-analyze.mjs [--runs 3] [--file export.json]
// Without --file, the export is made by the in-silico pilot (docs/benchmarks.md, "Analysis of
// a study's export"). Budgets (docs/benchmarks.md): < 2 s natively, < 5 s in Chromium, memory
// < 10x the file.
import { execFileSync, spawnSync } from 'node:child_process';
import { readFileSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import { join } from 'node:path';
import { BIN, ROOT, WEB, launchBrowser, startStaticServer, tempDir } from '../tests/e2e/harness.mjs';

const arg = (name) => { const i = process.argv.indexOf(name); return i < 0 ? undefined : process.argv[i + 1]; };
const runs = Number(arg('--runs')) || 3;
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const mb = (bytes) => `${(bytes / 1e6).toFixed(1)} MB`;

/** The export: the given file, or the in-silico pilot's 200 participants of the default study. */
function exportFile() {
  const given = arg('--file');
  if (given) return given;
  const path = join(tempDir('trustaware-bench-'), 'pilot200.json');
  const study = join(ROOT, 'web', 'studies', 'default.json');
  writeFileSync(path, execFileSync(BIN, ['pilot', '--study', study, '--participants', '200', '--seed', '7'], { maxBuffer: 1 << 30 }));
  return path;
}

/** One native analysis of `file`: wall seconds and max RSS bytes. */
function native(file) {
  const r = spawnSync('/usr/bin/time', ['-f', '%e %M', BIN, 'analyze', '--include-simulated', '--format', 'html', file], { encoding: 'utf8', maxBuffer: 1 << 30 });
  if (r.status !== 0) throw new Error(`trustaware analyze failed: ${r.stderr}`);
  const [s, kb] = r.stderr.trim().split('\n').at(-1).split(' ').map(Number);
  return { s, rss: kb * 1024 };
}

/** The largest peak RSS (bytes) of the renderer processes under process `root` (this script, which started the browser). */
function rendererPeak(root) {
  const read = (pid, f) => { try { return readFileSync(`/proc/${pid}/${f}`, 'utf8'); } catch { return ''; } };
  const parent = (pid) => Number(read(pid, 'stat').split(') ')[1]?.split(' ')[1] ?? 0);
  const under = (pid) => { for (let p = pid; p > 1; p = parent(p)) if (p === root) return true; return false; };
  let peak = 0;
  for (const pid of readdirSync('/proc').filter((d) => /^\d+$/.test(d)).map(Number)) {
    if (!read(pid, 'cmdline').includes('--type=renderer') || !under(pid)) continue;
    const kb = Number(read(pid, 'status').match(/VmHWM:\s+(\d+)/)?.[1] ?? 0);
    peak = Math.max(peak, kb * 1024);
  }
  return peak;
}

/** One analysis in the page: seconds from choosing the file to the report shown, and memory. */
async function browserRun(browser, url, file) {
  // A context of its own, so the page gets a fresh renderer process (its peak RSS its own).
  const page = await (await browser.newContext()).newPage();
  await page.goto(`${url}/analyze.html`);
  await page.check('#include-simulated');
  await page.evaluate(async () => { await (await import('./pkg-analysis/analysis.js')).default(); });
  // The page's own clock: the file input's change, the status saying the report is ready
  // (read and analyzed), the frame loaded (the report parsed and laid out).
  await page.evaluate(() => {
    const marks = (/** @type {any} */ (window)).benchMarks = {};
    document.getElementById('file').addEventListener('change', () => { marks.chosen = performance.now(); }, { capture: true });
    new MutationObserver(() => {
      if (marks.ready === undefined && document.getElementById('status').textContent.startsWith('Report ready')) marks.ready = performance.now();
    }).observe(document.getElementById('status'), { childList: true, characterData: true, subtree: true });
    document.getElementById('report').addEventListener('load', () => { marks.shown = performance.now(); });
  });
  const before = rendererPeak(process.pid);
  const t0 = Date.now();
  await page.setInputFiles('#file', file);
  // Shown: the status says so and the frame has loaded the report (its onload sizes it).
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Report ready')
    && document.getElementById('report').style.height !== '', null, { timeout: 120000, polling: 20 });
  const s = (Date.now() - t0) / 1000;
  const marks = await page.evaluate(() => (/** @type {any} */ (window)).benchMarks);
  const analyzed = (marks.ready - marks.chosen) / 1000;
  const rendered = (marks.shown - marks.ready) / 1000;
  // The module instance the page used (an ES module is loaded once per page): its memory.
  const wasm = await page.evaluate(async () => (await (await import('./pkg-analysis/analysis.js')).default()).memory.buffer.byteLength);
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Performance.enable');
  const { metrics } = await cdp.send('Performance.getMetrics');
  const heap = metrics.find((m) => m.name === 'JSHeapUsedSize').value;
  const rss = rendererPeak(process.pid);
  await page.context().close();
  return { s, analyzed, rendered, wasm, heap, rss, before };
}

const file = exportFile();
const size = statSync(file).size;
const server = await startStaticServer(WEB);
const browser = await launchBrowser();
const nat = [];
const web = [];
try {
  // Alternating, so a change of load touches both.
  for (let i = 0; i < runs; i++) {
    nat.push(native(file));
    web.push(await browserRun(browser, server.url, file));
    const [n, w] = [nat.at(-1), web.at(-1)];
    console.log(`run ${i + 1}: native ${n.s.toFixed(2)} s (max RSS ${mb(n.rss)}); Chromium ${w.s.toFixed(2)} s (read and analyzed ${w.analyzed.toFixed(2)} s, the report laid out in its frame ${w.rendered.toFixed(2)} s; renderer peak RSS ${mb(w.rss)}, ${mb(w.before)} before the file; wasm memory ${mb(w.wasm)}, JS heap ${mb(w.heap)})`);
  }
} finally {
  await browser.close();
  await server.close();
}
const [ns, ws] = [median(nat.map((r) => r.s)), median(web.map((r) => r.s))];
const most = (key) => Math.max(...web.map((r) => r[key]));
console.log(JSON.stringify({
  file_bytes: size, runs,
  native_s: ns, native_max_rss_bytes: Math.max(...nat.map((r) => r.rss)),
  chromium_s: ws, chromium_to_native: Number((ws / ns).toFixed(2)),
  chromium_analyzed_s: Number(median(web.map((r) => r.analyzed)).toFixed(2)),
  chromium_rendered_s: Number(median(web.map((r) => r.rendered)).toFixed(2)),
  renderer_peak_rss_bytes: most('rss'), renderer_rss_before_file_bytes: most('before'), wasm_memory_bytes: most('wasm'), js_heap_bytes: most('heap'),
  renderer_peak_rss_to_file: Number((most('rss') / size).toFixed(2)),
  renderer_rss_growth_to_file: Number((Math.max(...web.map((r) => r.rss - r.before)) / size).toFixed(2)),
  machine: `${cpus().length} cores, ${cpus()[0]?.model ?? 'unknown CPU'}, load ${loadavg().map((x) => x.toFixed(1)).join(' ')}`,
}, null, 2));
