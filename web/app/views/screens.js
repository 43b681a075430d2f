// The study's screens other than the mission: consent, text pages, questionnaires, sliders,
// end screens, the researcher's config-error list. Each render replaces the content of the
// main region and resolves with what the participant entered. This module owns these selectors.
import { h, nextId } from './dom.js';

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
  page({ title, paragraphs, button = 'Continue', name = 'page' }) {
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
      h('table', { class: 'problems' },
        h('caption', { class: 'sr-only' }, 'Configuration problems'),
        h('thead', {}, h('tr', {}, h('th', { scope: 'col' }, 'Field'), h('th', { scope: 'col' }, 'Problem'))),
        h('tbody', {}, problems.map((p) => h('tr', {}, h('td', {}, h('code', {}, p.field)), h('td', {}, p.reason))))),
      h('p', { class: 'muted' }, 'docs/study.md describes every field.')));
  }

  /**
   * One slider question (preference, initial trust). The participant must move the slider
   * (pointer or keyboard) before Continue is enabled. Resolves with the value.
   */
  slider({ title, prompt, left, right, min = 0, max = 100, step = 1, value = 50, name = 'slider', note }) {
    return new Promise((resolve) => {
      const id = nextId('slider');
      const out = h('output', { for: id, class: 'slider-value', 'aria-hidden': 'true' }, '—');
      const input = h('input', { type: 'range', id, min, max, step, value, 'aria-describedby': `${id}-ends`, class: 'untouched' });
      const next = h('button', { type: 'button', class: 'primary', id: 'slider-continue', disabled: true }, 'Continue');
      const touch = () => { input.classList.remove('untouched'); out.textContent = input.value; next.disabled = false; };
      input.addEventListener('input', touch);
      input.addEventListener('change', touch);
      next.addEventListener('click', () => resolve(Number(input.value)));
      this.mount(name, h('section', { class: 'card prose', 'aria-labelledby': 'slider-title' },
        h('h1', { id: 'slider-title' }, title),
        h('label', { for: id, class: 'question' }, prompt),
        h('div', { class: 'slider-row' }, input, out),
        h('div', { class: 'slider-ends', id: `${id}-ends` }, h('span', {}, `${min}: ${left}`), h('span', {}, `${max}: ${right}`)),
        h('p', { class: 'muted' }, 'Move the slider (or use the arrow keys) to give your answer.'),
        note ? h('p', { class: 'muted' }, note) : null,
        h('div', { class: 'actions' }, next)));
      input.focus();
    });
  }

  /**
   * A questionnaire page. `items` are resolved items (config.resolveItem). Resolves with
   * `{items: [{id, value, min, max, response_time_ms, reverse?, subscale?}], duration_ms}`.
   */
  questionnaire({ title, intro, items, progress, now }) {
    return new Promise((resolve) => {
      const shownAt = now();
      const answers = new Map();
      const changedAt = new Map();
      const setAnswer = (item, v) => { answers.set(item.id, v); changedAt.set(item.id, now() - shownAt); };
      const error = h('p', { class: 'form-error', role: 'alert', id: 'q-error' });
      const fields = items.map((item, i) => this.item(item, i, setAnswer));
      const form = h('form', { class: 'questionnaire', novalidate: true },
        fields, error,
        h('div', { class: 'actions' }, h('button', { type: 'submit', class: 'primary', id: 'q-submit' }, 'Continue')));
      form.addEventListener('submit', (ev) => {
        ev.preventDefault();
        const missing = items.filter((it) => it.required && (answers.get(it.id) === undefined || answers.get(it.id) === ''));
        const invalid = items.filter((it) => it.type === 'number' && answers.has(it.id) && answers.get(it.id) !== '' &&
          !(Number(answers.get(it.id)) >= it.min && Number(answers.get(it.id)) <= it.max));
        form.querySelectorAll('[aria-invalid]').forEach((el) => el.removeAttribute('aria-invalid'));
        const wrong = [...missing, ...invalid];
        if (wrong.length > 0) {
          error.textContent = `Please answer ${wrong.length === 1 ? 'the highlighted question' : `the ${wrong.length} highlighted questions`}.`;
          for (const it of wrong) form.querySelector(`[data-item="${it.id}"]`)?.setAttribute('aria-invalid', 'true');
          form.querySelector(`[data-item="${wrong[0].id}"] input, [data-item="${wrong[0].id}"] select`)?.focus();
          return;
        }
        resolve({
          items: items.map((it) => {
            const raw = answers.get(it.id);
            let value = raw === undefined || raw === '' ? null : raw;
            if (value !== null && ['slider', 'likert', 'number'].includes(it.type)) value = Number(value);
            const rec = { id: it.id, value };
            if (['slider', 'likert', 'number'].includes(it.type)) { rec.min = it.min; rec.max = it.max; }
            if (changedAt.has(it.id)) rec.response_time_ms = Math.round(changedAt.get(it.id));
            // Scoring keys travel with the answers, so the export alone can be scored.
            if (typeof it.reverse === 'boolean') rec.reverse = it.reverse;
            if (typeof it.subscale === 'string') rec.subscale = it.subscale;
            return rec;
          }),
          duration_ms: Math.round(now() - shownAt),
        });
      });
      this.mount('questionnaire', h('section', { class: 'card prose wide', 'aria-labelledby': 'q-title' },
        progress ? h('p', { class: 'eyebrow' }, progress) : null,
        h('h1', { id: 'q-title' }, title),
        intro ? h('p', {}, intro) : null,
        form));
    });
  }

  item(item, index, setAnswer) {
    const id = nextId('item');
    const wrap = (control, { group = false } = {}) => (group
      ? h('fieldset', { class: 'item', 'data-item': item.id, 'data-type': item.type },
        h('legend', { class: 'question' }, h('span', { class: 'num' }, `${index + 1}. `), item.text, item.required ? null : h('span', { class: 'muted' }, ' (optional)')), control)
      : h('div', { class: 'item', 'data-item': item.id, 'data-type': item.type },
        h('label', { for: id, class: 'question' }, h('span', { class: 'num' }, `${index + 1}. `), item.text, item.required ? null : h('span', { class: 'muted' }, ' (optional)')), control));
    switch (item.type) {
      case 'likert': {
        const name = nextId('lk');
        return wrap(h('div', { class: 'likert', dataset: { points: String(item.labels.length) } },
          item.labels.map((label, i) => {
            const rid = `${name}-${i}`;
            const input = h('input', { type: 'radio', name, id: rid, value: i + 1, onchange: () => setAnswer(item, i + 1) });
            return h('div', { class: 'likert-point' }, input, h('label', { for: rid }, h('span', { class: 'pt' }, String(i + 1)), label ? h('span', { class: 'pt-label' }, label) : h('span', { class: 'sr-only' }, `point ${i + 1}`)));
          })), { group: true });
      }
      case 'choice': {
        const name = nextId('ch');
        return wrap(h('div', { class: 'choices' }, item.options.map((o, i) => {
          const rid = `${name}-${i}`;
          return h('div', { class: 'choice' }, h('input', { type: 'radio', name, id: rid, value: o.value, onchange: () => setAnswer(item, o.value) }), h('label', { for: rid }, o.label));
        })), { group: true });
      }
      case 'slider': {
        const mid = item.min + Math.round((item.max - item.min) / 2 / item.step) * item.step;
        const out = h('output', { for: id, class: 'slider-value', 'aria-hidden': 'true' }, '—');
        const input = h('input', { type: 'range', id, min: item.min, max: item.max, step: item.step, value: mid, class: 'untouched', 'aria-describedby': `${id}-ends` });
        const touch = () => { input.classList.remove('untouched'); out.textContent = input.value; setAnswer(item, Number(input.value)); };
        input.addEventListener('input', touch);
        input.addEventListener('change', touch);
        return wrap(h('div', {}, h('div', { class: 'slider-row' }, input, out),
          h('div', { class: 'slider-ends', id: `${id}-ends` }, h('span', {}, `${item.min}: ${item.left_label ?? ''}`), h('span', {}, `${item.max}: ${item.right_label ?? ''}`))));
      }
      case 'number':
        return wrap(h('input', { type: 'number', id, min: item.min, max: item.max, inputmode: 'numeric', class: 'short', oninput: (ev) => setAnswer(item, ev.target.value) }));
      default:
        return wrap(h('input', { type: 'text', id, maxlength: 200, autocomplete: 'off', oninput: (ev) => setAnswer(item, ev.target.value.trim()) }));
    }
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
            h('p', {}, h('strong', {}, 'Not quite. '), `You answered: ${q.options.find((o) => o.value === f.value)?.label ?? f.value}.`),
            h('p', { class: 'explanation' }, f.explanation),
            final ? null : h('p', {}, 'Please answer again.'))
          : f ? h('p', { class: 'comp-note right', id: `${name}-note` }, h('strong', {}, 'Correct.')) : null;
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
        h('div', { class: 'actions' }, h('button', { type: 'submit', class: 'primary', id: 'comp-submit' }, final ? 'Continue' : 'Check my answers')));
      form.addEventListener('submit', (ev) => {
        ev.preventDefault();
        const missing = questions.filter((q) => open(q) && !(q.id in answers));
        if (missing.length > 0) {
          error.textContent = `Please answer every question (${missing.length} left).`;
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
   * team's score (missions only), as the engine reported them; then the config's paragraphs.
   */
  missionSummary({ title, paragraphs, stats, name = 'mission-summary' }) {
    return new Promise((resolve) => {
      const stat = (label, value, id) => h('div', { class: 'result' }, h('dt', {}, label), h('dd', { id }, value));
      this.mount(name, h('section', { class: 'card prose', 'aria-labelledby': 'sum-title' },
        h('h1', { id: 'sum-title' }, title),
        h('dl', { class: 'results' },
          stat('Sites searched', `${stats.sitesSearched} of ${stats.sitesTotal}`, 'sum-sites'),
          stat('Health left', `${stats.health} of ${stats.initialHealth}`, 'sum-health'),
          stat('Time left', stats.timeLeft, 'sum-time'),
          stats.performance === null ? null : stat('Team score', `${stats.performance} of 100`, 'sum-score')),
        stats.endedBy === 'clock' ? h('p', { class: 'muted' }, 'The mission clock ran out; the remaining sites were skipped.') : null,
        this.paragraphs(paragraphs),
        h('div', { class: 'actions' }, h('button', { type: 'button', class: 'primary', id: 'page-continue', onclick: () => resolve() }, 'Continue'))));
    });
  }

  /** The break between missions: Continue is always there; `breakLeft` updates the countdown. */
  breakScreen({ title, paragraphs, left }) {
    return new Promise((resolve) => {
      this.mount('break', h('section', { class: 'card prose', 'aria-labelledby': 'break-title' },
        h('h1', { id: 'break-title' }, title),
        this.paragraphs(paragraphs),
        h('p', { class: 'break-left', id: 'break-left' }, 'Break time left: ', h('span', { id: 'break-clock', class: 'value' }, left)),
        h('div', { class: 'actions' }, h('button', { type: 'button', class: 'primary', id: 'page-continue', onclick: () => resolve() }, 'Continue when ready'))));
    });
  }

  /** Updates the break's countdown; at `over`, asks the participant to continue. */
  breakLeft(left, over) {
    const el = this.root.querySelector('#break-left');
    if (!el) return;
    if (over) el.textContent = 'The break is over. Please continue when you are ready.';
    else el.querySelector('#break-clock').textContent = left;
  }

  /** Waiting for the last records to be saved before the completion code. */
  finishing({ title, onRetry }) {
    this.mount('finishing', h('section', { class: 'card prose', 'aria-labelledby': 'fin-title' },
      h('h1', { id: 'fin-title' }, title),
      h('p', { id: 'fin-status', role: 'status' }, 'Saving your last responses. Please keep this page open.'),
      h('div', { class: 'actions' }, h('button', { type: 'button', class: 'secondary', id: 'fin-retry', onclick: onRetry }, 'Try again now'))));
  }

  finishingStatus(text) {
    const el = this.root.querySelector('#fin-status');
    if (el) el.textContent = text;
  }

  /** Offers the data as a file when the endpoint stays unreachable; resolves once downloaded. */
  downloadFallback({ contact, filename, makeBlob, intro, codeAfter = true }) {
    return new Promise((resolve) => {
      const btn = h('button', { type: 'button', class: 'primary', id: 'download-data' }, 'Download my responses');
      btn.addEventListener('click', () => {
        const url = URL.createObjectURL(makeBlob());
        const a = h('a', { href: url, download: filename });
        document.body.append(a); a.click(); a.remove();
        setTimeout(() => URL.revokeObjectURL(url), 10000);
        resolve();
      });
      this.mount('download', h('section', { class: 'card prose', 'aria-labelledby': 'dl-title' },
        h('h1', { id: 'dl-title' }, 'Please download your responses'),
        h('p', {}, intro),
        h('p', {}, codeAfter
          ? `Download the file, then send it to ${contact}. Your completion code appears after the download.`
          : `Download the file, then send it to ${contact}; the research team will confirm your participation when they receive it.`),
        h('p', { class: 'muted' }, 'The file is saved to your downloads folder as ', h('code', {}, filename), '.'),
        h('div', { class: 'actions' }, btn)));
    });
  }

  /** The completion code and/or redirect. */
  completion({ title, code, redirectUrl, delaySeconds }) {
    const parts = [h('p', {}, 'You have finished the study. Thank you for taking part.')];
    if (code) {
      parts.push(h('p', {}, 'Your completion code:'), h('p', { class: 'code', id: 'completion-code' }, code),
        h('p', { class: 'muted' }, 'Copy this code into the study platform (for example Prolific) to confirm that you finished.'));
    }
    if (redirectUrl) {
      parts.push(h('p', {}, `You will be returned to the study platform in ${delaySeconds} seconds. `,
        h('a', { href: redirectUrl, id: 'completion-link' }, 'Go back now')));
    }
    this.mount('completion', h('section', { class: 'card prose', 'aria-labelledby': 'done-title' }, h('h1', { id: 'done-title' }, title), parts));
  }
}
