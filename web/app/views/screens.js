// The study's screens other than the mission: consent, text pages, questionnaires, sliders,
// end screens, the researcher's config-error list. Each render replaces the content of the
// main region and resolves with what the participant entered. This module owns these selectors.
// The words are the study's (its config) or the interface strings' (strings.js); only the
// researcher's config-error list is in English.
import { h, nextId } from './dom.js';
import { answerSlider } from './slider.js';
import { formatNumber, t, tParts } from '../strings.js';

/** What a required item without an answer says, by type (keys of the interface strings). */
const REQUIRED = {
  likert: 'item.required_likert',
  choice: 'item.required_choice',
  slider: 'item.required_slider',
  text: 'item.required_text',
};

/** Whether `x` is `min` plus a whole number of `step`s (to a float's rounding). */
function onStep(x, min, step) {
  const k = (x - min) / step;
  return Math.abs(k - Math.round(k)) < 1e-9;
}

/** A table of `{field, reason}` problems, its first column headed `what`. */
function problemsTable(problems, caption, what) {
  return h('table', { class: 'problems' },
    h('caption', { class: 'sr-only' }, caption),
    h('thead', {}, h('tr', {}, h('th', { scope: 'col' }, what), h('th', { scope: 'col' }, 'Problem'))),
    h('tbody', {}, problems.map((p) => h('tr', {}, h('td', {}, h('code', {}, p.field)), h('td', {}, p.reason)))));
}

export class ScreensView {
  constructor(root) {
    this.root = root; // <main id="app">
    this.screenCount = 0;
  }

  /** Replaces the screen; marks it for the simulated participant and moves focus to its heading. */
  mount(name, ...children) {
    this.screenCount += 1;
    this.root.replaceChildren(...children);
    this.root.dataset.screen = name;
    delete this.root.dataset.phase;
    delete this.root.dataset.site;
    delete this.root.dataset.page;
    this.root.dataset.screenId = String(this.screenCount);
    const heading = this.root.querySelector('h1');
    if (heading) { heading.tabIndex = -1; heading.focus({ preventScroll: true }); }
    window.scrollTo(0, 0);
  }

  paragraphs(list) { return list.map((p) => h('p', {}, p)); }

  /** Consent: resolves true (agree) or false (decline). */
  consent(c) {
    return new Promise((resolve) => {
      const agree = h('button', { type: 'button', class: 'primary', id: 'consent-agree', onclick: () => resolve(true) }, c.agree_label);
      const decline = h('button', { type: 'button', class: 'secondary', id: 'consent-decline', onclick: () => resolve(false) }, c.decline_label);
      this.mount('consent', h('section', { class: 'card prose', 'aria-labelledby': 'consent-title' },
        h('h1', { id: 'consent-title' }, c.title),
        this.paragraphs(c.paragraphs),
        h('div', { class: 'actions' }, decline, agree)));
    });
  }

  /** A text page with one button. */
  page({ title, paragraphs, button = t('button.continue'), name = 'page' }) {
    return new Promise((resolve) => {
      this.mount(name, h('section', { class: 'card prose', 'aria-labelledby': 'page-title' },
        h('h1', { id: 'page-title' }, title),
        this.paragraphs(paragraphs),
        h('div', { class: 'actions' }, h('button', { type: 'button', class: 'primary', id: 'page-continue', onclick: () => resolve() }, button))));
    });
  }

  /** A closing message with no button (declined, already completed, too small a screen). */
  message({ title, paragraphs, name = 'message', extra = [] }) {
    this.mount(name, h('section', { class: 'card prose', 'aria-labelledby': 'msg-title' },
      h('h1', { id: 'msg-title' }, title), this.paragraphs(paragraphs), extra));
  }

  /** The researcher's list of config problems instead of the study. */
  configErrors(problems, url) {
    this.mount('config-errors', h('section', { class: 'card prose errors', 'aria-labelledby': 'err-title' },
      h('h1', { id: 'err-title' }, 'The study configuration has problems'),
      h('p', {}, `The study cannot start until these are fixed in ${url}:`),
      problemsTable(problems, 'Configuration problems', 'Field'),
      h('p', { class: 'muted' }, 'docs/study.md describes every field.')));
  }

  /**
   * The page's own address cannot start the study (a platform id that is too long or holds a
   * control character, a `study` parameter outside studies/): told to the participant, who
   * came by that link, with what is wrong for the researcher they may tell. Shown before the
   * study's config (and its language) is read.
   */
  linkProblems(problems) {
    this.mount('link-problems', h('section', { class: 'card prose errors', 'aria-labelledby': 'err-title' },
      h('h1', { id: 'err-title' }, 'This study link does not work'),
      h('p', {}, 'The address that brought you here is damaged or incomplete, so the study cannot start. Please go back to the page that sent you here and open the study from it again. If it happens again, tell the researcher what is below.'),
      problemsTable(problems, 'What is wrong with the link', 'Parameter')));
  }

  /**
   * One slider question (preference, initial trust), on the study's one slider (slider.js):
   * Continue is enabled once the participant has answered on it (pointer, touch or keyboard,
   * the starting position too). Resolves with the value.
   */
  slider({ title, prompt, left, right, min = 0, max = 100, step = 1, value = 50, name = 'slider', note }) {
    return new Promise((resolve) => {
      const next = h('button', { type: 'button', class: 'primary', id: 'slider-continue', disabled: true }, t('button.continue'));
      const slider = answerSlider({ min, max, step, start: value, left, right, onAnswer: () => { next.disabled = false; } });
      next.addEventListener('click', () => resolve(slider.value()));
      this.mount(name, h('section', { class: 'card prose', 'aria-labelledby': 'slider-title' },
        h('h1', { id: 'slider-title' }, title),
        h('label', { for: slider.input.id, class: 'question' }, prompt),
        slider.el,
        note ? h('p', { class: 'muted' }, note) : null,
        h('div', { class: 'actions' }, next)));
      slider.input.focus();
    });
  }

  /**
   * A questionnaire. `items` are resolved items (config.resolveItem); with `pageSize` they are
   * shown that many to a page ("Page 2 of 3", Back and Next keep the answers), each page checked
   * before the next. Every item says what is wrong with its answer beside it (required, a
   * number's range or format, an "other" option's text), and the message goes as soon as the
   * answer is fixed. Resolves, once every item is valid, with one record's worth:
   * `{items: [{id, value, min, max, response_time_ms, reverse?, subscale?, other_text?,
   * attention?}], duration_ms}` (the duration from the first page to the last Continue).
   */
  questionnaire({ title, intro, items, progress, pageSize, now }) {
    return new Promise((resolve) => {
      const shownAt = now();
      const summary = h('p', { class: 'form-error', role: 'alert', id: 'q-error' });
      const fields = items.map((item, i) => this.item(item, i, { now: () => now() - shownAt, onFixed: () => refreshSummary() }));
      const size = pageSize && pageSize < items.length ? pageSize : items.length;
      const pages = [];
      for (let i = 0; i < fields.length; i += size) pages.push(fields.slice(i, i + size));
      let page = 0;
      const pageLabel = h('p', { class: 'page-progress', id: 'q-page', 'aria-live': 'polite' });
      const pageBar = h('span', { class: 'bar-fill' });
      const back = h('button', { type: 'button', class: 'secondary', id: 'q-back' }, t('button.back'));
      const submit = h('button', { type: 'submit', class: 'primary', id: 'q-submit' }, t('button.continue'));
      const form = h('form', { class: 'questionnaire', novalidate: true },
        fields.map((f) => f.el), summary,
        h('div', { class: 'actions' }, back, submit));
      const showPage = (n, { focus = true } = {}) => {
        page = n;
        pages.forEach((fs, i) => fs.forEach((f) => { f.el.hidden = i !== n; }));
        back.hidden = n === 0;
        submit.textContent = t(n < pages.length - 1 ? 'button.next' : 'button.continue');
        summary.textContent = '';
        if (pages.length > 1) {
          const first = n * size + 1;
          const last = Math.min(items.length, (n + 1) * size);
          pageLabel.textContent = t('questionnaire.page', { page: n + 1, pages: pages.length, first, last, total: items.length });
          pageBar.style.width = `${(100 * (n + 1)) / pages.length}%`;
          this.root.dataset.page = String(n + 1);
        }
        if (focus) {
          const heading = this.root.querySelector('h1');
          heading?.focus({ preventScroll: true });
          window.scrollTo(0, 0);
        }
      };
      // The summary under the form counts what is still wrong on this page, and goes with it.
      const refreshSummary = () => {
        if (!summary.textContent) return;
        const left = pages[page].filter((f) => f.showing()).length;
        summary.textContent = left === 0 ? '' : wrongText(left);
      };
      const wrongText = (n) => (n === 1 ? t('questionnaire.wrong_one') : t('questionnaire.wrong_many', { count: n }));
      /** Checks the fields, showing each one's message; focuses the first wrong one. */
      const check = (fs) => {
        const wrong = fs.filter((f) => !f.check());
        if (wrong.length > 0) {
          summary.textContent = wrongText(wrong.length);
          wrong[0].focus();
        }
        return wrong.length === 0;
      };
      back.addEventListener('click', () => showPage(page - 1));
      form.addEventListener('submit', (ev) => {
        ev.preventDefault();
        if (!check(pages[page])) return;
        if (page < pages.length - 1) { showPage(page + 1); return; }
        // Every page was checked on leaving it; an earlier one is checked again all the same.
        const bad = pages.findIndex((fs) => fs.some((f) => f.problem() !== null));
        if (bad >= 0) { showPage(bad, { focus: false }); check(pages[bad]); return; }
        resolve({ items: fields.map((f) => f.record()), duration_ms: Math.round(now() - shownAt) });
      });
      const paged = pages.length > 1;
      this.mount('questionnaire', h('section', { class: 'card prose wide', 'aria-labelledby': 'q-title' },
        progress ? h('p', { class: 'eyebrow' }, progress) : null,
        h('h1', { id: 'q-title' }, title),
        paged ? h('div', { class: 'page-progress-row' }, pageLabel, h('span', { class: 'bar', 'aria-hidden': 'true' }, pageBar)) : null,
        intro ? h('p', {}, intro) : null,
        form));
      showPage(0, { focus: false });
    });
  }

  /**
   * One questionnaire item: its control, its message beside it (`aria-describedby`, and
   * `aria-invalid` on the control while it shows), and its part of the record. `now()` is the
   * time since the questionnaire was shown; `onFixed()` runs when a shown message goes.
   */
  item(item, index, { now, onFixed }) {
    const id = nextId('item');
    const errorId = `${id}-error`;
    const message = h('p', { class: 'item-error', id: errorId, hidden: true });
    let value; // the answer as entered: undefined until answered
    let changedAt;
    let otherText = '';
    let showing = false;
    /** @type {HTMLElement[]} controls that carry aria-invalid */
    let invalidOn = [];
    /** @type {() => HTMLElement|null} */
    let focusTarget = () => null;
    /** @type {() => string|null} a check beyond "answered" (a number's range, an other text) */
    let extra = () => null;
    const other = item.type === 'choice' ? item.options.find((o) => o.other) : undefined;
    const problem = () => {
      const empty = value === undefined || value === '';
      if (empty && item.type === 'number' && /** @type {HTMLInputElement} */ (focusTarget())?.validity?.badInput) return t('item.number_digits');
      if (empty && item.required && item.type === 'number') return t('item.required_number', { min: item.min, max: item.max });
      if (empty) return item.required ? t(REQUIRED[item.type] ?? REQUIRED.text) : null;
      return extra();
    };
    const show = (text) => {
      showing = text !== null;
      message.textContent = text ?? '';
      message.hidden = !showing;
      wrap.classList.toggle('invalid', showing);
      for (const el of invalidOn) {
        if (showing) el.setAttribute('aria-invalid', 'true'); else el.removeAttribute('aria-invalid');
      }
    };
    const changed = (v) => {
      value = v;
      changedAt = now();
      // A message already shown follows the answer: it changes if still wrong, goes once fixed.
      if (showing) { show(problem()); if (!showing) onFixed(); }
    };
    const describe = (el) => el.setAttribute('aria-describedby', [el.getAttribute('aria-describedby'), errorId].filter(Boolean).join(' '));
    const question = (tag, attrs) => h(tag, { class: 'question', ...attrs }, h('span', { class: 'num' }, `${index + 1}. `), item.text, item.required ? null : h('span', { class: 'muted' }, ` ${t('item.optional')}`));
    let control;
    let group = false;
    switch (item.type) {
      case 'likert': {
        const name = nextId('lk');
        group = true;
        control = h('div', { class: 'likert', dataset: { points: String(item.labels.length) } },
          item.labels.map((label, i) => {
            const rid = `${name}-${i}`;
            const input = h('input', { type: 'radio', name, id: rid, value: i + 1, onchange: () => changed(i + 1) });
            return h('div', { class: 'likert-point' }, input, h('label', { for: rid }, h('span', { class: 'pt' }, formatNumber(i + 1)), label ? h('span', { class: 'pt-label' }, label) : h('span', { class: 'sr-only' }, t('item.likert_point', { point: i + 1 }))));
          }));
        focusTarget = () => control.querySelector('input:checked') ?? control.querySelector('input');
        break;
      }
      case 'choice': {
        const name = nextId('ch');
        group = true;
        const otherInput = other ? h('input', {
          type: 'text', id: `${id}-other`, maxlength: 200, autocomplete: 'off', class: 'other-text', 'data-other-text': '',
          oninput: (ev) => { otherText = ev.target.value.trim(); if (showing) changed(value); },
        }) : null;
        const otherBox = other ? h('div', { class: 'other-box', hidden: true },
          h('label', { for: `${id}-other` }, t('item.other_describe', { option: other.label })), otherInput) : null;
        control = h('div', {}, h('div', { class: 'choices' }, item.options.map((o, i) => {
          const rid = `${name}-${i}`;
          // The box appears under the options; focus stays in the group, so the arrow keys
          // still walk through the options.
          const onchange = () => {
            if (otherBox) otherBox.hidden = !o.other;
            changed(o.value);
          };
          return h('div', { class: 'choice' }, h('input', { type: 'radio', name, id: rid, value: o.value, onchange }), h('label', { for: rid }, o.label));
        })), otherBox);
        if (other) {
          describe(otherInput);
          extra = () => (value === other.value && otherText === '' ? t('item.other_missing', { option: other.label }) : null);
        }
        focusTarget = () => (other && value === other.value ? otherInput : control.querySelector('input:checked') ?? control.querySelector('input'));
        break;
      }
      case 'slider': {
        const slider = answerSlider({ id, min: item.min, max: item.max, step: item.step, left: item.left_label, right: item.right_label, onAnswer: (v) => changed(v) });
        control = slider.el;
        invalidOn = [slider.input];
        describe(slider.input);
        focusTarget = () => slider.input;
        break;
      }
      case 'number': {
        const input = h('input', { type: 'number', id, min: item.min, max: item.max, step: item.step ?? 'any', inputmode: item.step === undefined || Number.isInteger(item.step) ? 'numeric' : 'decimal', class: 'short', oninput: (ev) => changed(ev.target.value) });
        control = input;
        invalidOn = [input];
        describe(input);
        focusTarget = () => input;
        extra = () => {
          const x = Number(value);
          // Written in full (the config's own numbers), not rounded to one decimal as text values are.
          const exact = (n) => formatNumber(n ?? 1, { maximumFractionDigits: 6 });
          const range = { min: exact(item.min), max: exact(item.max), step: exact(item.step) };
          const whole = item.step === 1;
          if (!Number.isFinite(x)) return t('item.number_digits');
          if (item.step !== undefined && !onStep(x, item.min, item.step)) return t(whole ? 'item.whole_range' : 'item.step_range', range);
          if (x < item.min || x > item.max) return t(whole ? 'item.whole_range' : 'item.number_range', range);
          return null;
        };
        break;
      }
      default: {
        const input = h('input', { type: 'text', id, maxlength: 200, autocomplete: 'off', oninput: (ev) => changed(ev.target.value.trim()) });
        control = input;
        invalidOn = [input];
        describe(input);
        focusTarget = () => input;
      }
    }
    // A group (Likert, choice) is a radio group: it carries the message and aria-invalid.
    const wrap = group
      ? h('fieldset', { class: 'item', 'data-item': item.id, 'data-type': item.type, role: 'radiogroup', 'aria-describedby': errorId }, question('legend', {}), control, message)
      : h('div', { class: 'item', 'data-item': item.id, 'data-type': item.type }, question('label', { for: id }), control, message);
    if (group) invalidOn = [wrap];
    const numeric = ['slider', 'likert', 'number'].includes(item.type);
    return {
      el: wrap,
      problem,
      showing: () => showing,
      /** Shows this item's message if its answer is wrong; true when it is right. */
      check: () => { show(problem()); return !showing; },
      focus: () => focusTarget()?.focus(),
      record: () => {
        let v = value === undefined || value === '' ? null : value;
        if (v !== null && numeric) v = Number(v);
        const rec = { id: item.id, value: v };
        if (numeric) { rec.min = item.min; rec.max = item.max; }
        if (changedAt !== undefined) rec.response_time_ms = Math.round(changedAt);
        // Scoring keys travel with the answers, so the export alone can be scored.
        if (typeof item.reverse === 'boolean') rec.reverse = item.reverse;
        if (typeof item.subscale === 'string') rec.subscale = item.subscale;
        if (other && v === other.value) rec.other_text = otherText;
        if (item.attention) rec.attention = { expected: item.attention.expected, passed: v === item.attention.expected };
        return rec;
      },
    };
  }

  /**
   * The comprehension check: every question on one screen, one radio group each. `feedback`
   * (question id -> {value, correct, explanation?}) marks earlier answers: a right one is shown
   * chosen and locked, a wrong one with its explanation and asked again (or, when `final`, every
   * question locked and Continue only). Resolves with `{answers: {id: value}, duration_ms}` for
   * the questions still open.
   */
  comprehension({ title, intro, questions, feedback = {}, final = false, now }) {
    return new Promise((resolve) => {
      const shownAt = now();
      const answers = {};
      const error = h('p', { class: 'form-error', role: 'alert', id: 'comp-error' });
      const open = (q) => !final && !feedback[q.id]?.correct;
      const groups = questions.map((q, i) => {
        const f = feedback[q.id];
        const state = f ? (f.correct ? 'right' : 'wrong') : 'open';
        const name = nextId('cq');
        const locked = !open(q);
        const note = f && !f.correct
          ? h('div', { class: 'comp-note wrong', id: `${name}-note` },
            h('p', {}, h('strong', {}, t('comprehension.not_quite')), t('comprehension.you_answered', { answer: q.options.find((o) => o.value === f.value)?.label ?? f.value })),
            h('p', { class: 'explanation' }, f.explanation),
            final ? null : h('p', {}, t('comprehension.again')))
          : f ? h('p', { class: 'comp-note right', id: `${name}-note` }, h('strong', {}, t('comprehension.correct'))) : null;
        // A right answer is shown alone (the question is settled); a wrong one's explanation
        // comes before the options, so it is read before answering again.
        const shown = f?.correct ? q.options.filter((o) => o.value === f.value) : q.options;
        return h('fieldset', { class: 'item comp', 'data-question': q.id, 'data-state': state, 'aria-describedby': note ? `${name}-note` : null },
          h('legend', { class: 'question' }, h('span', { class: 'num' }, `${i + 1}. `), q.text),
          f && !f.correct ? note : null,
          h('div', { class: 'comp-options' }, shown.map((o) => {
            const rid = `${name}-${q.options.indexOf(o)}`;
            const checked = locked && f?.value === o.value;
            return h('div', { class: 'comp-option' },
              h('input', { type: 'radio', name, id: rid, value: o.value, disabled: locked, checked, onchange: () => { answers[q.id] = o.value; } }),
              h('label', { for: rid }, o.label));
          })),
          f?.correct ? note : null);
      });
      const form = h('form', { novalidate: true },
        groups, error,
        h('div', { class: 'actions' }, h('button', { type: 'submit', class: 'primary', id: 'comp-submit' }, t(final ? 'button.continue' : 'button.check_answers'))));
      form.addEventListener('submit', (ev) => {
        ev.preventDefault();
        const missing = questions.filter((q) => open(q) && !(q.id in answers));
        if (missing.length > 0) {
          error.textContent = t('comprehension.missing', { count: missing.length });
          return;
        }
        resolve({ answers, duration_ms: Math.round(now() - shownAt) });
      });
      this.mount('comprehension', h('section', { class: 'card prose wide', 'aria-labelledby': 'comp-title' },
        h('h1', { id: 'comp-title' }, title),
        intro ? h('p', {}, intro) : null,
        form));
      this.root.dataset.comprehension = Object.values(feedback).some((f) => !f.correct) ? 'feedback' : 'first';
      // After feedback, focus moves to the first question to answer again.
      if (Object.keys(feedback).length > 0) this.root.querySelector('fieldset[data-state="wrong"] input:not(:disabled)')?.focus({ preventScroll: false });
    });
  }

  /**
   * A mission's (or the practice's) results: sites searched, health and time left, and the
   * team's score (missions only, and not with `summary.show_score: false`: `stats.performance`
   * null), as the engine reported them; then the config's paragraphs.
   */
  missionSummary({ title, paragraphs, stats, name = 'mission-summary' }) {
    return new Promise((resolve) => {
      const stat = (label, value, id) => h('div', { class: 'result' }, h('dt', {}, label), h('dd', { id }, value));
      this.mount(name, h('section', { class: 'card prose', 'aria-labelledby': 'sum-title' },
        h('h1', { id: 'sum-title' }, title),
        h('dl', { class: 'results' },
          stat(t('summary.sites'), t('summary.of', { value: stats.sitesSearched, total: stats.sitesTotal }), 'sum-sites'),
          stat(t('summary.health'), t('summary.of', { value: stats.health, total: stats.initialHealth }), 'sum-health'),
          stat(t('summary.time'), stats.timeLeft, 'sum-time'),
          stats.performance === null ? null : stat(t('summary.score'), t('summary.of', { value: stats.performance, total: 100 }), 'sum-score')),
        stats.endedBy === 'clock' ? h('p', { class: 'muted' }, t('summary.clock_ran_out')) : null,
        this.paragraphs(paragraphs),
        h('div', { class: 'actions' }, h('button', { type: 'button', class: 'primary', id: 'page-continue', onclick: () => resolve() }, t('button.continue')))));
    });
  }

  /** The break between missions: Continue is always there; `breakLeft` updates the countdown. */
  breakScreen({ title, paragraphs, left }) {
    return new Promise((resolve) => {
      this.mount('break', h('section', { class: 'card prose', 'aria-labelledby': 'break-title' },
        h('h1', { id: 'break-title' }, title),
        this.paragraphs(paragraphs),
        h('p', { class: 'break-left', id: 'break-left' }, tParts('break.left', { clock: h('span', { id: 'break-clock', class: 'value' }, left) })),
        h('div', { class: 'actions' }, h('button', { type: 'button', class: 'primary', id: 'page-continue', onclick: () => resolve() }, t('button.continue_when_ready')))));
    });
  }

  /** Updates the break's countdown; at `over`, asks the participant to continue. */
  breakLeft(left, over) {
    const el = this.root.querySelector('#break-left');
    if (!el) return;
    if (over) el.textContent = t('break.over');
    else el.querySelector('#break-clock').textContent = left;
  }

  /** Waiting for the last records to be saved before the completion code. */
  finishing({ title, onRetry }) {
    this.mount('finishing', h('section', { class: 'card prose', 'aria-labelledby': 'fin-title' },
      h('h1', { id: 'fin-title' }, title),
      h('p', { id: 'fin-status', role: 'status' }, t('saving.last')),
      h('div', { class: 'actions' }, h('button', { type: 'button', class: 'secondary', id: 'fin-retry', onclick: onRetry }, t('button.retry')))));
  }

  finishingStatus(text) {
    const el = this.root.querySelector('#fin-status');
    if (el) el.textContent = text;
  }

  /** Offers the data as a file when the endpoint stays unreachable; resolves once downloaded. */
  downloadFallback({ contact, filename, makeBlob, intro, codeAfter = true }) {
    return new Promise((resolve) => {
      const btn = h('button', { type: 'button', class: 'primary', id: 'download-data' }, t('button.download'));
      btn.addEventListener('click', () => {
        const url = URL.createObjectURL(makeBlob());
        const a = h('a', { href: url, download: filename });
        document.body.append(a); a.click(); a.remove();
        setTimeout(() => URL.revokeObjectURL(url), 10000);
        resolve();
      });
      this.mount('download', h('section', { class: 'card prose', 'aria-labelledby': 'dl-title' },
        h('h1', { id: 'dl-title' }, t('download.title')),
        h('p', {}, intro),
        h('p', {}, t(codeAfter ? 'download.send_then_code' : 'download.send', { contact })),
        h('p', { class: 'muted' }, tParts('download.file', { filename: h('code', {}, filename) })),
        h('div', { class: 'actions' }, btn)));
    });
  }

  /** The completion code and/or redirect. */
  completion({ title, code, redirectUrl, delaySeconds }) {
    const parts = [h('p', {}, t('completion.finished'))];
    if (code) {
      parts.push(h('p', {}, t('completion.code')), h('p', { class: 'code', id: 'completion-code' }, code),
        h('p', { class: 'muted' }, t('completion.code_hint')));
    }
    if (redirectUrl) {
      parts.push(h('p', {}, tParts('completion.returning', { seconds: delaySeconds, link: h('a', { href: redirectUrl, id: 'completion-link' }, t('completion.go_back')) })));
    }
    this.mount('completion', h('section', { class: 'card prose', 'aria-labelledby': 'done-title' }, h('h1', { id: 'done-title' }, title), parts));
  }
}
