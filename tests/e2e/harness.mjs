// Shared harness for the end-to-end tests (node --test tests/e2e/): starts the real collector
// (`trustaware serve`) or a plain static server on a free loopback port, and Debian's Chromium
// through playwright-core. Screenshots go to tests/e2e/artifacts/ (not committed).
import { spawn } from 'node:child_process';
import { createServer } from 'node:http';
import { existsSync, mkdtempSync, mkdirSync, readFileSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, extname, join, normalize, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';
import { before, after } from 'node:test';
import assert from 'node:assert/strict';

const here = dirname(fileURLToPath(import.meta.url));
export const ROOT = resolve(here, '..', '..');
export const WEB = join(ROOT, 'web');
// TRUSTAWARE_BIN runs the suites against another build (a worktree's own target dir).
export const BIN = process.env.TRUSTAWARE_BIN ?? join(ROOT, 'target', 'release', 'trustaware');
export const ARTIFACTS = join(here, 'artifacts');
mkdirSync(ARTIFACTS, { recursive: true });

const require = createRequire(join(ROOT, 'scripts', 'package.json'));
export const { chromium } = require('playwright-core');
export const AXE_PATH = require.resolve('axe-core/axe.min.js');

export const CHROMIUM_ARGS = [
  '--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic',
];

/** Debian's Chromium, headless, with the flags this machine needs. */
export async function launchBrowser() {
  return chromium.launch({ executablePath: '/usr/bin/chromium', headless: true, args: CHROMIUM_ARGS });
}

/** A fresh temporary directory. */
export function tempDir(prefix = 'trustaware-e2e-') {
  return mkdtempSync(join(tmpdir(), prefix));
}

/**
 * Starts `trustaware serve` on `port` (default: a free one) with `args` (e.g. ['--db', path]);
 * resolves to { url, process, stop(signal), output() } once it prints its URL. The admin token
 * is `token`. Restarting on the same port and database is what a real server restart looks like.
 */
export function startCollector({ args = [], token = 'e2e-admin-token-0123456789', env = {}, port = 0 } = {}) {
  return new Promise((resolvePromise, reject) => {
    const child = spawn(BIN, ['serve', '--addr', `127.0.0.1:${port}`, '--web', WEB, ...args], {
      env: { ...process.env, TRUSTAWARE_ADMIN_TOKEN: token, ...env },
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let out = '';
    const timer = setTimeout(() => {
      child.kill('SIGKILL');
      reject(new Error(`trustaware serve printed no URL within 15 s:\n${out}`));
    }, 15000);
    const onData = (chunk) => {
      out += chunk;
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+/);
      if (m && timer) {
        clearTimeout(timer);
        resolvePromise({
          url: m[0],
          process: child,
          token,
          output: () => out,
          stop: (signal = 'SIGTERM') => new Promise((done) => {
            if (child.exitCode !== null || child.signalCode !== null) return done();
            child.once('exit', () => done());
            child.kill(signal);
          }),
        });
      }
    };
    child.stdout.on('data', onData);
    child.stderr.on('data', onData);
    child.once('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`trustaware serve exited (${code}) before printing a URL:\n${out}`));
    });
  });
}

const MIME = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8',
  '.json': 'application/json', '.wasm': 'application/wasm', '.svg': 'image/svg+xml',
  '.png': 'image/png',
};

/**
 * A plain static file server for `root` on a free loopback port, as a static host (GitHub
 * Pages, a university server) would serve it; resolves to { url, close() }. `headers` are added
 * to every response (the benchmark sends COOP/COEP for a 5 us performance.now()).
 */
export function startStaticServer(root = WEB, headers = {}) {
  const base = resolve(root);
  const server = createServer((req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    let file = normalize(join(base, path));
    if (!file.startsWith(base)) { res.writeHead(403).end(); return; }
    try {
      if (statSync(file).isDirectory()) file = join(file, 'index.html');
      const body = readFileSync(file);
      res.writeHead(200, { 'content-type': MIME[extname(file)] ?? 'application/octet-stream', ...headers });
      res.end(body);
    } catch {
      res.writeHead(404).end('not found');
    }
  });
  return new Promise((done) => {
    server.listen(0, '127.0.0.1', () => {
      done({ url: `http://127.0.0.1:${server.address().port}`, close: () => new Promise((r) => server.close(r)) });
    });
  });
}

/**
 * Registers (node:test's before and after) a static server of web/ and a browser for the
 * suite, checking first that `built` (a path under web/) exists. Returns `open(path,
 * viewport)`: `openPage` of the site's `path` (e.g. `/sim.html?view=plan`).
 */
export function staticSiteSuite(built) {
  let server;
  let browser;
  before(async () => {
    assert.ok(existsSync(join(WEB, built)), 'run `bash scripts/build` first');
    server = await startStaticServer(WEB);
    browser = await launchBrowser();
  });
  after(async () => {
    await browser?.close();
    await server?.close();
  });
  return (path, viewport) => openPage(browser, `${server.url}${path}`, viewport);
}

/**
 * A fresh context and page of `browser` at `url` (downloads accepted, `viewport` in pixels),
 * with `errors` collecting the page's uncaught errors and console errors.
 */
export async function openPage(browser, url, viewport) {
  const context = await browser.newContext({ acceptDownloads: true, viewport });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(url);
  return { page, context, errors };
}

/**
 * After a Cancel: every worker of `page` gone (within 5 s), the run button `run` enabled again
 * and the results section `results` still hidden.
 */
export async function assertCancelled(page, run, results) {
  const deadline = Date.now() + 5000;
  while (page.workers().length > 0 && Date.now() < deadline) await new Promise((r) => setTimeout(r, 50));
  assert.equal(page.workers().length, 0, 'every worker terminated');
  assert.equal(await page.locator(run).isDisabled(), false);
  assert.equal(await page.locator(results).isHidden(), true);
}

/** Runs axe-core in `page` and returns violations of impact serious or critical. */
export async function seriousA11yViolations(page) {
  await page.addScriptTag({ path: AXE_PATH });
  const result = await page.evaluate(async () => window.axe.run(document, { resultTypes: ['violations'] }));
  return result.violations.filter((v) => v.impact === 'serious' || v.impact === 'critical');
}
