// The analysis page (web/analyze.html, docs/analysis.md "In the browser"): reads the chosen or
// dropped export and the form's options, asks the analysis module for the report's HTML (the
// CLI's, by the same Rust: crate/src/wasm_analysis.rs) and shows it in a frame that runs no
// script. Nothing is computed here.
import init, { analyzeExport } from '../pkg-analysis/analysis.js';

const $ = (id) => document.getElementById(id);
const ready = init();
let text = null;
let url = null;

/** The form as the module's options (the CLI's flags). */
function options() {
  const study = $('study').value.trim();
  return {
    include_simulated: $('include-simulated').checked,
    include_incomplete: $('include-incomplete').checked,
    strict: $('strict').checked,
    study: study === '' ? null : study,
    min_answered: Number($('min-answered').value),
  };
}

function status(message, error = false) {
  $('status').textContent = message;
  $('status').classList.toggle('error', error);
}

async function analyze() {
  if (text === null) return;
  await ready;
  const frame = $('report');
  let html;
  try {
    html = analyzeExport(text, options());
  } catch (e) {
    status(e.message, true);
    frame.hidden = true;
    $('download').hidden = true;
    return;
  }
  frame.onload = () => { frame.style.height = `${frame.contentDocument.documentElement.scrollHeight + 24}px`; };
  frame.srcdoc = html;
  frame.hidden = false;
  if (url) URL.revokeObjectURL(url);
  url = URL.createObjectURL(new Blob([html], { type: 'text/html' }));
  $('download').href = url;
  $('download').hidden = false;
  status('Report ready (below). Download it to print it or keep it.');
}

async function read(file) {
  status(`Reading ${file.name}...`);
  text = await file.text();
  await analyze();
}

$('file').addEventListener('change', () => { const f = $('file').files[0]; if (f) read(f); });
$('analyze-form').addEventListener('change', (e) => { if (e.target.id !== 'file') analyze(); });
const drop = $('drop');
drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
drop.addEventListener('dragleave', () => drop.classList.remove('over'));
drop.addEventListener('drop', (e) => {
  e.preventDefault();
  drop.classList.remove('over');
  const f = e.dataTransfer.files[0];
  if (f) read(f);
});
