// What the study page hands a survey platform's parent page when it is embedded in one (a
// Qualtrics question; docs/embedding.md, "Qualtrics"): ready-made embedded-data fields, each
// within the platform's size limit per field. A field over the limit is never cut to fit: it is
// left out and named in `trustaware_over_limit`, and the summary (the per-mission measures, the
// session id, the completion code) says where the full data are.

/** Characters per embedded-data field, Qualtrics' documented limit (docs/embedding.md). */
export const DEFAULT_PARENT_FIELD_CHARS = 15000;

/**
 * The fields for the parent: `trustaware_session`, `trustaware_code`, `trustaware_summary`
 * (JSON: `session_id`, `completion_code`, `records`, `full_data`, `missions`: each mission's
 * summary record as the engine wrote it), with `withRecords` (the postmessage endpoint: the
 * parent is where the data go) one JSON field `trustaware_<kind>` per record kind of `kinds`
 * (the engine's list, `recordKinds()`), and `trustaware_over_limit`: the fields left out
 * because they exceed `limit` characters ('' when none).
 * `fullData` names where the complete records are (the collector, the parent's records).
 */
export function parentFields({ records, sessionId, code, fullData, withRecords, kinds, limit = DEFAULT_PARENT_FIELD_CHARS }) {
  const summary = {
    session_id: sessionId,
    completion_code: code ?? null,
    records: records.length,
    full_data: fullData,
    missions: records.filter((r) => r.kind === 'mission_summary').map((r) => r.data),
  };
  const candidates = { trustaware_session: sessionId, trustaware_code: code ?? '', trustaware_summary: JSON.stringify(summary) };
  if (withRecords) {
    for (const kind of kinds) candidates[`trustaware_${kind}`] = JSON.stringify(records.filter((r) => r.kind === kind));
  }
  const fields = {};
  const over = [];
  for (const [name, value] of Object.entries(candidates)) {
    // String length counts UTF-16 units, never fewer than the characters the platform counts.
    if (value.length > limit) over.push(name); else fields[name] = value;
  }
  fields.trustaware_over_limit = over.join(',');
  return fields;
}
