// The study's one slider: the preference and initial-trust screens, slider items in
// questionnaires and the trust rating in the mission's feedback dialog all use it. It starts
// unanswered (a hollow thumb, "—" for the value, a hint, `aria-valuetext` "not answered yet"),
// and the participant's first press on it answers, wherever it lands: a pointer press or a
// touch tap (on the thumb at its start position too, where the browser fires no `input`), or a
// key (arrows, Home, End, Page Up/Down, or Space/Enter to take the value it shows). So every
// value, the starting one included, can be given by pointer, touch and keyboard, and no value
// is harder to give than the others.
import { h, nextId } from './dom.js';
import { formatNumber, t } from '../strings.js';

/** Keys that answer on a focused slider: they move it (or, at an end, would), or take its value. */
const ANSWER_KEYS = new Set(['ArrowLeft', 'ArrowRight', 'ArrowUp', 'ArrowDown', 'Home', 'End', 'PageUp', 'PageDown', ' ', 'Enter']);

/** The starting position: the middle of the scale, on a step. */
export function sliderStart(min, max, step) {
  return min + Math.round((max - min) / 2 / step) * step;
}

/**
 * A slider from `min` to `max` by `step`, its thumb at `start` (default the middle), with the
 * end labels `left` and `right`. `onAnswer(value)` runs at the first answer and at every change
 * after it. The caller labels it (`<label for={slider.input.id}>`) and places `slider.el`.
 * @param {{min: number, max: number, step: number, start?: number, left?: string, right?: string,
 *   id?: string, onAnswer?: (value: number) => void}} o
 */
export function answerSlider({ min, max, step, start = sliderStart(min, max, step), left = '', right = '', id = nextId('slider'), onAnswer = () => {} }) {
  const hint = h('p', { class: 'slider-hint', id: `${id}-hint` }, t('slider.hint'));
  const input = /** @type {HTMLInputElement} */ (h('input', {
    type: 'range', id, min, max, step, value: start, class: 'untouched',
    'aria-describedby': `${id}-ends ${id}-hint`, 'aria-valuetext': t('slider.not_answered'),
  }));
  const out = h('output', { for: id, class: 'slider-value', 'aria-hidden': 'true' }, '—');
  let answered = false;
  const answer = () => {
    if (!answered) {
      answered = true;
      input.classList.remove('untouched');
      input.removeAttribute('aria-valuetext');
      hint.hidden = true;
      hint.textContent = '';
    }
    out.textContent = formatNumber(Number(input.value), { maximumFractionDigits: 6 });
    onAnswer(Number(input.value));
  };
  // A mouse or pen press answers at once with where the thumb is; if the browser then moves it
  // there, the `input` that follows updates the answer, and the release confirms where it
  // ended. A touch answers on its release: a finger that lands on the slider to scroll the
  // page gets a pointercancel instead, and answers nothing.
  for (const type of ['input', 'change', 'pointerup', 'click']) input.addEventListener(type, answer);
  input.addEventListener('pointerdown', (ev) => { if (ev.pointerType !== 'touch') answer(); });
  // A key that moves the thumb fires `input`; one that cannot (Home at the minimum, an arrow
  // at an end) or that only takes the value (Space, Enter) answers on its release.
  let keyDown = false;
  input.addEventListener('keydown', (ev) => {
    keyDown = ANSWER_KEYS.has(ev.key) && !ev.altKey && !ev.ctrlKey && !ev.metaKey;
    if (keyDown && ev.key === ' ') ev.preventDefault(); // not a page scroll
  });
  input.addEventListener('keyup', (ev) => {
    if (keyDown && ANSWER_KEYS.has(ev.key)) answer();
    keyDown = false;
  });
  const el = h('div', { class: 'answer-slider' },
    h('div', { class: 'slider-row' }, input, out),
    h('div', { class: 'slider-ends', id: `${id}-ends` }, h('span', {}, t('slider.end', { value: min, label: left })), h('span', {}, t('slider.end', { value: max, label: right }))),
    hint);
  return {
    el, input,
    get answered() { return answered; },
    /** The answer, or null before the first. */
    value: () => (answered ? Number(input.value) : null),
  };
}
