// postMessage to the parent page (a Qualtrics or LimeSurvey question embedding the study in an
// iframe; web/examples/qualtrics-parent.html is the recipe). Protocol, every message tagged
// `source: 'trustaware'` (page -> parent) or `source: 'trustaware-parent'` (parent -> page):
//   page {type:'start', id, study_id, participant}   parent {type:'session', id, session_id?, condition_order?}
//   page {type:'records', id, records}               parent {type:'ack', id, acked_through}
//   page {type:'complete', id}                       parent {type:'completed', id, completion_code?}
// The parent answers each request by its `id`; no answer within the timeout counts as a failure
// and is retried like a network error. After 'completed' the page posts (main.js, unanswered)
//   page {type:'finished', completion_code, session_id, fields}
// with the embedded-data fields of parent-fields.js (docs/embedding.md, Qualtrics).

/**
 * @param {{target_origin?: string, timeout_ms?: number}} [config]
 * @param {{win?: Window}} [deps]
 */
export function postMessageEndpoint({ target_origin: targetOrigin, timeout_ms: timeoutMs = 5000 } = {}, { win = window } = {}) {
  // Records and the completion code go to one named origin only (the config validation says so
  // too): with '*', any page framing the study would receive them.
  if (typeof targetOrigin !== 'string' || targetOrigin === '' || targetOrigin === '*') {
    throw new Error('the postmessage endpoint needs target_origin: the parent page\'s origin, not "*"');
  }
  let nextId = 1;
  const waiting = new Map();
  win.addEventListener('message', (ev) => {
    const m = ev.data;
    if (!m || m.source !== 'trustaware-parent') return;
    if (ev.origin !== targetOrigin) return;
    const w = waiting.get(m.id);
    if (w) { waiting.delete(m.id); w.resolve(m); }
  });
  const ask = (message) => new Promise((resolve, reject) => {
    if (win.parent === win) { reject(new Error('no parent page to post to (the page is not embedded)')); return; }
    const id = nextId++;
    const timer = setTimeout(() => { waiting.delete(id); reject(new Error('the parent page did not answer')); }, timeoutMs);
    waiting.set(id, { resolve: (m) => { clearTimeout(timer); resolve(m); } });
    win.parent.postMessage({ source: 'trustaware', id, ...message }, targetOrigin);
  });
  return {
    kind: 'postmessage',
    async start({ studyId, participant, makeSessionId }) {
      const r = await ask({ type: 'start', study_id: studyId, participant });
      return {
        sessionId: r.session_id ?? makeSessionId(), conditionOrder: r.condition_order ?? null,
        resumed: false, completed: !!r.completed, ackedThrough: r.acked_through ?? -1,
      };
    },
    resume() {},
    async send(records) {
      const r = await ask({ type: 'records', records });
      if (typeof r.acked_through !== 'number') throw new Error('the parent page answered without acked_through');
      return r.acked_through;
    },
    async complete() {
      const r = await ask({ type: 'complete' });
      return { completionCode: r.completion_code ?? null };
    },
  };
}
