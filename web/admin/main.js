// The researcher's console (web/admin.html, docs/collector.md "The console"), served by
// `trustaware serve` at /admin. Asks for the admin token once and keeps it in this module's
// memory only (never in the URL or in storage), sends it as a Bearer header, and polls the
// collector's admin API (docs/api.md): the overview, the sessions and the problem events of the
// chosen study, and the withdrawals' audit. Excluding a session, deleting a withdrawn
// participant's data, the record stream, the downloads and the results report are requests too; the report is the analysis module's (through ../analyze/report.js, as
// web/analyze.html shows it). Without a valid token nothing of the data is shown.
import { adminFetch, fetchExport, showReport } from '../analyze/report.js';
import { renderAudit, renderEvents, renderOverview, renderSessions, when } from './views.js';

/** How often the console asks again. */
const POLL_MS = 3000;
const base = window.location.origin;

/** @param {string} id */
const $ = (id) => /** @type {any} */ (document.getElementById(id));
const status = $('status');

/** The admin token: this tab's memory only. @type {string | null} */
let token = null;
/** @type {{overview: any, sessions: any[], events: any[], audit: any[], at: number} | null} */
let data = null;
/** @type {ReturnType<typeof setInterval> | null} */
let timer = null;
/** The session the exclusion dialog is about. @type {any} */
let excluding = null;
/** The session whose participant the withdrawal dialog is about. @type {any} */
let withdrawing = null;

/** @param {string} message @param {boolean} [error] */
function say(message, error = false) {
  status.textContent = message;
  status.classList.toggle('error', error);
}

/** The chosen study as a query string (`?study=...`), empty before the first overview. */
function studyQuery() {
  const id = $('study').value;
  return id ? `?study=${encodeURIComponent(id)}` : '';
}

/** GET `path` as JSON with the token. @param {string} path */
async function get(path) {
  return (await adminFetch(base, path, token)).json();
}

/** Hides every datum and says why (a refused token, or a collector that cannot be reached). @param {string} why */
function close(why) {
  if (timer) clearInterval(timer);
  timer = null;
  token = null;
  data = null;
  $('console').hidden = true;
  for (const id of ['counts', 'rows', 'problem-counts', 'events', 'sessions', 'audit']) $(id).tBodies[0].replaceChildren();
  $('withdraw-result').textContent = '';
  $('records').textContent = '';
  $('report').hidden = true;
  $('report').srcdoc = '';
  $('login').hidden = false;
  say(why, true);
}

/** The study list, kept on the chosen study when it is still there. @param {any[]} studies */
function fillStudies(studies) {
  const select = $('study');
  const chosen = select.value;
  const ids = studies.map((s) => s.study_id);
  if (ids.join('\n') === [...select.options].map((o) => o.value).join('\n')) return;
  select.replaceChildren(...ids.map((id) => new Option(id, id)));
  if (ids.includes(chosen)) select.value = chosen;
}

function renderAll() {
  if (!data) return;
  const study = data.overview.studies.find((s) => s.study_id === $('study').value) ?? data.overview.studies[0];
  if (!study) {
    say('No study yet: no study file and no session.');
    return;
  }
  renderOverview(study, data.overview.abandon_after_s);
  renderEvents(data.events, showRecords);
  renderAudit(data.audit.filter((a) => a.study_id === study.study_id));
  const n = renderSessions(data.sessions, $('filter').value, { records: (s) => showRecords(s.session_id), exclude: askExclusion, lift, withdraw: askWithdrawal, sort: renderAll });
  say(`Study ${study.study_id}: ${n} of ${data.sessions.length} sessions shown.`);
  tick();
}

/** "updated N s ago". */
function tick() {
  if (data) $('updated').textContent = `Updated ${Math.round((Date.now() - data.at) / 1000)} s ago (every ${POLL_MS / 1000} s).`;
}

/** Asks the collector for the overview, then the chosen study's sessions and problems. */
async function update() {
  if (token === null) return;
  try {
    const overview = await get('/api/v1/admin/overview');
    fillStudies(overview.studies);
    const q = studyQuery();
    if (q === '') {
      data = { overview, sessions: [], events: [], audit: [], at: Date.now() };
    } else {
      const [sessions, events, audit] = await Promise.all([get(`/api/v1/admin/sessions${q}`), get(`/api/v1/admin/events${q}`), get('/api/v1/admin/audit')]);
      data = { overview, sessions: sessions.sessions, events: events.events, audit: audit.audit, at: Date.now() };
    }
  } catch (e) {
    if (e.refused) close(`${e.message}. Nothing is shown without a valid token.`);
    else say(`${e.message} (the last data shown stays until the next update)`, true);
    return;
  }
  $('console').hidden = false;
  $('login').hidden = true;
  renderAll();
}

/** A session's whole record stream, on demand. @param {string} id */
async function showRecords(id) {
  try {
    const s = await get(`/api/v1/admin/sessions/${encodeURIComponent(id)}/records`);
    $('record-view').hidden = false;
    $('records-of').textContent = `Session ${s.session_id} of participant ${s.participant?.id ?? ''}: ${s.records.length} records, opened ${when(s.created_at_ms)}.`;
    $('records').textContent = s.records.map((r) => JSON.stringify(r)).join('\n');
    $('record-view').scrollIntoView();
  } catch (e) {
    say(e.message, true);
  }
}

/** @param {any} s */
function askExclusion(s) {
  excluding = s;
  $('exclude-who').textContent = `Participant ${s.participant_id}, session ${s.session_id}. Its data stay stored; the analysis and the counterbalancing leave it out.`;
  $('exclude-reason').value = '';
  $('exclude-dialog').showModal();
}

/** POSTs or DELETEs the exclusion, then updates everything. @param {string} method @param {any} s @param {string} [reason] */
async function setExclusion(method, s, reason) {
  try {
    await adminFetch(base, `/api/v1/admin/sessions/${encodeURIComponent(s.session_id)}/exclusion`, token, {
      method, headers: { 'content-type': 'application/json' }, body: method === 'POST' ? JSON.stringify({ reason }) : undefined,
    });
  } catch (e) {
    say(e.message, true);
    return;
  }
  await update();
  if (!$('report').hidden) await analyze();
}

/** @param {any} s */
const lift = (s) => setExclusion('DELETE', s);

/** @param {any} s */
function askWithdrawal(s) {
  withdrawing = s;
  $('withdraw-who').textContent = `Participant ${s.participant_id} (${s.platform}) withdraws from study ${s.study_id}: every session of theirs in it (all attempts) and every record of those sessions will be deleted.`;
  $('withdraw-confirm-id').value = '';
  $('withdraw-dialog').showModal();
}

/** Deletes the participant's data (DELETE the session: all their sessions go), then updates. @param {any} s */
async function withdraw(s) {
  let deleted;
  try {
    deleted = await (await adminFetch(base, `/api/v1/admin/sessions/${encodeURIComponent(s.session_id)}`, token, { method: 'DELETE' })).json();
  } catch (e) {
    say(e.message, true);
    return;
  }
  $('withdraw-result').textContent = `Participant ${s.participant_id}'s data are deleted: ${deleted.sessions} session(s) and ${deleted.records} record(s) of study ${deleted.study_id}.`;
  $('record-view').hidden = true;
  await update();
  if (!$('report').hidden) await analyze();
}

/** The export of every table, downloaded as a file (the token cannot go in a link). @param {HTMLButtonElement} b */
async function download(b) {
  const q = b.dataset.study !== undefined ? studyQuery() : '';
  const path = b.dataset.path + (b.dataset.path.includes('?') ? q.replace('?', '&') : q);
  try {
    const blob = await (await adminFetch(base, path, token)).blob();
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = b.dataset.file;
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  } catch (e) {
    say(e.message, true);
  }
}

/** The report of the completed sessions of the chosen study. */
async function analyze() {
  const note = $('analysis-status');
  note.textContent = 'Analyzing...';
  try {
    const exported = await fetchExport(base, token);
    try {
      await showReport($('report'), exported, { include_simulated: $('include-simulated').checked, include_incomplete: false, strict: false, study: $('study').value || null, min_answered: 0.5 });
    } finally {
      exported.free();
    }
    note.textContent = `Report of ${when(Date.now())} (below).`;
  } catch (e) {
    note.textContent = e.message;
  }
}

$('login').addEventListener('submit', async (/** @type {Event} */ e) => {
  e.preventDefault();
  const given = $('token').value.trim();
  $('token').value = '';
  if (given === '') { say('Enter the admin token.', true); return; }
  token = given;
  say('Checking the token...');
  await update();
  if (token !== null && !timer) timer = setInterval(update, POLL_MS);
});
$('logout').addEventListener('click', () => close('The token is forgotten. Enter it again to see the studies.'));
$('refresh').addEventListener('click', update);
$('study').addEventListener('change', update);
$('filter').addEventListener('input', renderAll);
$('analyze').addEventListener('click', analyze);
$('downloads').addEventListener('click', (/** @type {Event} */ e) => {
  const b = /** @type {HTMLElement} */ (e.target).closest('button');
  if (b) download(/** @type {HTMLButtonElement} */ (b));
});
$('exclude-form').addEventListener('submit', (/** @type {SubmitEvent} */ e) => {
  const submitter = /** @type {HTMLButtonElement | null} */ (e.submitter);
  if (submitter?.value !== 'exclude' || !excluding) return;
  const reason = $('exclude-reason').value.trim();
  if (reason === '') { e.preventDefault(); $('exclude-reason').focus(); return; }
  setExclusion('POST', excluding, reason);
});
$('withdraw-form').addEventListener('submit', (/** @type {SubmitEvent} */ e) => {
  const submitter = /** @type {HTMLButtonElement | null} */ (e.submitter);
  if (submitter?.value !== 'withdraw' || !withdrawing) return;
  const typed = $('withdraw-confirm-id');
  if (typed.value.trim() !== withdrawing.participant_id.trim()) {
    e.preventDefault();
    typed.setCustomValidity(`Type ${withdrawing.participant_id} exactly to delete this participant's data.`);
    typed.reportValidity();
    return;
  }
  withdraw(withdrawing);
});
$('withdraw-confirm-id').addEventListener('input', () => $('withdraw-confirm-id').setCustomValidity(''));
setInterval(tick, 1000);
