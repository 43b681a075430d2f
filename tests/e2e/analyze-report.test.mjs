// `trustaware analyze --format html` opened as a researcher opens it: a pilot export (simulated
// participants through web/studies/paper.json, one with a hostile participant id, one session
// left incomplete) rendered by the CLI, loaded into Chromium with every request refused. The page
// must ask for nothing, run nothing, have a titled figure per measure and per-site chart, be
// axe-clean, and lay out on screen and in print (screenshots in tests/e2e/artifacts/). Then the
// same export through web/analyze.html, served as a static site: the report the browser computes
// (web/pkg-analysis) is byte for byte the CLI's, with and without an option, and a file that is
// not an export gets the CLI's message.
//
// Needs target/release/trustaware and web/pkg-analysis (`bash scripts/build`), or TRUSTAWARE_BIN.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import {
  ARTIFACTS, BIN, ROOT, WEB, launchBrowser, seriousA11yViolations, startCollector, startStaticServer, tempDir,
} from './harness.mjs';

const HOSTILE = '<img src=x onerror="window.__pwned=1">';
let browser;
let html;
let report;
let input;
let server;
/** The CLI's output for the export under `flags`. */
const analyze = (format, flags = ['--include-simulated']) => execFileSync(BIN, ['analyze', '-', ...flags, '--format', format],
  { input, encoding: 'utf8', maxBuffer: 1 << 28 });

before(async () => {
  const exported = JSON.parse(execFileSync(BIN, [
    'pilot', '--study', join(ROOT, 'web', 'studies', 'paper.json'), '--participants', '12', '--seed', '5',
  ], { encoding: 'utf8', maxBuffer: 1 << 28 }));
  exported.sessions[0].participant.id = HOSTILE;
  exported.sessions[1].completed = false;
  input = JSON.stringify(exported);
  html = analyze('html');
  report = JSON.parse(analyze('json'));
  browser = await launchBrowser();
  server = await startStaticServer(WEB);
});

after(async () => { await browser?.close(); await server?.close(); });

/** The page loaded with every request refused; resolves to { page, requests }. */
async function open(viewport = { width: 1100, height: 900 }) {
  const page = await browser.newPage({ viewport });
  const requests = [];
  await page.route('**/*', (route) => { requests.push(route.request().url()); return route.abort(); });
  await page.setContent(html, { waitUntil: 'load' });
  return { page, requests };
}

test('the report asks for nothing, runs nothing and shows the hostile id as text', async () => {
  const { page, requests } = await open();
  assert.deepEqual(requests, []);
  assert.equal(await page.evaluate(() => window.__pwned), undefined);
  assert.equal(await page.locator('script, img, iframe, link').count(), 0);
  const names = await page.locator('.multiples h3').allInnerTexts();
  assert.ok(names.some((n) => n.startsWith(HOSTILE)), names.join(' | '));
  assert.equal(await page.title(), `Results of study ${report.study_id}`);
  await page.close();
});

test('each measure has a bar chart, each figure a title, a description and a data table', async () => {
  const { page } = await open();
  assert.equal(await page.locator('svg[id], svg[aria-labelledby^="bar"]').count(), report.measures.length);
  const figures = page.locator('svg[role="img"]');
  const n = await figures.count();
  // bars, trust and agreement per site, a panel per analyzed participant
  assert.equal(n, report.measures.length + 2 + report.per_participant.length);
  for (let i = 0; i < n; i++) {
    const ids = (await figures.nth(i).getAttribute('aria-labelledby')).split(' ');
    for (const id of ids) assert.ok((await page.locator(`[id="${id}"]`).textContent()).length > 0, id);
  }
  assert.equal(await page.locator('details > summary').count(), report.measures.length + 3);
  // The exclusions are counted: one incomplete session skipped.
  const sample = await page.locator('section[aria-labelledby="h-sample"] table').first().innerText();
  assert.match(sample, /Skipped: not completed\s+1/);
  assert.match(sample, new RegExp(`Analyzed \\(one participant per session\\)\\s+${report.participants}`));
  await page.close();
});

test('the report is axe-clean and lays out on screen and in print', async () => {
  const { page } = await open();
  assert.deepEqual((await seriousA11yViolations(page)).map((v) => `${v.id}: ${v.help}`), []);
  // Open every data table: still clean, and nothing wider than the page.
  await page.evaluate(() => document.querySelectorAll('details').forEach((d) => { d.open = true; }));
  assert.deepEqual((await seriousA11yViolations(page)).map((v) => `${v.id}: ${v.help}`), []);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
  assert.ok(overflow <= 0, `the page scrolls sideways by ${overflow}px`);
  await page.evaluate(() => document.querySelectorAll('details').forEach((d) => { d.open = false; }));
  await page.screenshot({ path: join(ARTIFACTS, 'analyze-report.png'), fullPage: true });
  await page.emulateMedia({ media: 'print' });
  assert.equal(await page.locator('details').first().isVisible(), false, 'data tables are left out of print');
  await page.screenshot({ path: join(ARTIFACTS, 'analyze-report-print.png'), fullPage: true });
  const pdf = await page.pdf({ format: 'A4' });
  assert.ok(pdf.length > 10000);
  await page.close();
});

/** web/analyze.html with `file` chosen; resolves to { page, requests } once the status settles. */
async function analyzePage(file, base = server.url) {
  const page = await browser.newPage({ viewport: { width: 1100, height: 900 } });
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(`${base}/analyze.html`);
  await page.setInputFiles('#file', { name: 'export.json', mimeType: 'application/json', buffer: Buffer.from(file) });
  await page.waitForFunction(() => !document.getElementById('status').textContent.startsWith('Reading'));
  return { page, requests };
}

const frameHtml = (page) => page.locator('#report').getAttribute('srcdoc');

test('web/analyze.html computes the CLI\'s report, byte for byte, and is axe-clean', async () => {
  const { page, requests } = await analyzePage(input);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Report ready'));
  // Default options: every pilot session is simulated, so none is analyzed, as in the CLI.
  assert.equal(await frameHtml(page), analyze('html', []));
  await page.check('#include-simulated');
  await page.waitForFunction((want) => document.getElementById('report').getAttribute('srcdoc') === want, html);
  assert.equal(await frameHtml(page), html);
  assert.ok(requests.every((u) => u.startsWith(server.url)), requests.join('\n'));
  const frame = page.frameLocator('#report');
  assert.equal(await frame.locator('svg[aria-labelledby^="bar"]').count(), report.measures.length);
  assert.equal(await page.locator('#download').isVisible(), true);
  assert.deepEqual((await seriousA11yViolations(page)).map((v) => `${v.id}: ${v.help}`), []);
  await page.screenshot({ path: join(ARTIFACTS, 'analyze-page.png') });
  await page.close();
});

test('a file dropped on web/analyze.html is analyzed as a chosen one', async () => {
  const page = await browser.newPage();
  await page.goto(`${server.url}/analyze.html`);
  await page.check('#include-simulated');
  const drop = await page.evaluateHandle((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'export.json', { type: 'application/json' }));
    return dt;
  }, input);
  await page.dispatchEvent('#drop', 'drop', { dataTransfer: drop });
  await page.waitForFunction((want) => document.getElementById('report').getAttribute('srcdoc') === want, html);
  await page.close();
});

test('web/analyze.html says what the CLI says about a file that is not an export', async () => {
  const { page } = await analyzePage('{"rows": []}');
  const message = await page.locator('#status').innerText();
  let cli = '';
  try { execFileSync(BIN, ['analyze', '-'], { input: '{"rows": []}', encoding: 'utf8', stdio: 'pipe' }); } catch (e) { cli = e.stderr; }
  assert.match(message, /sessions/);
  assert.ok(cli.includes(message), `${message} vs ${cli}`);
  assert.equal(await page.locator('#report').isVisible(), false);
  assert.deepEqual((await seriousA11yViolations(page)).map((v) => `${v.id}: ${v.help}`), []);
  await page.close();
});

test('served by the collector, its policy lets the report\'s own style through and nothing else', async () => {
  const collector = await startCollector({ args: ['--db', join(tempDir(), 'db.sqlite')] });
  try {
    const messages = [];
    const { page } = await analyzePage(input, collector.url).then(async (r) => {
      r.page.on('console', (m) => messages.push(m.text()));
      return r;
    });
    await page.check('#include-simulated');
    await page.waitForFunction((want) => document.getElementById('report').getAttribute('srcdoc') === want, html);
    const frame = page.frameLocator('#report');
    // The report's stylesheet applied: its main column is capped (60rem), not the default.
    assert.equal(await frame.locator('main').evaluate((m) => getComputedStyle(m).maxWidth), '960px');
    assert.deepEqual(messages.filter((m) => m.includes('Content Security Policy')), []);
    await page.close();
  } finally {
    await collector.stop();
  }
});

test('web/analyze.html loads the export from a collector with the admin token, and says why when refused', async () => {
  const collector = await startCollector({ args: ['--db', join(tempDir(), 'db.sqlite')] });
  try {
    const page = await browser.newPage();
    await page.goto(`${collector.url}/analyze.html`);
    const requests = [];
    page.on('request', (r) => requests.push(r.url()));
    // A wrong token: refused, in the collector's words, and nothing shown.
    await page.fill('#collector-token', 'not-the-token-0123456789');
    await page.click('#collector-load');
    await page.waitForFunction(() => document.getElementById('status').textContent.includes('refused'));
    assert.match(await page.locator('#status').innerText(), /HTTP 403\): wrong admin token/);
    assert.equal(await page.locator('#report').isVisible(), false);
    // The right token, the address left empty (this page's own collector): the report the CLI
    // writes for the same export (this collector holds no session yet: an empty report).
    const res = await fetch(`${collector.url}/api/v1/export?format=json`, { headers: { authorization: `Bearer ${collector.token}` } });
    const cli = execFileSync(BIN, ['analyze', '--format', 'html', '-'], { input: await res.text(), encoding: 'utf8' });
    await page.fill('#collector-token', collector.token);
    await page.click('#collector-load');
    await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('Report ready'));
    assert.equal(await frameHtml(page), cli);
    // The token went in a header, never in the URL, and nowhere but this collector.
    assert.ok(requests.every((u) => u.startsWith(collector.url) && !u.includes('token')), requests.join('\n'));
    assert.equal(await page.evaluate(() => JSON.stringify({ ...localStorage }) + JSON.stringify({ ...sessionStorage })), '{}{}');
    await page.close();
  } finally {
    await collector.stop();
  }
});

/** The CORS preflight a page of `origin` sends before fetching the export with the admin token. */
const preflight = (collector, origin) => fetch(`${collector.url}/api/v1/export?format=json`, {
  method: 'OPTIONS',
  headers: { origin, 'access-control-request-method': 'GET', 'access-control-request-headers': 'authorization' },
});

test('web/analyze.html on another origin than the collector: loads when the collector allows the origin, says why when not', async () => {
  // The page on a static host (server.url), the collectors elsewhere: one allowing the page's
  // origin (`--allow-origin`), one allowing none.
  const allowing = await startCollector({ args: ['--db', join(tempDir(), 'db.sqlite'), '--allow-origin', server.url] });
  const closed = await startCollector({ args: ['--db', join(tempDir(), 'db.sqlite')] });
  try {
    // The preflight with Authorization: allowed for the listed origin only.
    const ok = await preflight(allowing, server.url);
    assert.ok(ok.status < 300, `preflight HTTP ${ok.status}`);
    assert.equal(ok.headers.get('access-control-allow-origin'), server.url);
    assert.match(ok.headers.get('access-control-allow-headers') ?? '', /authorization/i);
    assert.match(ok.headers.get('access-control-allow-methods') ?? '', /GET/);
    for (const [c, origin] of [[allowing, 'http://127.0.0.1:9'], [closed, server.url]]) {
      const refused = await preflight(c, origin);
      assert.equal(refused.headers.get('access-control-allow-origin'), null, `${origin} at ${c.url}`);
    }

    const page = await browser.newPage();
    await page.goto(`${server.url}/analyze.html`);
    const load = async (url, token) => {
      await page.evaluate(() => { document.getElementById('status').textContent = ''; });
      await page.fill('#collector-url', url);
      await page.fill('#collector-token', token);
      await page.click('#collector-load');
      await page.waitForFunction(() => /^(Report ready|Could not|The collector)/.test(document.getElementById('status').textContent));
      return page.locator('#status').innerText();
    };
    // Allowed: the report the CLI writes for the same export.
    const res = await fetch(`${allowing.url}/api/v1/export?format=json`, { headers: { authorization: `Bearer ${allowing.token}` } });
    const cli = execFileSync(BIN, ['analyze', '--format', 'html', '-'], { input: await res.text(), encoding: 'utf8' });
    assert.match(await load(allowing.url, allowing.token), /^Report ready/);
    assert.equal(await frameHtml(page), cli);
    // The wrong token across origins: the collector's refusal is readable, in its words.
    assert.match(await load(allowing.url, 'not-the-token-0123456789'), /HTTP 403\): wrong admin token/);
    assert.equal(await page.locator('#report').isVisible(), false, 'the earlier report is not left beside the refusal');
    // Not allowed: the page says the collector answered but refuses this origin, and how to allow it.
    const origin = server.url;
    assert.equal(await load(closed.url, closed.token),
      `The collector at ${closed.url} answered but does not allow this page's origin (${origin}): start it with --allow-origin ${origin}.`);
    // Nobody there: the page says it could not reach it.
    await closed.stop();
    assert.equal(await load(closed.url, closed.token), `Could not reach ${closed.url}: is the address right and the collector running?`);
    await page.screenshot({ path: join(ARTIFACTS, 'analyze-cross-origin.png') });
    await page.close();
  } finally {
    await allowing.stop();
    await closed.stop();
  }
});
