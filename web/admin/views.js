// The console's tables (web/admin.html, docs/collector.md "The console"): each renders what the
// collector's admin API answered, as text (never as HTML: participant ids and event fields are
// whatever a browser sent). The counts, the balance and the problems are the collector's.

/**
 * @param {string} tag @param {string | number | null | undefined} [text] @param {string} [cls]
 * @returns {any} the element
 */
export function el(tag, text, cls) {
  const e = document.createElement(tag);
  if (text !== undefined && text !== null) e.textContent = String(text);
  if (cls) e.className = cls;
  return e;
}

/** @param {HTMLElement} row @param {any[]} list @param {string} [tag] */
function cells(row, list, tag = 'td') {
  for (const c of list) {
    const cell = el(tag);
    if (c instanceof Node) cell.append(c); else cell.textContent = c === null || c === undefined ? '' : String(c);
    row.append(cell);
  }
}

/** A time stamp (ms since the epoch) as `YYYY-MM-DD hh:mm:ss` UTC. @param {number | null} ms */
export function when(ms) {
  return ms === null || ms === undefined ? '' : new Date(ms).toISOString().replace('T', ' ').slice(0, 19);
}

/** @param {number | null} s */
const seconds = (s) => (s === null || s === undefined ? 'none yet' : `${s.toFixed(1)} s`);

/** @param {HTMLTableElement} table @param {[string, string | number][]} pairs */
function keyValues(table, pairs) {
  const body = table.tBodies[0];
  body.replaceChildren();
  for (const [k, v] of pairs) {
    const tr = el('tr');
    cells(tr, [k], 'th');
    tr.firstElementChild.setAttribute('scope', 'row');
    cells(tr, [v]);
    body.append(tr);
  }
}

/**
 * The overview of one study (`GET /api/v1/admin/overview`).
 * @param {object} study one of `studies` @param {number} abandonAfterS
 */
export function renderOverview(study, abandonAfterS) {
  const s = study.sessions;
  keyValues(/** @type {HTMLTableElement} */ (document.getElementById('counts')), [
    ['Started', s.started], ['In progress', s.in_progress], ['Completed', s.completed],
    ['Abandoned', s.abandoned], ['Rejected by the replay', s.rejected ?? 0], ['Excluded (of those)', s.excluded], ['Simulated (apart)', s.simulated],
  ]);
  document.getElementById('window').textContent = `A session is abandoned once it has been silent for ${abandonAfterS} s (trustaware serve --abandon-after); it then frees its Latin-square row.`;
  const body = /** @type {HTMLTableElement} */ (document.getElementById('rows')).tBodies[0];
  body.replaceChildren();
  for (const r of study.condition_orders) {
    const tr = el('tr', undefined, r.uneven ? 'uneven' : '');
    cells(tr, [r.order_row, r.condition_order.join(' → '), r.completed, r.active, r.participants, r.target, r.uneven ? 'uneven' : 'even']);
    body.append(tr);
  }
  document.getElementById('durations').textContent = `Median mission duration: ${seconds(study.median_mission_s)}; median time per site: ${seconds(study.median_site_s)} (over ${study.missions_measured} mission summaries of sessions that count).`;
  keyValues(/** @type {HTMLTableElement} */ (document.getElementById('problem-counts')), Object.entries(study.problems));
}

/**
 * The problem events (`GET /api/v1/admin/events`), each linked to its session's row.
 * @param {object[]} events @param {(id: string) => void} show
 */
export function renderEvents(events, show) {
  const body = /** @type {HTMLTableElement} */ (document.getElementById('events')).tBodies[0];
  body.replaceChildren();
  if (events.length === 0) {
    const tr = el('tr');
    const td = el('td', 'No problems.');
    td.colSpan = 5;
    tr.append(td);
    body.append(tr);
  }
  for (const e of events) {
    const tr = el('tr');
    const link = el('a', e.session_id.slice(0, 8));
    link.setAttribute('href', `#session-${e.session_id}`);
    link.addEventListener('click', () => show(e.session_id));
    cells(tr, [when(e.at_ms), e.kind, e.participant_id, link, JSON.stringify(e.detail)]);
    body.append(tr);
  }
}

/**
 * The sessions table's columns: heading, the value it sorts by, and the cell (the value when absent).
 * @type {[string, (s: any) => any, ((s: any) => any)?][]}
 */
const COLUMNS = [
  ['Participant', (s) => s.participant_id],
  ['Platform', (s) => s.platform],
  ['State', (s) => s.state],
  ['Created', (s) => s.created_at_ms, (s) => when(s.created_at_ms)],
  ['Last seen', (s) => s.last_seen_at_ms, (s) => when(s.last_seen_at_ms)],
  ['Mission, site', (s) => (s.mission ?? -1) * 1000 + (s.site ?? -1), (s) => (s.mission === null ? '' : `${s.mission + 1}, ${s.site + 1}`)],
  ['Records', (s) => s.records],
  ['Problems', (s) => s.problems],
  ['Completion code', (s) => s.completion_code ?? ''],
  ['Excluded', (s) => s.exclusion_reason ?? '', (s) => (s.excluded ? `yes: ${s.exclusion_reason}` : '')],
  ['Simulated', (s) => (s.simulated ? 1 : 0), (s) => (s.simulated ? 'yes' : '')],
];

/** How the sessions table is sorted: a column and a direction. */
export const sorting = { column: 3, descending: false };

/**
 * The sessions (`GET /api/v1/admin/sessions`) matching `filter`, sorted by `sorting`, each with
 * its record stream, exclusion and withdrawal buttons.
 * @param {object[]} sessions @param {string} filter
 * @param {{records: (s: object) => void, exclude: (s: object) => void, lift: (s: object) => void, withdraw: (s: object) => void, sort: () => void}} on
 */
export function renderSessions(sessions, filter, on) {
  const table = /** @type {HTMLTableElement} */ (document.getElementById('sessions'));
  const head = table.tHead.rows[0];
  head.replaceChildren();
  COLUMNS.forEach(([name], i) => {
    const th = el('th');
    th.setAttribute('scope', 'col');
    const b = el('button', name, 'sort');
    b.type = 'button';
    if (sorting.column === i) th.setAttribute('aria-sort', sorting.descending ? 'descending' : 'ascending');
    b.addEventListener('click', () => {
      sorting.descending = sorting.column === i ? !sorting.descending : false;
      sorting.column = i;
      on.sort();
    });
    th.append(b);
    head.append(th);
  });
  const actions = el('th', 'Actions');
  actions.setAttribute('scope', 'col');
  head.append(actions);
  const needle = filter.trim().toLowerCase();
  const shown = sessions.filter((s) => needle === '' || [s.participant_id, s.session_id, s.state, s.completion_code ?? '', s.exclusion_reason ?? '']
    .some((t) => t.toLowerCase().includes(needle)));
  const key = COLUMNS[sorting.column][1];
  shown.sort((a, b) => {
    const x = key(a);
    const y = key(b);
    const c = x < y ? -1 : x > y ? 1 : 0;
    return sorting.descending ? -c : c;
  });
  const body = table.tBodies[0];
  body.replaceChildren();
  for (const s of shown) {
    const tr = el('tr', undefined, s.excluded ? 'excluded' : '');
    tr.id = `session-${s.session_id}`;
    cells(tr, COLUMNS.map(([, sortKey, show]) => (show ?? sortKey)(s)));
    const td = el('td', undefined, 'actions');
    const records = el('button', 'Records');
    records.type = 'button';
    records.setAttribute('aria-label', `Records of ${s.participant_id}`);
    records.addEventListener('click', () => on.records(s));
    const toggle = el('button', s.excluded ? 'Lift exclusion' : 'Exclude');
    toggle.type = 'button';
    toggle.setAttribute('aria-label', `${s.excluded ? 'Lift exclusion of' : 'Exclude'} ${s.participant_id}`);
    toggle.addEventListener('click', () => (s.excluded ? on.lift(s) : on.exclude(s)));
    const withdraw = el('button', 'Withdraw');
    withdraw.type = 'button';
    withdraw.setAttribute('aria-label', `Withdraw ${s.participant_id}: delete their data`);
    withdraw.addEventListener('click', () => on.withdraw(s));
    td.append(records, toggle, withdraw);
    tr.append(td);
    body.append(tr);
  }
  return shown.length;
}

/**
 * The withdrawals (`GET /api/v1/admin/audit`), newest first: when, the study and how much was
 * deleted (the audit keeps no id).
 * @param {{at_ms: number, action: string, study_id: string, sessions: number, records: number}[]} audit
 */
export function renderAudit(audit) {
  const table = /** @type {HTMLTableElement} */ (document.getElementById('audit'));
  table.tBodies[0].replaceChildren(...[...audit].reverse().map((a) => {
    const tr = el('tr');
    cells(tr, [when(a.at_ms), a.action, a.study_id, a.sessions, a.records]);
    return tr;
  }));
  table.hidden = audit.length === 0;
  document.getElementById('audit-none').hidden = audit.length > 0;
}
