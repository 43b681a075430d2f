// DataPipe (https://pipe.jspsych.org) writing to the researcher's OSF project. DataPipe stores
// files, not streams: each batch of records becomes one JSON file named by the participant, the
// session and the batch's seq range; DataPipe's condition API picks the Latin-square row.
//
// What DataPipe answers (its functions/api-data.js and api-condition.js): `POST {api}/data/`
// with `{experimentID, filename, data}` -> 201 `{message: "Success"}`; any refusal is a 400
// with `{error, message}` (MISSING_PARAMETER, DATA_COLLECTION_NOT_ACTIVE, SESSION_LIMIT_REACHED,
// OSF_FILE_EXISTS, ...). `POST {api}/condition/` with `{experimentID}` -> 200 `{condition: n}`
// (older versions: the bare number). File names must be unique, so a batch whose first attempt
// arrived but whose answer was lost comes back as OSF_FILE_EXISTS: the same name means the
// same seq range of the same session, i.e. the same records, so that counts as stored.
// A retry after more records were queued sends a wider range under a new name, so a file can
// repeat records of another; every record carries its `seq`: drop duplicates by (session, seq).

export const DATAPIPE_API = 'https://pipe.jspsych.org/api';

export function datapipeEndpoint({ experiment_id: experimentId, api = DATAPIPE_API, timeout_ms: timeoutMs = 30000 }, { fetchImpl = fetch.bind(globalThis) } = {}) {
  const base = api.replace(/\/$/, '');
  let sessionId = null;
  let participantKey = 'p';
  const keyOf = (participant) => `${participant.platform}-${participant.id}`.replace(/[^A-Za-z0-9_-]/g, '_').slice(0, 80);
  const post = async (path, body) => {
    const res = await fetchImpl(`${base}/${path}/`, {
      method: 'POST', headers: { 'content-type': 'application/json', accept: '*/*' }, body: JSON.stringify(body),
      signal: AbortSignal.timeout(timeoutMs),
    });
    const text = await res.text().catch(() => '');
    let data = null;
    try { data = JSON.parse(text); } catch { /* not JSON */ }
    if (!res.ok) {
      throw Object.assign(new Error(`DataPipe answered HTTP ${res.status}${data?.error ? `: ${data.error}` : ''}`), { code: data?.error ?? null });
    }
    return data;
  };
  return {
    kind: 'datapipe',
    async start({ participant, makeSessionId }) {
      sessionId = makeSessionId();
      participantKey = keyOf(participant);
      let conditionOrder = null;
      try {
        const r = await post('condition', { experimentID: experimentId });
        const n = typeof r === 'number' ? r : r?.condition;
        if (Number.isInteger(n)) conditionOrder = n;
      } catch { /* condition assignment off or unreachable: the deterministic order */ }
      return { sessionId, conditionOrder, resumed: false, completed: false, ackedThrough: -1 };
    },
    resume(id, participant) { sessionId = id; if (participant) participantKey = keyOf(participant); },
    async send(records) {
      const first = records[0].seq; const last = records[records.length - 1].seq;
      try {
        await post('data', {
          experimentID: experimentId,
          filename: `${participantKey}_${sessionId}_${String(first).padStart(6, '0')}-${String(last).padStart(6, '0')}.json`,
          data: JSON.stringify({ session_id: sessionId, records }),
        });
      } catch (e) {
        if (e.code !== 'OSF_FILE_EXISTS') throw e;
      }
      return last;
    },
    async complete() { return { completionCode: null }; },
  };
}
