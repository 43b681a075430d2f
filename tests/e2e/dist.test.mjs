// The release bundle (scripts/dist) as a researcher without Rust meets it: dist/ holds the site's
// zip, the native binary and their checksums (checked here with node's own SHA-256); the zip
// unpacked into an empty directory and served by a plain static file server (the harness's, not
// `trustaware serve`) runs a whole simulated study to the completion screen with the download
// endpoint, and the simulation page runs a small sweep. The version the page shows and records in
// session_meta.app_version is crate/Cargo.toml's.
//
// Needs `bash scripts/dist` first (scripts/test runs it).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT, launchBrowser, startStaticServer, tempDir } from './harness.mjs';
import { shortStudy, waitScreen, shot, watchErrors } from './study-helpers.mjs';

const DIST = join(ROOT, 'dist');
// The [package] version, read here independently of the build (the first `version =` line).
const VERSION = readFileSync(join(ROOT, 'crate', 'Cargo.toml'), 'utf8').match(/^version = "([^"]+)"/m)[1];
const SITE = `trustaware-web-${VERSION}`;
const sha256 = (file) => createHash('sha256').update(readFileSync(file)).digest('hex');

let browser; let server; let root;
before(async () => {
  assert.ok(existsSync(join(DIST, `${SITE}.zip`)), `run \`bash scripts/dist\` first (no dist/${SITE}.zip)`);
  const dir = tempDir('trustaware-dist-');
  execFileSync('unzip', ['-q', join(DIST, `${SITE}.zip`), '-d', dir]);
  root = join(dir, SITE);
  server = await startStaticServer(root);
  browser = await launchBrowser();
});
after(async () => { await browser?.close(); await server?.close(); });

test('dist/ holds the zip and the native binary with checksums that match, and the binary is this version', () => {
  const sums = readFileSync(join(DIST, 'SHA256SUMS'), 'utf8').trim().split('\n').map((l) => l.split(/\s+/));
  const names = sums.map(([, name]) => name);
  assert.equal(names[0], `${SITE}.zip`);
  assert.match(names[1], new RegExp(`^trustaware-${VERSION.replaceAll('.', '\\.')}-[a-z0-9_]+-`), 'the binary is named with the version and target');
  assert.deepEqual(readdirSync(DIST).sort(), [...names, `${names[1]}.sha256`, 'SHA256SUMS'].sort(), 'nothing else in dist/');
  for (const [hash, name] of sums) assert.equal(hash, sha256(join(DIST, name)), `${name}'s checksum`);
  assert.equal(readFileSync(join(DIST, `${names[1]}.sha256`), 'utf8'), `${sums[1][0]}  ${names[1]}\n`);
  assert.equal(execFileSync(join(DIST, names[1]), ['--version'], { encoding: 'utf8' }).trim(), `trustaware ${VERSION}`);
});

test('the zip holds the site with the built module and a README, without the test-only files', () => {
  for (const f of ['index.html', 'sim.html', 'studies/default.json', 'studies/paper.json', 'pkg/trustaware.js', 'pkg/trustaware_bg.wasm', 'app/main.js', 'sim/worker.js',
    'analyze.html', 'analyze/main.js', 'pkg-analysis/analysis.js', 'pkg-analysis/analysis_bg.wasm',
    'jspsych/plugin-trustaware-mission.js', 'jspsych/jspsych-global.js', 'examples/jspsych/index.html', 'examples/jspsych/experiment.js']) {
    assert.ok(existsSync(join(root, f)), `${f} in the zip`);
  }
  for (const f of ['bench.html', 'bench', 'pkg/types.d.ts', 'pkg/trustaware.d.ts', 'pkg/package.json', 'pkg-analysis/analysis.d.ts']) {
    assert.ok(!existsSync(join(root, f)), `${f} is not in the zip`);
  }
  const readme = readFileSync(join(root, 'README.txt'), 'utf8');
  assert.match(readme, new RegExp(`trustaware-web ${VERSION.replaceAll('.', '\\.')}`));
  assert.match(readme, /studies\/default\.json, field "endpoint"/, 'says where to set the endpoint');
  assert.match(readme, /--allow-origin/);
  assert.ok(!readme.includes('@VERSION@'));
});

test('from a plain static server: a whole simulated study reaches the completion screen, showing and recording the version', async () => {
  const config = shortStudy(JSON.parse(readFileSync(join(root, 'studies', 'default.json'), 'utf8')));
  config.endpoint = { type: 'download' };
  const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, acceptDownloads: true });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  const page = await context.newPage();
  const errors = watchErrors(page);
  const downloaded = page.waitForEvent('download', { timeout: 60000 });
  await page.goto(`${server.url}/?simulate=1&speed=200&sim_seed=31&participant=dist-01`);
  const file = JSON.parse(readFileSync(await (await downloaded).path(), 'utf8'));
  await waitScreen(page, 'completion');
  assert.equal(await page.textContent('#completion-code'), 'SHORT-CODE');
  const shown = await page.textContent('#app-version');
  assert.equal(shown, `trustaware-web ${VERSION}`, 'the page shows the crate version');
  assert.ok(await page.isVisible('#app-version'));
  const meta = file.records.filter((r) => r.kind === 'session_meta');
  assert.ok(meta.length >= 1);
  for (const m of meta) assert.equal(m.data.app_version, shown, 'session_meta.app_version');
  assert.equal(file.records.filter((r) => r.kind === 'mission_summary').length, 3, 'the three missions were played');
  await shot(page, 'dist-completion');
  assert.deepEqual(errors, []);
  await context.close();
});

test('from a plain static server: the simulation page runs a small sweep', async () => {
  const context = await browser.newContext({ viewport: { width: 1200, height: 900 } });
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${server.url}/sim.html?preset=custom&wr=0,1&wh=0,1&d=0.7&sims=2&sites=8&seed=3`);
  await page.click('#run');
  await page.waitForFunction(() => ['done', 'error', 'cancelled'].includes(document.getElementById('status').dataset.state), null, { timeout: 60000 });
  assert.equal(await page.locator('#status').getAttribute('data-state'), 'done', await page.locator('#status').textContent());
  assert.deepEqual(errors, []);
  await context.close();
});
