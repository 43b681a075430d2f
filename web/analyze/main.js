// The analysis page (web/analyze.html, docs/analysis.md "In the browser"): reads the chosen or
// dropped export (read chunk by chunk into the analysis module, never whole in JS), or fetches it from a collector with the admin token (held in this tab's memory
// only: never in the URL or in storage), and the form's options, asks the analysis module for the report's HTML (the
// CLI's, by the same Rust: crate/src/wasm_analysis/) and shows it in a frame that runs no
// script (both through ./report.js, which the console shares). Nothing is computed here.
import { fetchExport, readExport, showReport } from './report.js';

/** @param {string} id */
const input = (id) => /** @type {HTMLInputElement} */ (document.getElementById(id));
const status = /** @type {HTMLElement} */ (document.getElementById('status'));
const frame = /** @type {HTMLIFrameElement} */ (document.getElementById('report'));
const download = /** @type {HTMLAnchorElement} */ (document.getElementById('download'));
const drop = /** @type {HTMLElement} */ (document.getElementById('drop'));
/** The export read (in the analysis module's memory), analyzed again when an option changes. @type {import('../pkg-analysis/analysis.js').ExportFile | null} */
let exported = null;
/** @type {string | null} */
let url = null;

/** The form as the module's options (the CLI's flags). */
function options() {
  const study = input('study').value.trim();
  return {
    include_simulated: input('include-simulated').checked,
    include_incomplete: input('include-incomplete').checked,
    strict: input('strict').checked,
    study: study === '' ? null : study,
    min_answered: Number(input('min-answered').value),
  };
}

/** @param {string} message @param {boolean} [error] */
function say(message, error = false) {
  status.textContent = message;
  status.classList.toggle('error', error);
}

/** Says what went wrong and shows no report (none, or an earlier one, would mislead). @param {string} message */
function fail(message) {
  say(message, true);
  frame.hidden = true;
  download.hidden = true;
}

async function analyze() {
  if (exported === null) return;
  let html;
  try {
    html = await showReport(frame, exported, options());
  } catch (e) {
    fail(e.message);
    return;
  }
  if (url) URL.revokeObjectURL(url);
  url = URL.createObjectURL(new Blob([html], { type: 'text/html' }));
  download.href = url;
  download.hidden = false;
  say('Report ready (below). Download it to print it or keep it.');
}

/**
 * Reads an export with `read` in place of the one kept (freed), then analyzes it; says why
 * when it cannot be read.
 * @param {() => Promise<import('../pkg-analysis/analysis.js').ExportFile>} read
 */
async function keep(read) {
  exported?.free();
  exported = null;
  try {
    exported = await read();
  } catch (e) {
    fail(e.message);
    return;
  }
  await analyze();
}

/** @param {File} file */
async function read(file) {
  say(`Reading ${file.name}...`);
  await keep(() => readExport(file.stream(), file.size));
}

/**
 * The export from the collector at the form's address (this page's own origin when left empty),
 * with the admin token as a Bearer header; says what went wrong in the collector's own words.
 */
async function loadFromCollector() {
  const base = input('collector-url').value.trim().replace(/\/+$/, '') || window.location.origin;
  const token = input('collector-token').value.trim();
  if (token === '') { fail('Enter the admin token (the collector prints where it keeps it when it starts).'); return; }
  say(`Loading the export from ${base}...`);
  await keep(() => fetchExport(base, token));
}

document.getElementById('collector-load').addEventListener('click', loadFromCollector);
input('file').addEventListener('change', () => { const f = input('file').files[0]; if (f) read(f); });
document.getElementById('analyze-form').addEventListener('change', (e) => {
  const id = /** @type {HTMLElement} */ (e.target).id;
  if (id !== 'file' && !id.startsWith('collector-')) analyze();
});
drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
drop.addEventListener('dragleave', () => drop.classList.remove('over'));
drop.addEventListener('drop', (e) => {
  e.preventDefault();
  drop.classList.remove('over');
  const f = e.dataTransfer.files[0];
  if (f) read(f);
});
