// The mission screen and the feedback dialog at every window the study supports: from the
// configured minimum (1024x600 CSS pixels) to 3840x2160, at 100% and at browser zoom 125-200%
// (emulated as zoom does it: the viewport is screen / zoom CSS pixels, deviceScaleFactor = zoom).
// At each: every control inside the window and not covered, the page not scrolling, the dialog
// fitting without scrolling inside it, the choice buttons in the same place at two sites whose
// recommendations differ; screenshots of both in tests/e2e/artifacts/. Then: the window made too
// small mid-mission and again (the message names Ctrl+0; the study continues at the same site),
// too small at load, the map's legend, focus after the dialog, and the highlight option.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { launchBrowser, tempDir, WEB } from './harness.mjs';
import { freePort, startCollectorAt, exportJson, until, waitScreen, shot, watchErrors, shortStudy, trackScreens, serverStudy } from './study-helpers.mjs';

const DEFAULT = JSON.parse(readFileSync(join(WEB, 'studies', 'default.json'), 'utf8'));
let browser; let collector;
before(async () => {
  browser = await launchBrowser();
  collector = await startCollectorAt(await freePort(), { db: join(tempDir(), 'db.sqlite'), study: serverStudy({ config: shortStudy(DEFAULT) }) });
});
after(async () => { await browser?.close(); await collector?.stop(); });

/**
 * The short study with a 3-site practice whose seed makes the agent recommend going without
 * the RARV at the first site (the longer text) and using it at the second, so a layout that
 * moved with the text's length would show it.
 */
function layoutConfig(edit = () => {}) {
  const c = shortStudy(DEFAULT);
  c.practice = { ...c.practice, num_sites: 3, threats: 2, seed: 1, strategy: 'non-learner' };
  // A robot that recommends by the drone's reading, so the practice shows both recommendations
  // (the default's robot, at the break-even 0.5, rarely recommends the RARV).
  c.agent = { ...c.agent, robot_health_weight: 0.7 };
  edit(c);
  return c;
}

/** A page of `config` at `screen` CSS pixels and `zoom`, played by the simulated participant up to the practice mission. */
async function toMission(config, { width, height, zoom = 1 }, pid) {
  const context = await browser.newContext({
    viewport: { width: Math.floor(width / zoom), height: Math.floor(height / zoom) }, deviceScaleFactor: zoom,
  });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(config) }));
  await trackScreens(context, { stopSimAt: ['mission'] });
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(`${collector.url}/?PROLIFIC_PID=${pid}-${Date.now()}&simulate=1&speed=20&sim_seed=7`);
  await waitScreen(page, 'mission');
  return { context, page, errors };
}

/** Waits for site `site` to be up for a choice. */
async function atSite(page, site) {
  await page.waitForFunction((s) => {
    const app = document.querySelector('#app');
    return app.dataset.phase === 'decide' && app.dataset.site === String(s);
  }, site);
  await page.waitForTimeout(120); // the drone's and the team's moves (sped up) settle
}

/** For each selector: its box, whether it lies inside the window, and whether it is the element hit at its centre. */
function controls(page, selectors) {
  return page.evaluate((sels) => sels.map((sel) => {
    const el = document.querySelector(sel);
    if (!el) return { sel, missing: true };
    const r = el.getBoundingClientRect();
    const hit = document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2);
    return {
      sel, x: r.x, y: r.y, w: r.width, h: r.height,
      inside: r.width > 0 && r.height > 0 && r.left >= 0 && r.top >= 0 && r.right <= innerWidth + 0.5 && r.bottom <= innerHeight + 0.5,
      onTop: !!hit && (hit === el || el.contains(hit)),
    };
  }), selectors);
}

const MISSION_CONTROLS = ['#choose-use', '#choose-no', '#recommendation', '#threat-level', '#hud-site', '#hud-health', '#hud-time', '#map-legend', 'svg.map'];
const DIALOG_CONTROLS = ['#feedback input[type=range]', '#feedback-continue', '#fb-truth', '#fb-title'];

function assertAllReachable(list, where) {
  for (const c of list) {
    assert.ok(!c.missing, `${where}: ${c.sel} exists`);
    assert.ok(c.inside, `${where}: ${c.sel} inside the window: ${JSON.stringify(c)}`);
    assert.ok(c.onTop, `${where}: ${c.sel} not covered by anything: ${JSON.stringify(c)}`);
  }
}

// The sizes of the issue: common screens at 100%, and zoom as it shrinks the CSS viewport.
const SIZES = [
  { width: 1024, height: 600 }, { width: 1280, height: 720 }, { width: 1366, height: 768 },
  { width: 1920, height: 1080 }, { width: 3840, height: 2160 },
  { width: 1366, height: 768, zoom: 1.25 },
  { width: 1920, height: 1080, zoom: 1.25 }, { width: 1920, height: 1080, zoom: 1.5 }, { width: 1920, height: 1080, zoom: 1.75 },
  { width: 3840, height: 2160, zoom: 1.25 }, { width: 3840, height: 2160, zoom: 1.5 }, { width: 3840, height: 2160, zoom: 1.75 },
  { width: 3840, height: 2160, zoom: 2 },
];
const label = ({ width, height, zoom = 1 }) => `${width}x${height}@${Math.round(zoom * 100)}`;

test('at every size and zoom: the mission and the dialog fit, nothing covered, the buttons stay put', async () => {
  for (const size of SIZES) {
    const name = label(size);
    const { context, page, errors } = await toMission(layoutConfig(), size, `layout-${name}`);
    try {
      await atSite(page, 0);
      const metrics = await page.evaluate(() => {
        const svg = document.querySelector('svg.map');
        const label = svg.querySelector('.site .label');
        return {
          fits: document.documentElement.scrollHeight <= innerHeight && document.documentElement.scrollWidth <= innerWidth,
          rootPx: parseFloat(getComputedStyle(document.documentElement).fontSize),
          buttonPx: parseFloat(getComputedStyle(document.querySelector('#choose-use')).fontSize),
          labelPx: label.getBoundingClientRect().height,
          mapH: svg.getBoundingClientRect().height, innerHeight, innerWidth,
          recommended: [...document.querySelectorAll('.choice-btn.recommended')].map((b) => b.id),
          recommendation: document.querySelector('#app').dataset.recommendation,
        };
      });
      await shot(page, `layout-${name}-mission`);
      assert.ok(metrics.fits, `${name}: the mission screen does not scroll: ${JSON.stringify(metrics)}`);
      assert.ok(metrics.buttonPx >= 15, `${name}: button text at least 15 CSS px: ${metrics.buttonPx}`);
      if (metrics.innerWidth >= 3000) assert.ok(metrics.rootPx >= 24, `${name}: text grows on a 4K window: ${metrics.rootPx}px`);
      assert.ok(metrics.labelPx >= 8, `${name}: site numbers on the map legible: ${metrics.labelPx}px`);
      assert.ok(metrics.mapH >= 0.45 * metrics.innerHeight, `${name}: the map keeps a good share of the height: ${metrics.mapH} of ${metrics.innerHeight}`);
      assert.equal(metrics.recommendation, '0', 'the first practice site recommends going without the RARV (the longer text)');
      assert.deepEqual(metrics.recommended, ['choose-no'], `${name}: the recommended button is highlighted`);
      const first = await controls(page, MISSION_CONTROLS);
      assertAllReachable(first, `${name} mission`);

      await page.keyboard.press('u');
      await page.waitForSelector('#feedback[open]');
      await page.waitForTimeout(80);
      await shot(page, `layout-${name}-feedback`);
      const dialog = await page.evaluate(() => {
        const d = document.querySelector('#feedback');
        const r = d.getBoundingClientRect();
        const inDialog = [...d.querySelectorAll('input, button')].every((el) => {
          const b = el.getBoundingClientRect();
          return b.top >= r.top && b.bottom <= r.bottom && b.left >= r.left && b.right <= r.right;
        });
        return { scrollH: d.scrollHeight, clientH: d.clientHeight, inDialog, inside: r.top >= 0 && r.bottom <= innerHeight && r.left >= 0 && r.right <= innerWidth };
      });
      assert.ok(dialog.scrollH <= dialog.clientH, `${name}: the dialog does not scroll: ${JSON.stringify(dialog)}`);
      assert.ok(dialog.inDialog && dialog.inside, `${name}: the dialog and its controls are inside the window: ${JSON.stringify(dialog)}`);
      assertAllReachable(await controls(page, DIALOG_CONTROLS), `${name} dialog`);

      await page.keyboard.press('ArrowRight'); // focus is on the trust slider
      await page.click('#feedback-continue');
      assert.equal(await page.evaluate(() => document.activeElement?.id), 'choices', `${name}: focus returns to the choice`);
      await atSite(page, 1);
      assert.equal(await page.evaluate(() => document.querySelector('#app').dataset.recommendation), '1', 'the second site recommends the RARV');
      const second = await controls(page, MISSION_CONTROLS);
      assertAllReachable(second, `${name} mission, site 2`);
      for (const sel of ['#choose-use', '#choose-no']) {
        const a = first.find((c) => c.sel === sel); const b = second.find((c) => c.sel === sel);
        for (const k of ['x', 'y', 'w', 'h']) assert.ok(Math.abs(a[k] - b[k]) < 0.5, `${name}: ${sel} ${k} stays (${a[k]} then ${b[k]})`);
      }
      assert.deepEqual(errors, [], `${name}: no page errors`);
    } finally {
      await context.close();
    }
  }
});

test('made too small mid-mission (zoom or resize): the message names Ctrl+0, the study waits and continues at the same site', async () => {
  const pid = `guard-${Date.now()}`;
  const { context, page, errors } = await toMission(layoutConfig(), { width: 1280, height: 720 }, pid);
  try {
    await atSite(page, 0);
    await page.keyboard.press('n');
    await page.waitForSelector('#feedback[open]');
    await page.keyboard.press('ArrowRight'); await page.keyboard.press('ArrowRight'); // 54
    await page.click('#feedback-continue');
    await atSite(page, 1);
    const before = await page.evaluate(() => ({ id: document.querySelector('#app').dataset.screenId, site: document.querySelector('#hud-site').textContent }));

    // 1280x720 at 125% zoom: 1024x576 CSS pixels, below the 600 the study needs.
    await page.setViewportSize({ width: 1024, height: 576 });
    await page.waitForSelector('#size-guard[open]');
    await shot(page, 'layout-too-small-mission');
    const text = await page.textContent('#size-guard');
    assert.match(text, /Ctrl\s*\+\s*0/, 'the message says Ctrl+0');
    assert.match(text, /Cmd\s*\+\s*0/, 'and Cmd+0 on a Mac');
    assert.match(text, /1024 × 600/, 'the size the study needs');
    assert.match(text, /1024 × 576/, 'the window\'s size now');
    assert.equal(await page.evaluate(() => document.activeElement?.closest('#size-guard') !== null), true, 'focus is in the message');
    const covered = await controls(page, ['#choose-use']);
    assert.equal(covered[0].onTop, false, 'the message covers the buttons');
    const clockWhileCovered = await page.textContent('#hud-time');
    await page.keyboard.press('u'); // must not choose behind the message
    await page.waitForTimeout(1600);
    assert.equal(await page.evaluate(() => document.querySelector('#app').dataset.phase), 'decide', 'U did nothing while the message showed');
    // The participant cannot see the study: the deciding clock stands still (hidden_tab: pause).
    assert.equal(await page.textContent('#hud-time'), clockWhileCovered, 'the mission clock stopped under the message');

    // Larger again: the study is where it was, the same screen (no restart) and site.
    await page.setViewportSize({ width: 1280, height: 720 });
    await page.waitForSelector('#size-guard', { state: 'hidden' });
    const after = await page.evaluate(() => ({ id: document.querySelector('#app').dataset.screenId, site: document.querySelector('#hud-site').textContent }));
    assert.deepEqual(after, before, 'same screen, same site');
    assertAllReachable(await controls(page, ['#choose-use', '#choose-no']), 'after the message');

    // Too small with the feedback dialog open: the message is above it; the rating is kept.
    await page.keyboard.press('u');
    await page.waitForSelector('#feedback[open]');
    await page.keyboard.press('ArrowLeft'); // 48
    await page.setViewportSize({ width: 960, height: 540 }); // 1920x1080 at 200%
    await page.waitForSelector('#size-guard[open]');
    await shot(page, 'layout-too-small-feedback');
    assert.equal((await controls(page, ['#feedback-continue']))[0].onTop, false, 'the message is above the feedback dialog');
    await page.setViewportSize({ width: 1280, height: 720 });
    await page.waitForSelector('#size-guard', { state: 'hidden' });
    assert.equal(await page.inputValue('#feedback input[type=range]'), '48', 'the slider kept its value');
    assert.equal(await page.isEnabled('#feedback-continue'), true);
    assertAllReachable(await controls(page, ['#feedback-continue']), 'the dialog after the message');
    await page.click('#feedback-continue');
    await atSite(page, 2);
    assert.deepEqual(errors, []);

    // Recorded: the window was too small, then large enough.
    await until(async () => {
      const s = (await exportJson(collector)).sessions.find((x) => x.participant.id.startsWith(pid));
      const names = s?.records.filter((r) => r.kind === 'event').map((r) => r.data.name) ?? [];
      return names.filter((n) => n === 'window_too_small').length === 2 && names.filter((n) => n === 'window_large_enough').length === 2
        && names.includes('clock_paused');
    }, { ms: 15000, what: 'the window_too_small / window_large_enough events' });
  } finally {
    await context.close();
  }
});

test('too small at load: the message shows over the study, which starts once the window is large enough', async () => {
  const c = layoutConfig((x) => { delete x.min_screen; }); // the default minimum, 1024x600
  const context = await browser.newContext({ viewport: { width: 1024, height: 576 }, deviceScaleFactor: 1.25 });
  await context.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(c) }));
  const page = await context.newPage();
  try {
    await page.goto(`${collector.url}/?PROLIFIC_PID=load-small-${Date.now()}`);
    await page.waitForSelector('#size-guard[open]');
    await waitScreen(page, 'consent');
    await shot(page, 'layout-too-small-load');
    assert.match(await page.textContent('#size-guard'), /Ctrl\s*\+\s*0.*1024 × 600.*1024 × 576/s);
    assert.equal((await controls(page, ['#consent-agree']))[0].onTop, false, 'consent cannot be given behind the message');
    await page.setViewportSize({ width: 1280, height: 720 });
    await page.waitForSelector('#size-guard', { state: 'hidden' });
    await page.click('#consent-agree');
    await waitScreen(page, 'questionnaire');
  } finally {
    await context.close();
  }
});

test('the legend names every marker, drawn as the map draws it', async () => {
  const { context, page } = await toMission(layoutConfig(), { width: 1280, height: 720 }, 'legend');
  try {
    await atSite(page, 0);
    const items = await page.$$eval('#map-legend li', (lis) => lis.map((li) => li.textContent.trim()));
    for (const t of ['Current site', 'Not searched yet', 'Searched: no threat', 'Searched: threat', 'the RARV was used', 'Your team', 'Drone', 'Route']) {
      assert.ok(items.some((i) => i.includes(t)), `the legend has "${t}": ${JSON.stringify(items)}`);
    }
    // Each swatch looks like its marker on the map (same fill and outline).
    const look = (sel) => page.evaluate((q) => {
      const el = document.querySelector(q);
      if (!el) return null;
      const cs = getComputedStyle(el);
      return { fill: cs.fill, stroke: cs.stroke, width: cs.strokeWidth };
    }, sel);
    assert.deepEqual(await look('#map-legend .site.current .dot'), await look('svg.map .site.current .dot'));
    assert.deepEqual(await look('#map-legend .site.upcoming .dot'), await look('svg.map .site.upcoming:not(.current) .dot'));
    assert.deepEqual(await look('#map-legend .team path'), await look('svg.map .team path'));
    assert.deepEqual(await look('#map-legend .drone line'), await look('svg.map .drone line'));
    await page.keyboard.press('u'); // site 1 searched with the RARV
    await page.waitForSelector('#feedback[open]');
    await page.keyboard.press('ArrowRight');
    await page.click('#feedback-continue');
    await atSite(page, 1);
    const done = await page.evaluate(() => document.querySelector('svg.map [data-site="0"]').getAttribute('class'));
    const kind = done.includes('threat') ? 'threat' : 'clear';
    const legendKind = await look(`#map-legend .site.done.${kind} .dot`);
    const legendRarv = await look('#map-legend .site.rarv .dot');
    const site0 = await look('svg.map [data-site="0"] .dot');
    assert.deepEqual([site0.fill, site0.stroke], [legendKind.fill, legendKind.stroke], `the searched site (${kind}) is coloured as the legend says`);
    assert.equal(site0.width, legendRarv.width, 'the RARV site has the legend\'s thick ring');
    assert.notEqual(legendKind.width, legendRarv.width, 'and the ring is thicker than a site searched without it');
    // Tab from the choice group reaches the first button.
    await page.evaluate(() => document.querySelector('#choices').focus());
    await page.keyboard.press('Tab');
    assert.equal(await page.evaluate(() => document.activeElement?.id), 'choose-use');
  } finally {
    await context.close();
  }
});

test('mission_display.highlight_recommendation: false shows no highlight; a wrong type is named', async () => {
  const { context, page } = await toMission(layoutConfig((c) => { c.mission_display = { highlight_recommendation: false }; }), { width: 1280, height: 720 }, 'nohl');
  try {
    await atSite(page, 0);
    const b = await page.evaluate(() => [...document.querySelectorAll('.choice-btn')].map((el) => ({ cls: el.className, border: getComputedStyle(el).borderColor, shadow: getComputedStyle(el).boxShadow })));
    assert.ok(b.every((x) => !x.cls.includes('recommended')), JSON.stringify(b));
    assert.equal(b[0].border, b[1].border, 'both buttons look the same');
    assert.equal(b[0].shadow, b[1].shadow);
    assert.match(await page.textContent('#recommendation'), /The agent recommends: Go without the RARV/, 'the recommendation is still given in words');
  } finally {
    await context.close();
  }
  const bad = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  try {
    const c = layoutConfig((x) => { x.mission_display = { highlight_recommendation: 'yes', colour: 1 }; x.min_screen.width = 'wide'; });
    await bad.route('**/studies/default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(c) }));
    const p = await bad.newPage();
    await p.goto(`${collector.url}/`);
    await waitScreen(p, 'config-errors');
    const rows = await p.$$eval('.problems tbody tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));
    const reason = (f) => rows.find((r) => r[0] === f)?.[1];
    assert.match(reason('mission_display.highlight_recommendation') ?? '', /true or false/, JSON.stringify(rows));
    assert.match(reason('mission_display.colour') ?? '', /unknown field/);
    assert.match(reason('min_screen.width') ?? '', /number/);
  } finally {
    await bad.close();
  }
});
