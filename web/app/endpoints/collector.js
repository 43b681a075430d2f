// The project's collector (`trustaware serve`, docs/api.md): sessions, record batches
// acknowledged with `acked_through`, completion with the study's code. Every write carries the
// session's token (given once, when the session is made; the flow keeps it in its saved state):
// `Authorization: Bearer` on requests, `session_token` in a beacon's body (it cannot set headers).

export class HttpError extends Error {
  constructor(status, body) {
    super(`HTTP ${status}${body?.error ? `: ${body.error}` : ''}`);
    this.status = status;
    this.body = body;
  }
}

/**
 * A beacon is capped by the browser (Chromium: 64 KiB in flight per page; `sendBeacon` returns
 * false and sends nothing above it), so a beacon carries the oldest records that fit.
 */
export const BEACON_MAX_BYTES = 60000;

async function postJson(url, body, fetchImpl, timeoutMs, token = null) {
  // A request that hangs (a stalled connection) must fail, or the queue would wait on it forever.
  const headers = { 'content-type': 'application/json' };
  if (token) headers.authorization = `Bearer ${token}`;
  const res = await fetchImpl(url, {
    method: 'POST', headers, body: JSON.stringify(body),
    credentials: 'omit', keepalive: false, signal: AbortSignal.timeout(timeoutMs),
  });
  let data = null;
  try { data = await res.json(); } catch { /* not JSON */ }
  if (!res.ok) throw new HttpError(res.status, data);
  return data;
}

/**
 * The longest prefix of `records` whose `{"records": [...], "session_token"}` body stays under
 * `maxBytes`.
 */
export function beaconBody(records, maxBytes = BEACON_MAX_BYTES, token = null) {
  const enc = new TextEncoder();
  const tail = token ? `,"session_token":${JSON.stringify(token)}` : '';
  let size = '{"records":[]}'.length + enc.encode(tail).length;
  const fit = [];
  for (const r of records) {
    const n = enc.encode(JSON.stringify(r)).length + (fit.length > 0 ? 1 : 0);
    if (size + n > maxBytes) break;
    size += n;
    fit.push(r);
  }
  if (fit.length === 0) return null;
  return JSON.stringify(token ? { records: fit, session_token: token } : { records: fit });
}

export function collectorEndpoint({ url = '', timeout_ms: timeoutMs = 30000 } = {}, { fetchImpl = fetch.bind(globalThis) } = {}) {
  const base = url.replace(/\/$/, '');
  let sessionId = null;
  let sessionToken = null;
  const recordsUrl = () => `${base}/api/v1/sessions/${encodeURIComponent(sessionId)}/records`;
  return {
    kind: 'collector',
    /** The completion code comes from the collector (its study file), never from the page. */
    givesCode: true,
    /**
     * Opens a session; `resume` (`{sessionId, sessionToken}` this browser kept) resumes it.
     * Without it, a participant who has a session gets a new attempt (`attempt` > 0).
     */
    async start({ studyId, participant, configHash, client, resume }) {
      const body = { study_id: studyId, participant, config_hash: configHash, client };
      if (resume?.sessionId && resume?.sessionToken) body.resume = { session_id: resume.sessionId, session_token: resume.sessionToken };
      const r = await postJson(`${base}/api/v1/sessions`, body, fetchImpl, timeoutMs);
      sessionId = r.session_id;
      // A resumed session's token is not sent again: the one this browser kept stays valid.
      sessionToken = r.session_token ?? (r.resumed ? resume?.sessionToken ?? null : null);
      return {
        sessionId, sessionToken, conditionOrder: r.condition_order, resumed: !!r.resumed, completed: !!r.completed,
        ackedThrough: r.acked_through ?? -1, attempt: Number.isInteger(r.attempt) ? r.attempt : 0,
        nextSeq: Number.isInteger(r.next_seq) ? r.next_seq : null,
        // The seeds of missions 0-2 the collector dealt (it replays the missions on them).
        missionSeeds: Array.isArray(r.mission_seeds) && r.mission_seeds.length === 3 && r.mission_seeds.every(Number.isSafeInteger) ? r.mission_seeds : null,
      };
    },
    resume(id, _participant, session) { sessionId = id; sessionToken = session?.sessionToken ?? null; },
    /**
     * Whether this participant already completed the study (in any browser), asked before
     * consent so a returning participant is told at once. `null` when the collector cannot say
     * (unreachable, refused): the study then goes on, and session creation still refuses a
     * repeat.
     */
    async completedBefore({ studyId, participant }) {
      try {
        const r = await postJson(`${base}/api/v1/participants/status`, { study_id: studyId, participant: { platform: participant.platform, id: participant.id } }, fetchImpl, Math.min(timeoutMs, 5000));
        return typeof r?.completed === 'boolean' ? r.completed : null;
      } catch {
        return null;
      }
    },
    /**
     * Sends a batch; returns the seq everything up to which is stored. A 200 stores the whole
     * batch (one transaction), so that is at least the batch's last seq even when the
     * collector's `acked_through` stops lower, at a gap another browser of the same session
     * has yet to fill.
     */
    async send(records) {
      const r = await postJson(recordsUrl(), { records }, fetchImpl, timeoutMs, sessionToken);
      if (typeof r?.acked_through !== 'number') throw new Error('collector answered without acked_through');
      return Math.max(r.acked_through, records.length > 0 ? records[records.length - 1].seq : -1);
    },
    /** The seq after the stored ones as far as the collector counts them (after a 409). */
    async nextSeq() {
      const r = await postJson(recordsUrl(), { records: [] }, fetchImpl, timeoutMs, sessionToken);
      if (typeof r?.acked_through !== 'number') throw new Error('collector answered without acked_through');
      return r.acked_through + 1;
    },
    /**
     * Hands the oldest pending records to the browser to deliver even if the page goes away.
     * Nothing is acknowledged by it: the records stay queued and are sent again by `send`,
     * which the collector answers idempotently. The body is `application/json` like `send`'s.
     */
    beacon(records) {
      if (!sessionId || !navigator.sendBeacon) return false;
      const body = beaconBody(records, BEACON_MAX_BYTES, sessionToken);
      if (!body) return false;
      return navigator.sendBeacon(recordsUrl(), new Blob([body], { type: 'application/json' }));
    },
    async complete() {
      const r = await postJson(`${base}/api/v1/sessions/${encodeURIComponent(sessionId)}/complete`, {}, fetchImpl, timeoutMs, sessionToken);
      return { completionCode: r?.completion_code ?? null };
    },
  };
}
