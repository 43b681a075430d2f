// The page's own words: the catalogue of every interface string the study page builds (buttons,
// the screens of the flow, the mission view, the feedback dialog, the slider, the size message,
// the saving status and the error messages), in English, and `t(key, values)`, which gives a
// string in the study's language: the study config's `strings` override any key, its `locale`
// (BCP 47) formats the numbers and the clock, and a key the study leaves out falls back to
// English. The config check (config.js) refuses unknown keys and lists missing ones.
// docs/study.md "Translating a study" documents the fields and lists every key with its text.
// @ts-check

/**
 * key -> English text. `{name}` placeholders are filled by `t()`; numbers among the values are
 * written as the locale writes them.
 * @type {Readonly<Record<string, string>>}
 */
export const STRINGS = Object.freeze({
  // Buttons
  'button.continue': 'Continue',
  'button.start_practice': 'Start the practice',
  'button.finish': 'Finish',
  'button.back': 'Back',
  'button.next': 'Next',
  'button.check_answers': 'Check my answers',
  'button.continue_when_ready': 'Continue when ready',
  'button.retry': 'Try again now',
  'button.download': 'Download my responses',
  'page.skip_link': 'Skip to content',
  // The two choices at a site, as the buttons, the recommendation and the feedback name them
  'action.use': 'Use the RARV',
  'action.without': 'Go without the RARV',
  // Screens the flow builds
  'connecting.title': 'Connecting…',
  'connecting.message': 'We cannot reach the study server yet ({error}). Retrying; please keep this page open.',
  'already_completed.title': 'You have already completed this study',
  'already_completed.message': 'Our records show that this participant ID has already completed the study. Thank you! You do not need to do it again.',
  'declined.prolific': 'On Prolific, please return your submission (the "Return" button on the study page) so that your place goes to someone else. You will not be penalised for returning it.',
  'declined.mturk': 'On Mechanical Turk, please return the HIT so that another worker can take it.',
  'declined.sona': 'On SONA, you may cancel your sign-up for this study; no credit is given for it.',
  'hidden_tab.pause': 'stops',
  'hidden_tab.run': 'keeps running',
  'questionnaire.after_mission': 'After mission {mission_number} of 3',
  'mission.title': 'Mission {mission_number} of 3',
  'practice.title': 'Practice',
  'initial_trust.note': 'An AI agent helps you in each mission.',
  'timeout.status': 'The mission time is up.',
  'timeout.title': 'Time is up',
  'timeout.message': 'The mission clock ran out after {sites_searched} of {sites_total} sites. The sites left unsearched count as threats met without the RARV.',
  // Questionnaires
  'questionnaire.page': 'Page {page} of {pages} (questions {first} to {last} of {total})',
  'questionnaire.wrong_one': 'Please answer or correct the highlighted question: each says what is needed.',
  'questionnaire.wrong_many': 'Please answer or correct the {count} highlighted questions: each says what is needed.',
  'item.optional': '(optional)',
  'item.likert_point': 'point {point}',
  'item.required_likert': 'Please choose one of the points.',
  'item.required_choice': 'Please choose one of the options.',
  'item.required_slider': 'Please give your answer on the slider.',
  'item.required_text': 'Please type an answer.',
  'item.required_number': 'Please enter a number from {min} to {max}.',
  'item.number_digits': 'Enter a number, using digits only (for example 34).',
  'item.number_range': 'Enter a number from {min} to {max}.',
  'item.whole_range': 'Enter a whole number from {min} to {max}.',
  'item.step_range': 'Enter a number from {min} to {max} in steps of {step}.',
  'item.other_describe': '{option}: please describe',
  'item.other_missing': 'Please describe your answer in the box under "{option}".',
  // The comprehension check
  'comprehension.not_quite': 'Not quite. ',
  'comprehension.you_answered': 'You answered: {answer}.',
  'comprehension.again': 'Please answer again.',
  'comprehension.correct': 'Correct.',
  'comprehension.missing': 'Please answer every question ({count} left).',
  // Sliders
  'slider.hint': 'Not answered yet: click or tap the line (the middle too), or use the arrow keys.',
  'slider.not_answered': 'not answered yet',
  'slider.end': '{value}: {label}',
  // The mission screen
  'map.title': 'Map of the search area',
  'map.desc': '{num_sites} sites along a route; the legend below the map names each marker.',
  'map.legend': 'Map legend',
  'legend.current': 'Current site',
  'legend.upcoming': 'Not searched yet',
  'legend.clear': 'Searched: no threat',
  'legend.threat': 'Searched: threat',
  'legend.rarv': 'Thick ring: the RARV was used',
  'legend.team': 'Your team',
  'legend.drone': 'Drone',
  'legend.route': 'Route',
  'hud.label': 'Mission status',
  'hud.site': 'Site',
  'hud.health': 'Health',
  'hud.time': 'Time left',
  'hud.site_of': '{site} of {num_sites}',
  'panel.title': 'Drone report',
  'panel.threat': 'Threat level',
  'panel.search_without': 'Average search time without the RARV',
  'panel.search_with': 'Average search time with the RARV',
  'panel.seconds': '{seconds} s',
  'panel.agent': 'AI agent',
  'panel.recommends': 'The agent recommends: {action}',
  'panel.choices': 'Your choice',
  'mission.choose': 'Choose with a button, or press {use_key} or {without_key}.',
  'mission.searching_with': 'Deploying the RARV and searching the site…',
  'mission.searching_without': 'Searching the site without the RARV…',
  // The feedback dialog after each site
  'feedback.title': 'Site {site}: what happened',
  'feedback.reading': 'Threat level (drone)',
  'feedback.recommended': 'The agent recommended',
  'feedback.chose': 'You chose',
  'feedback.threat': 'Threat present',
  'feedback.yes': 'Yes',
  'feedback.no': 'No',
  'feedback.time': 'Time taken',
  'feedback.protected': 'A threat was present. The RARV protected you.',
  'feedback.lost': 'A threat was present. You lost {health_lost} health points.',
  'feedback.at_zero': 'A threat was present. Your health was already at 0.',
  'feedback.clear': 'No threat was present.',
  'feedback.paused': 'The mission clock is paused.',
  // Summaries and the break
  'summary.sites': 'Sites searched',
  'summary.health': 'Health left',
  'summary.time': 'Time left',
  'summary.score': 'Team score',
  'summary.of': '{value} of {total}',
  'summary.clock_ran_out': 'The mission clock ran out; the sites left unsearched counted as threats met without the RARV.',
  'break.left': 'Break time left: {clock}',
  'break.over': 'The break is over. Please continue when you are ready.',
  // Saving, the download fallback and completion (what the collector's answers mean to the participant)
  'saving.title': 'Saving your responses',
  'saving.last': 'Saving your last responses. Please keep this page open.',
  'saving.still_trying': 'Still trying to save ({pending} responses waiting). Please keep this page open.',
  'download.title': 'Please download your responses',
  'download.unreachable': 'We could not reach the study server to save your responses.',
  'download.local': 'This study stores your responses on your computer.',
  'download.send_then_code': 'Download the file, then send it to {contact}. Your completion code appears after the download.',
  'download.send': 'Download the file, then send it to {contact}; the research team will confirm your participation when they receive it.',
  'download.file': 'The file is saved to your downloads folder as {filename}.',
  'completion.title': 'Thank you!',
  'completion.finished': 'You have finished the study. Thank you for taking part.',
  'completion.code': 'Your completion code:',
  'completion.code_hint': 'Copy this code into the study platform (for example Prolific) to confirm that you finished.',
  'completion.returning': 'You will be returned to the study platform in {seconds} seconds. {link}',
  'completion.go_back': 'Go back now',
  // The saving status in the header and the notice under it
  'status.saving': 'Saving…',
  'status.saved': 'All responses saved',
  'status.retrying': 'Connection problem, retrying ({pending} waiting)',
  'status.offline_kept': 'Cannot reach the server; your responses are kept in this browser ({pending} waiting)',
  'status.offline': 'Cannot reach the server; still trying ({pending} waiting). Please keep this page open',
  'status.refused': 'The server refused some responses ({pending} waiting); they will be offered as a download at the end',
  'notice.storage': 'Your browser does not let this page store your answers (a private window, or blocked storage). Please do not reload or close this page until the end: a reload would start the study again.',
  // The window-size message
  'size.title': 'Please make the window larger',
  'size.message': 'This study needs a larger window than this one, on a laptop or desktop computer.',
  'size.fix': 'Press {ctrl} + {zero} ({cmd} + {zero} on a Mac) to reset the zoom, or make the window larger (or full screen).',
  'size.now': 'The study needs a window of at least {width} × {height} pixels; yours is now {window_width} × {window_height}.',
  'size.continues': 'The study continues where you left off as soon as the window is large enough.',
  // Errors that stop the study
  'fatal.load': 'This study could not start in this browser: a part of it (WebAssembly) could not be loaded ({error}). Please open the study link in an up-to-date Chrome, Edge, Firefox or Safari, with no extension blocking it.',
  'fatal.reload': 'Something went wrong: {error}. Please reload the page; your answers so far are kept.',
  'fatal.no_storage': 'Something went wrong: {error}. Your browser does not let this page keep your answers, so reloading starts the study again. Please contact the research team.',
});

/** The choice keys of a study that names none: U(se) and N(o), English mnemonics. */
export const DEFAULT_CHOICE_KEYS = Object.freeze({ use: 'U', without: 'N' });

/** Named keys a study may choose besides a single letter or digit, and how a button shows them. */
export const NAMED_KEYS = Object.freeze({ ArrowLeft: '←', ArrowRight: '→', ArrowUp: '↑', ArrowDown: '↓' });

/** Scripts written right to left (ISO 15924), for the page's `dir`. */
const RTL_SCRIPTS = ['Arab', 'Hebr', 'Thaa', 'Syrc', 'Nkoo', 'Adlm', 'Rohg', 'Mand', 'Samr'];

/** The study's language: set once by `useStudyStrings`; English until then. */
let current = { locale: 'en', strings: /** @type {Record<string, string>} */ ({}) };

/**
 * Makes `t()` speak the study's language: `config.locale` (default `en`) and `config.strings`
 * (overrides by key). Call once the config is valid. Returns `{lang, dir}` for `<html>`.
 * @param {{locale?: string, strings?: Record<string, string>}} config
 */
export function useStudyStrings(config) {
  current = { locale: config.locale ?? 'en', strings: config.strings ?? {} };
  return { lang: current.locale, dir: textDirection(current.locale) };
}

/** `rtl` for a locale written right to left (its likely script is), else `ltr`. */
export function textDirection(locale) {
  const script = new Intl.Locale(locale).maximize().script;
  return script !== undefined && RTL_SCRIPTS.includes(script) ? 'rtl' : 'ltr';
}

/** The study's text for `key` (its override, else English), placeholders filled from `values`. */
export function t(key, values = {}) {
  return fill(template(key), values);
}

/**
 * Like `t()`, but for a text with elements in it: returns a list of strings and the `values`
 * that are not strings or numbers (DOM nodes) in place of their placeholders, for `h()`.
 * @returns {Array<string | object>}
 */
export function tParts(key, values = {}) {
  const used = new Set();
  return template(key).split(/(\{\w+\})/).filter((p) => p !== '').map((p) => {
    const name = /^\{(\w+)\}$/.exec(p)?.[1];
    if (name === undefined || !(name in values)) return p;
    const v = values[name];
    if (typeof v !== 'object' || v === null) return formatValue(v);
    // A node placed twice ({zero} in the size message) is copied: a node has one place.
    if (used.has(v)) return v.cloneNode(true);
    used.add(v);
    return v;
  });
}

function template(key) {
  if (!Object.hasOwn(STRINGS, key)) throw new Error(`no interface string "${key}" (web/app/strings.js)`);
  return Object.hasOwn(current.strings, key) ? current.strings[key] : STRINGS[key];
}

/**
 * `{name}` placeholders in a text filled from `values` (unknown ones left as they are;
 * validateConfig refuses them in the texts the page fills). Numbers are shown as a person of the
 * study's locale reads them: at most one decimal, thousands grouped (English 1,400; 2.5; 23.3).
 */
export function fill(text, values) {
  return String(text).replace(/\{(\w+)\}/g, (m, k) => (k in values ? formatValue(values[k]) : m));
}

function formatValue(v) {
  return typeof v === 'number' ? formatNumber(v) : String(v);
}

/** A number as the study's locale writes it, at most one decimal. */
export function formatNumber(x, { maximumFractionDigits = 1 } = {}) {
  return x.toLocaleString(current.locale, { maximumFractionDigits });
}

/** A fraction 0..1 as a whole percent, as the locale writes it (English 42%). */
export function formatPercent(x) {
  return new Intl.NumberFormat(current.locale, { style: 'percent', maximumFractionDigits: 0 }).format(x);
}

/** Mission seconds as the clock shows them, `m:ss` in the locale's digits (rounded up). */
export function formatClock(seconds) {
  const s = Math.max(0, Math.ceil(seconds));
  const digits = (n, width) => n.toLocaleString(current.locale, { minimumIntegerDigits: width, useGrouping: false });
  return `${digits(Math.floor(s / 60), 1)}:${digits(s % 60, 2)}`;
}

/** A choice key as its button shows it (`U`, `←`). */
export function keyLabel(key) {
  return Object.hasOwn(NAMED_KEYS, key) ? NAMED_KEYS[key] : key.toUpperCase();
}

/** The study's two choice keys (`choice_keys`, default U and N). */
export function choiceKeys(config) {
  return { ...DEFAULT_CHOICE_KEYS, ...(config.choice_keys ?? {}) };
}
