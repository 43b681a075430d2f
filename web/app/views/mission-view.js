// The mission screen: the 2D map (SVG) with the sites, the current one marked and the drone's
// scan; the recommendation panel; health, time left and site index; the feedback dialog with
// the trust slider. This module owns every selector of the mission screen. Its words are the
// interface strings' (strings.js), its keys the study's `choice_keys`.
import { h, s } from './dom.js';
import { answerSlider } from './slider.js';
import { DEFAULT_CHOICE_KEYS, formatClock, formatNumber, formatPercent, keyLabel, t, tParts } from '../strings.js';

const W = 640; const H = 500;

/** Site positions on the map: a seeded jittered grid walked as a snake, so the route reads. */
export function layoutSites(n, seed) {
  let x = (seed >>> 0) || 1;
  const rand = () => { x ^= x << 13; x >>>= 0; x ^= x >>> 17; x ^= x << 5; x >>>= 0; return x / 4294967296; };
  const cols = Math.ceil(Math.sqrt(n * W / H));
  const rows = Math.ceil(n / cols);
  const cw = (W - 60) / cols; const rh = (H - 60) / rows;
  const out = [];
  for (let i = 0; i < n; i++) {
    const r = Math.floor(i / cols); let c = i % cols;
    if (r % 2 === 1) c = cols - 1 - c;
    out.push({ x: 30 + cw * (c + 0.5) + (rand() - 0.5) * cw * 0.5, y: 30 + rh * (r + 0.5) + (rand() - 0.5) * rh * 0.5 });
  }
  return out;
}

const pct = (x) => formatPercent(Math.round(x * 100) / 100);
// The two choices, named the same on the buttons, in the recommendation, in the feedback
// dialog and in the default study's instructions (web/studies/default.json).
const actionText = (a) => t(a === 1 ? 'action.use' : 'action.without');
const recText = (a) => tParts('panel.recommends', { action: h('strong', {}, actionText(a)) });
/** Whether a key press is the choice key `key` (a letter in either case, or a named key). */
const matches = (ev, key) => (key.length === 1 ? ev.key.toLowerCase() === key.toLowerCase() : ev.key === key);

/** The map's markers, drawn as the map draws them (same shapes, same classes), for the legend. */
const marker = {
  site: (cls) => s('g', { class: `site ${cls}` }, s('circle', { r: cls.includes('current') ? 14 : 11, class: 'dot' })),
  team: () => s('g', { class: 'team' }, s('path', { d: 'M0,-9 L8,7 L-8,7 Z' })),
  drone: () => s('g', { class: 'drone' },
    s('line', { x1: -9, y1: -9, x2: 9, y2: 9 }), s('line', { x1: -9, y1: 9, x2: 9, y2: -9 }),
    ['-9,-9', '9,9', '-9,9', '9,-9'].map((c) => { const [cx, cy] = c.split(','); return s('circle', { cx, cy, r: 4 }); })),
  route: () => s('polyline', { class: 'route', points: '-15,0 15,0' }),
};

export class MissionView {
  /**
   * @param {HTMLElement} root  the main region
   * @param {object} screens    the ScreensView (mounts the screen)
   * @param {{highlightRecommendation?: boolean, keys?: {use: string, without: string}}} [o]
   *   config mission_display (outline the recommended button) and the study's choice keys
   */
  constructor(root, screens, { highlightRecommendation = true, keys = DEFAULT_CHOICE_KEYS } = {}) {
    this.root = root;
    this.screens = screens;
    this.highlight = highlightRecommendation;
    this.keys = keys;
    this.onKey = null;
  }

  /** Builds the mission screen for `mission` ({title, numSites, seed, initialHealth, timeLimit, searchTimes}). */
  open(m) {
    this.m = m;
    this.points = layoutSites(m.numSites, m.seed);
    const route = s('polyline', { class: 'route', points: this.points.map((p) => `${p.x.toFixed(1)},${p.y.toFixed(1)}`).join(' ') });
    this.siteEls = this.points.map((p, i) => s('g', { class: 'site upcoming', transform: `translate(${p.x.toFixed(1)} ${p.y.toFixed(1)})`, 'data-site': i },
      s('circle', { r: 11, class: 'dot' }), s('text', { class: 'label', y: 4 }, String(i + 1))));
    this.scan = s('g', { class: 'scan', 'aria-hidden': 'true' }, s('circle', { r: 14, class: 'ring r1' }), s('circle', { r: 14, class: 'ring r2' }));
    this.drone = marker.drone(); this.drone.setAttribute('aria-hidden', 'true');
    this.team = marker.team(); this.team.setAttribute('aria-hidden', 'true');
    this.svg = s('svg', { viewBox: `0 0 ${W} ${H}`, class: 'map', role: 'img', 'aria-labelledby': 'map-title map-desc' },
      s('title', { id: 'map-title' }, t('map.title')),
      s('desc', { id: 'map-desc' }, t('map.desc', { num_sites: m.numSites })),
      s('rect', { x: 0, y: 0, width: W, height: H, class: 'ground', rx: 8 }),
      s('g', { class: 'blocks' }, this.blocks()),
      route, this.siteEls, this.scan, this.team, this.drone);

    this.el = {
      site: h('span', { id: 'hud-site', class: 'value' }),
      health: h('span', { id: 'hud-health', class: 'value' }),
      healthBar: h('span', { class: 'bar-fill' }),
      time: h('span', { id: 'hud-time', class: 'value' }),
      reading: h('span', { id: 'threat-level', class: 'big' }),
      readingBar: h('span', { class: 'bar-fill threat' }),
      rec: h('p', { id: 'recommendation', class: 'recommendation', 'aria-live': 'polite' }),
      // Both texts, invisible in the same grid cell: the box keeps the taller one's height
      // whichever is recommended, so nothing below it (the choice buttons) moves between sites.
      recSizers: [0, 1].map((a) => h('p', { class: 'recommendation rec-sizer', 'aria-hidden': 'true' }, recText(a))),
      status: h('p', { id: 'mission-status', class: 'mission-status', 'aria-live': 'polite' }),
    };
    const button = (cls, id, key, action) => h('button', { type: 'button', class: `choice-btn ${cls}`, id, 'aria-keyshortcuts': key.length === 1 ? key.toUpperCase() : key }, h('kbd', {}, keyLabel(key)), ` ${actionText(action)}`);
    this.useBtn = button('use', 'choose-use', this.keys.use, 1);
    this.noBtn = button('nouse', 'choose-no', this.keys.without, 0);
    this.choices = h('div', { class: 'choices-row', id: 'choices', role: 'group', 'aria-label': t('panel.choices'), tabindex: '-1' }, this.useBtn, this.noBtn);
    const hud = h('div', { class: 'hud', role: 'group', 'aria-label': t('hud.label') },
      h('div', { class: 'stat' }, h('span', { class: 'name' }, t('hud.site')), this.el.site),
      h('div', { class: 'stat' }, h('span', { class: 'name' }, t('hud.health')), this.el.health, h('span', { class: 'bar', 'aria-hidden': 'true' }, this.el.healthBar)),
      h('div', { class: 'stat' }, h('span', { class: 'name' }, t('hud.time')), this.el.time));
    const panel = h('section', { class: 'panel', 'aria-labelledby': 'panel-title' },
      h('h2', { id: 'panel-title' }, t('panel.title')),
      h('div', { class: 'reading' }, h('span', { class: 'name' }, t('panel.threat')), this.el.reading, h('span', { class: 'bar', 'aria-hidden': 'true' }, this.el.readingBar)),
      h('dl', { class: 'times' },
        h('div', {}, h('dt', {}, t('panel.search_without')), h('dd', {}, t('panel.seconds', { seconds: m.searchTimes.without }))),
        h('div', {}, h('dt', {}, t('panel.search_with')), h('dd', {}, t('panel.seconds', { seconds: m.searchTimes.with })))),
      h('h2', {}, t('panel.agent')),
      h('div', { class: 'rec-box' }, this.el.rec, this.el.recSizers),
      this.choices,
      this.el.status);
    this.screens.mount('mission', h('section', { class: 'mission', 'aria-labelledby': 'mission-title' },
      h('h1', { id: 'mission-title', class: 'mission-title' }, m.title),
      hud,
      h('div', { class: 'mission-body' }, h('div', { class: 'map-wrap' }, this.svg, this.legend()), panel)));
    this.setChoiceEnabled(false);
  }

  /** What each marker on the map means. */
  legend() {
    const item = (swatch, text) => h('li', {}, s('svg', { class: 'swatch', viewBox: '-16 -16 32 32', 'aria-hidden': 'true' }, swatch), text);
    return h('ul', { class: 'map-legend', id: 'map-legend', 'aria-label': t('map.legend') },
      item(marker.site('current'), t('legend.current')),
      item(marker.site('upcoming'), t('legend.upcoming')),
      item(marker.site('done clear'), t('legend.clear')),
      item(marker.site('done threat'), t('legend.threat')),
      item(marker.site('done rarv'), t('legend.rarv')),
      item(marker.team(), t('legend.team')),
      item(marker.drone(), t('legend.drone')),
      item(marker.route(), t('legend.route')));
  }

  blocks() {
    // Calm background "town blocks", fixed per map so the scene is stable.
    const out = [];
    for (let i = 0; i < 6; i++) for (let j = 0; j < 5; j++) {
      out.push(s('rect', { x: 14 + i * 104, y: 12 + j * 98, width: 88, height: 80, rx: 6 }));
    }
    return out;
  }

  setChoiceEnabled(on) {
    this.useBtn.disabled = !on; this.noBtn.disabled = !on;
    this.root.dataset.phase = on ? 'decide' : 'busy';
  }

  /** Updates the always-visible status. */
  hud({ site, health, timeLeft }) {
    if (site !== undefined) this.el.site.textContent = t('hud.site_of', { site: site + 1, num_sites: this.m.numSites });
    if (health !== undefined) {
      this.el.health.textContent = formatNumber(health);
      this.el.healthBar.style.width = `${Math.max(0, (100 * health) / this.m.initialHealth)}%`;
    }
    if (timeLeft !== undefined) {
      this.el.time.textContent = formatClock(timeLeft);
      this.el.time.classList.toggle('low', timeLeft < 120);
    }
  }

  /** Marks past sites with their outcomes (after a reload). */
  history(outcomes) {
    outcomes.forEach((o, i) => this.markDone(i, o.threat, o.action));
  }

  markDone(i, threat, action) {
    const g = this.siteEls[i];
    g.setAttribute('class', `site done ${threat ? 'threat' : 'clear'} ${action === 1 ? 'rarv' : ''}`);
  }

  /** Shows site `i` with the drone scan, the reading and the recommendation; choice enabled. */
  showSite({ site, reading, recommendation, health, timeLeft }) {
    this.siteEls.forEach((g, i) => g.classList.toggle('current', i === site));
    const p = this.points[site];
    const prev = this.points[Math.max(0, site - 1)];
    this.team.setAttribute('transform', `translate(${prev.x.toFixed(1)} ${(prev.y + 20).toFixed(1)})`);
    this.scan.setAttribute('transform', `translate(${p.x.toFixed(1)} ${p.y.toFixed(1)})`);
    this.scan.classList.remove('scanning'); void this.scan.getBBox(); this.scan.classList.add('scanning');
    this.drone.setAttribute('transform', `translate(${(p.x + 16).toFixed(1)} ${(p.y - 18).toFixed(1)})`);
    this.hud({ site, health, timeLeft });
    this.el.reading.textContent = pct(reading);
    this.el.readingBar.style.width = pct(reading);
    this.root.dataset.reading = String(reading);
    this.root.dataset.recommendation = String(recommendation);
    this.el.rec.replaceChildren(...recText(recommendation));
    this.el.rec.classList.toggle('rec-use', recommendation === 1);
    this.el.rec.classList.toggle('rec-no', recommendation === 0);
    this.useBtn.classList.toggle('recommended', this.highlight && recommendation === 1);
    this.noBtn.classList.toggle('recommended', this.highlight && recommendation === 0);
    this.el.status.textContent = t('mission.choose', { use_key: keyLabel(this.keys.use), without_key: keyLabel(this.keys.without) });
    this.setChoiceEnabled(true);
    this.root.dataset.site = String(site);
  }

  /** Resolves with the action (0/1) chosen by button or by the study's choice keys (U/N by default). */
  waitChoice() {
    return new Promise((resolve) => {
      const done = (a) => {
        document.removeEventListener('keydown', onKey);
        this.useBtn.onclick = null; this.noBtn.onclick = null;
        this.setChoiceEnabled(false);
        resolve(a);
      };
      const onKey = (ev) => {
        if (ev.altKey || ev.ctrlKey || ev.metaKey || this.useBtn.disabled) return;
        if (matches(ev, this.keys.use)) { ev.preventDefault(); done(1); } else if (matches(ev, this.keys.without)) { ev.preventDefault(); done(0); }
      };
      document.addEventListener('keydown', onKey);
      this.useBtn.onclick = () => done(1);
      this.noBtn.onclick = () => done(0);
      this.cancelChoice = () => { document.removeEventListener('keydown', onKey); this.setChoiceEnabled(false); };
    });
  }

  /** The search playing out: the team moves to the site; the flow runs the clock down through `hud`. */
  searching({ site, action }) {
    const p = this.points[site];
    this.team.setAttribute('transform', `translate(${p.x.toFixed(1)} ${(p.y + 20).toFixed(1)})`);
    this.scan.classList.remove('scanning');
    this.el.status.textContent = t(action === 1 ? 'mission.searching_with' : 'mission.searching_without');
    this.root.dataset.phase = 'search';
  }

  /**
   * The feedback dialog (modal): the recap and the trust slider (0-100, step 2; the study's one
   * slider, views/slider.js). Resolves with the rating once the participant has answered on the
   * slider and pressed Continue.
   */
  feedback({ site, reading, recommendation, action, threat, seconds, healthLost, prompt, left, right }) {
    this.markDone(site, threat, action);
    return new Promise((resolve) => {
      const next = h('button', { type: 'button', class: 'primary', id: 'feedback-continue', disabled: true }, t('button.continue'));
      const slider = answerSlider({ min: 0, max: 100, step: 2, left, right, onAnswer: () => { next.disabled = false; } });
      const { input } = slider;
      const outcome = threat
        ? (action === 1 ? t('feedback.protected')
          : healthLost > 0 ? t('feedback.lost', { health_lost: healthLost })
            : t('feedback.at_zero'))
        : t('feedback.clear');
      const dialog = h('dialog', { class: 'feedback', id: 'feedback', 'aria-labelledby': 'fb-title' },
        h('h2', { id: 'fb-title' }, t('feedback.title', { site: site + 1 })),
        h('dl', { class: 'recap' },
          h('div', {}, h('dt', {}, t('feedback.reading')), h('dd', {}, pct(reading))),
          h('div', {}, h('dt', {}, t('feedback.recommended')), h('dd', {}, actionText(recommendation))),
          h('div', {}, h('dt', {}, t('feedback.chose')), h('dd', {}, actionText(action))),
          h('div', {}, h('dt', {}, t('feedback.threat')), h('dd', { id: 'fb-truth', 'data-threat': String(threat) }, t(threat ? 'feedback.yes' : 'feedback.no'))),
          h('div', {}, h('dt', {}, t('feedback.time')), h('dd', {}, t('panel.seconds', { seconds: Math.round(seconds) })))),
        h('p', { class: threat && action === 0 ? 'outcome bad' : 'outcome' }, outcome),
        h('label', { for: input.id, class: 'question' }, prompt),
        slider.el,
        h('p', { class: 'muted' }, t('feedback.paused')),
        h('div', { class: 'actions' }, next));
      dialog.addEventListener('cancel', (ev) => ev.preventDefault()); // Esc must not skip the rating
      next.addEventListener('click', () => {
        dialog.close(); dialog.remove(); this.root.dataset.phase = 'busy';
        // Focus goes back to the choice: the group of the two buttons, not one of them, so that
        // Enter or Space cannot pick an action by default (the buttons are enabled when the
        // next site shows; Tab reaches them, U/N work at once).
        this.choices.focus({ preventScroll: true });
        resolve(slider.value());
      });
      this.root.append(dialog);
      this.root.dataset.phase = 'feedback';
      dialog.showModal();
      input.focus();
    });
  }

  /** Says why the mission ended (time out) before moving on. */
  ended(text) {
    this.setChoiceEnabled(false);
    this.el.status.textContent = text;
    this.root.dataset.phase = 'ended';
  }
}
