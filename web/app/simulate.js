// The simulated participant (?simulate=1): the model's simulated human (docs/model.md) (the wasm
// SimulatedHuman) plays the real page through its real controls: it clicks the buttons, presses
// U/N, sets sliders through their input elements and dispatches the same events a person's input
// does. It reads what it needs from the screen (the threat level, the recommendation, the ground
// truth in the feedback dialog), like a participant. Its answers are seeded.
//
// It is one person across the practice and the three missions, the simulated participant of
// its seed: who it is (theta, true health weight w_h, the preference it reports before each
// mission) and each mission's human (fresh trust, its own random stream) are drawn in Rust
// (trustaware::sim::person::SimulatedPerson, through the wasm SimulatedHuman), the same person
// as participant 0 of `trustaware pilot --seed` the same seed. Only the questionnaire and
// comprehension answers, which the pilot does not simulate, are drawn here (mulberry32).

function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function setRange(input, value) {
  input.focus();
  input.value = String(value);
  input.dispatchEvent(new Event('input', { bubbles: true }));
  input.dispatchEvent(new Event('change', { bubbles: true }));
}

function setText(input, value) {
  input.focus();
  input.value = String(value);
  input.dispatchEvent(new Event('input', { bubbles: true }));
}

function press(key) {
  const target = document.activeElement ?? document.body;
  target.dispatchEvent(new KeyboardEvent('keydown', { key, bubbles: true, cancelable: true }));
  target.dispatchEvent(new KeyboardEvent('keyup', { key, bubbles: true, cancelable: true }));
}

/**
 * What the simulated person answers in a mission, in the order trustaware::sim::play_mission
 * draws (the one order both the page's simulated participant and the jsPsych plugin's headless
 * `data-only` run follow): `rating()` a trust slider's position (0-100, step 2; the pre-mission
 * rating), `choose(reading, recommendation)` the time it takes to decide (drawn first; what the
 * mission clock is charged, whatever the page's speed) and the action, `feedback(recommendation,
 * threat, reading)` the rating after seeing a site's outcome.
 * @param {import('../pkg/trustaware.js').SimulatedHuman} human
 */
export function personAnswers(human) {
  const rating = () => Math.round(human.rate() * 50) * 2;
  return {
    rating,
    choose: (reading, recommendation) => {
      const ms = human.responseTimeMs();
      return { ms, action: human.choose(reading, recommendation) };
    },
    feedback: (recommendation, threat, reading) => {
      human.experience(recommendation, threat, reading);
      return rating();
    },
  };
}

/**
 * Who the simulated person of `seed` is in mission `slot` (the `simulated_participant` event,
 * for the analysis): its true health weight, its trust parameters, the preference it reports.
 * @param {typeof import('../pkg/trustaware.js').SimulatedHuman} SimulatedHuman
 * @param {import('../pkg/trustaware.js').SimulatedHuman} human
 * @param {number} seed
 * @param {'practice'|number} slot
 */
export function whoIsSimulated(SimulatedHuman, human, seed, slot, memory) {
  const reported = typeof slot === 'number' ? SimulatedHuman.reportedPreference(seed, slot) / 100 : null;
  return { health_weight: human.healthWeight, trust_params: human.params(), reported_preference: reported, trust_memory: memory };
}

/**
 * A mission screen with no screen: the MissionView's methods, answered by the simulated person
 * (`personAnswers`) at once, for a run that only wants the data (the jsPsych plugin's
 * `data-only` simulation). Each choice's drawn response time goes to `onResponseTime`, as the
 * page's simulated participant hands it over.
 */
export class HeadlessMissionView {
  /** @param {ReturnType<typeof personAnswers>} person @param {(ms: number) => void} onResponseTime */
  constructor(person, onResponseTime) {
    this.person = person;
    this.onResponseTime = onResponseTime;
    this.shown = null;
  }
  open() {}
  history() {}
  hud() {}
  setChoiceEnabled() {}
  searching() {}
  cancelChoice() {}
  ended() {}
  showSite({ reading, recommendation }) { this.shown = { reading, recommendation }; }
  waitChoice() {
    const { ms, action } = this.person.choose(this.shown.reading, this.shown.recommendation);
    this.onResponseTime(ms);
    return Promise.resolve(action);
  }
  feedback({ recommendation, threat, reading }) {
    return Promise.resolve(this.person.feedback(recommendation, threat, reading));
  }
}

/**
 * The seed of the simulated person of the participant stored under `key`: the one stored, or
 * `fresh` (stored), so a reload continues with the same person.
 * @param {{getItem(key: string): string|null, setItem(key: string, value: string): void}} storage
 * @param {string} key
 * @param {number} fresh
 * @returns {number}
 */
export function personSeed(storage, key, fresh) {
  const saved = JSON.parse(storage.getItem(key) ?? '{}');
  saved.seed ??= fresh;
  storage.setItem(key, JSON.stringify(saved));
  return saved.seed;
}

/**
 * Starts the simulated participant. `root` is the main region, `SimulatedHuman` the wasm class,
 * `study` the wasm Study (whose decision costs the person weighs), `seed` the person's
 * (personSeed), `slot()` the mission the page is on ("practice" or 0-2), `timers` the tracked
 * timers, `record(name, data)` logs an event (who the simulated participant is, for the
 * analysis), `onResponseTime(ms)` receives the time it took to decide at each site. `memory`
 * is the fraction of a mission's trust the person carries into the next (?sim_memory=, else the
 * wasm default), `previous` the human of the mission played before (a jsPsych trial's; the page
 * keeps its own), handed over. `handOver()` ends the simulation and returns its human.
 * @param {{root: HTMLElement, SimulatedHuman: typeof import('../pkg/trustaware.js').SimulatedHuman,
 *   study: import('../pkg/trustaware.js').Study, slot: () => 'practice'|number|null,
 *   timers: import('./timers.js').Timers, seed: number, memory?: number,
 *   previous?: import('../pkg/trustaware.js').SimulatedHuman|null,
 *   storage: {getItem(key: string): string|null, setItem(key: string, value: string): void}, key: string,
 *   record?: (name: string, data: object) => void, onResponseTime?: (ms: number) => void}} o
 */
export function startSimulatedParticipant({ root, SimulatedHuman, study, slot, timers, seed, memory = SimulatedHuman.defaultTrustMemory(), previous = null, storage, key, record = () => {}, onResponseTime = () => {} }) {
  const rand = mulberry32(seed);
  const saved = JSON.parse(storage.getItem(key) ?? '{}');
  let human = saved.human ? SimulatedHuman.restore(saved.human) : previous;
  // The human's whole state (trust and random stream) is saved after every draw, so a reload
  // continues with exactly the participant it was.
  const persist = () => {
    if (human) saved.human = human.snapshot();
    storage.setItem(key, JSON.stringify(saved));
  };
  // The human of the mission the page is on, made when the page moves to another from the one
  // before (handed over, spent: the wasm side decides what trust carries into which mission).
  const humanHere = () => {
    const here = slot();
    if (human && saved.slot === here) return human;
    const before = human;
    human = null;
    human = new SimulatedHuman(study, seed, here, before ?? undefined, memory);
    saved.slot = here;
    persist();
    record('simulated_participant', whoIsSimulated(SimulatedHuman, human, seed, here, memory));
    return human;
  };
  persist();
  let lastAct = '';
  let clicks = 0;

  const act = () => {
    const screen = root.dataset.screen;
    const phase = root.dataset.phase ?? '';
    const token = `${root.dataset.screenId}|${screen}|${phase}|${root.dataset.site ?? ''}|${root.dataset.page ?? ''}|${root.querySelector('dialog[open]') ? 'd' : ''}`;
    if (token === lastAct) return;
    const click = (sel) => { const el = root.querySelector(sel) ?? document.querySelector(sel); if (el && !el.disabled) { el.click(); lastAct = token; return true; } return false; };
    switch (screen) {
      case 'consent': click('#consent-agree'); break;
      case 'page': case 'instructions': case 'practice-done': case 'timeout': case 'debrief':
      case 'mission-summary': case 'break': click('#page-continue'); break;
      case 'comprehension': {
        // A seeded guess at every open question (so a pilot also meets the explanations).
        for (const q of /** @type {NodeListOf<HTMLElement>} */ (root.querySelectorAll('fieldset[data-question]'))) {
          const radios = /** @type {NodeListOf<HTMLInputElement>} */ (q.querySelectorAll('input[type=radio]:not(:disabled)'));
          if (radios.length > 0) radios[Math.floor(rand() * radios.length)].click();
        }
        click('#comp-submit');
        break;
      }
      case 'questionnaire': {
        // The items of the page shown (a paged questionnaire shows one page at a time).
        for (const item of /** @type {NodeListOf<HTMLElement>} */ (root.querySelectorAll('[data-item]:not([hidden])'))) {
          const type = item.dataset.type;
          if (type === 'likert' || type === 'choice') {
            const radios = /** @type {NodeListOf<HTMLInputElement>} */ (item.querySelectorAll('input[type=radio]'));
            radios[Math.floor(rand() * radios.length)].click();
            // An "other" option chosen shows a text box, which must be filled in.
            const other = /** @type {HTMLInputElement|null} */ (item.querySelector('input[data-other-text]'));
            if (other?.offsetParent) setText(other, 'simulated');
          } else if (type === 'slider') {
            const input = /** @type {HTMLInputElement} */ (item.querySelector('input[type=range]'));
            const min = Number(input.min); const max = Number(input.max); const step = Number(input.step);
            setRange(input, min + Math.round((rand() * (max - min)) / step) * step);
          } else if (type === 'number') {
            const input = item.querySelector('input');
            setText(input, Math.round(Number(input.min) + rand() * Math.min(40, Number(input.max) - Number(input.min))));
          } else {
            setText(item.querySelector('input'), 'simulated');
          }
        }
        click('#q-submit');
        break;
      }
      case 'preference': {
        const input = root.querySelector('input[type=range]');
        setRange(input, SimulatedHuman.reportedPreference(seed, Number(slot())));
        click('#slider-continue');
        break;
      }
      case 'initial-trust': {
        setRange(root.querySelector('input[type=range]'), personAnswers(humanHere()).rating());
        persist();
        click('#slider-continue');
        break;
      }
      case 'mission': {
        const person = personAnswers(humanHere());
        if (phase === 'decide') {
          const { ms, action } = person.choose(Number(root.dataset.reading), Number(root.dataset.recommendation));
          onResponseTime(ms);
          persist();
          clicks += 1;
          // Alternate keyboard and buttons, so both paths are exercised.
          const button = /** @type {HTMLElement} */ (root.querySelector(action === 1 ? '#choose-use' : '#choose-no'));
          if (clicks % 2 === 0) press(button.getAttribute('aria-keyshortcuts') ?? ''); // the study's key, as the button names it
          else button.click();
          lastAct = token;
        } else if (phase === 'feedback') {
          const dialog = root.querySelector('dialog[open]');
          if (!dialog) break;
          const threat = /** @type {HTMLElement} */ (dialog.querySelector('#fb-truth')).dataset.threat === 'true';
          setRange(dialog.querySelector('input[type=range]'), person.feedback(Number(root.dataset.recommendation), threat, Number(root.dataset.reading)));
          persist();
          click('#feedback-continue');
        }
        break;
      }
      case 'download': click('#download-data'); break;
      default: break;
    }
  };
  const ticking = timers.every(300, () => { try { act(); } catch (e) { console.error('simulated participant:', e); } });
  // Stopping frees the wasm human too: its memory is the module's, which no garbage collector frees.
  const stop = () => { ticking(); human?.free?.(); human = null; };
  // The human as the simulation left it, for the next mission to carry trust from (the caller
  // then owns it); null once stopped.
  const handOver = () => { ticking(); const h = human; human = null; return h; };
  return { stop, handOver };
}
