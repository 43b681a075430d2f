#!/usr/bin/env node
// Benchmark: the paper's whole weight sweep (21 x 21 weights x 2 threat levels x 10 simulated
// humans = 8,820 missions) in headless Chromium through web/sim.html and its workers, as a
// researcher runs it. Prints the page's own timing (click on Run to the last row, including
// worker start-up and wasm instantiation) for `--runs N` runs (default 3) and their median.
//
//   bash scripts/build && node scripts/bench-sim.mjs [--runs 3]
// Budget (docs/benchmarks.md): <= 30 s on this 2-core machine.
import { cpus } from 'node:os';
import { launchBrowser, startStaticServer, WEB } from '../tests/e2e/harness.mjs';

const runs = Number(process.argv[process.argv.indexOf('--runs') + 1]) || 3;
const server = await startStaticServer(WEB);
const browser = await launchBrowser();
const times = [];
try {
  for (let i = 0; i < runs; i++) {
    const page = await browser.newPage();
    await page.goto(`${server.url}/sim.html?preset=heatmap&sims=10`);
    const workers = await page.evaluate(() => navigator.hardwareConcurrency);
    const t0 = Date.now();
    await page.click('#run');
    await page.waitForFunction(() => ['done', 'error'].includes(document.getElementById('status').dataset.state), null, { timeout: 300000 });
    const wall = Date.now() - t0;
    const status = await page.locator('#status').textContent();
    if (!status.startsWith('Done: 8,820 missions')) throw new Error(`unexpected status: ${status}`);
    const cells = await page.locator('rect.cell').count();
    if (cells !== 882) throw new Error(`expected 882 heatmap cells, got ${cells}`);
    const pageMs = Number(await page.locator('#status').getAttribute('data-elapsed-ms'));
    times.push(pageMs / 1000);
    console.log(`run ${i + 1}: ${(pageMs / 1000).toFixed(2)} s in the page (${(wall / 1000).toFixed(2)} s to the plotted figure), ${workers} workers`);
    await page.close();
  }
} finally {
  await browser.close();
  await server.close();
}
times.sort((a, b) => a - b);
const median = times[Math.floor(times.length / 2)];
console.log(`bench-sim: 8,820 missions, median ${median.toFixed(2)} s (${((median / 8820) * 1000).toFixed(3)} ms per mission; `
  + `budget 30 s); ${cpus().length} cores, ${cpus()[0]?.model ?? 'unknown CPU'}`);
