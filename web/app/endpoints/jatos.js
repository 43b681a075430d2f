// JATOS (https://www.jatos.org): the page runs as a JATOS component; JATOS serves `jatos.js`
// next to the component's HTML. Each batch is appended to the component's result data as JSON
// lines (one record per line); the participant is JATOS's worker id. The parts of jatos.js used:
// `onLoad`, `studyResultId`, `workerId`, `urlQueryParameters` (the study link's URL parameters,
// e.g. Prolific's), `appendResultData(string)` and `endStudyWithoutRedirect(successful, message)`
// (`endStudyAjax` in JATOS before 3.8), each returning a promise.

function loadScript(src) {
  return new Promise((resolve, reject) => {
    const s = document.createElement('script');
    s.src = src;
    s.onload = resolve;
    s.onerror = () => { s.remove(); reject(new Error(`could not load ${src}; is the page running inside JATOS?`)); };
    document.head.append(s);
  });
}

/** @param {{script?: string}} [config] */
export function jatosEndpoint({ script = 'jatos.js' } = {}) {
  let loading = null;
  // jatos.js is loaded once, on first use: at the start, or after a reload mid-study (resume).
  const ready = () => {
    loading ??= (async () => {
      if (!globalThis.jatos) await loadScript(script);
      await new Promise((resolve) => globalThis.jatos.onLoad(resolve));
      return globalThis.jatos;
    })().catch((e) => { loading = null; throw e; });
    return loading;
  };
  return {
    kind: 'jatos',
    async start({ makeSessionId }) {
      const jatos = await ready();
      return {
        sessionId: String(jatos.studyResultId ?? makeSessionId()),
        participant: { platform: 'jatos', id: String(jatos.workerId ?? 'unknown') },
        platformIds: jatos.urlQueryParameters ?? {},
        conditionOrder: null, resumed: false, completed: false, ackedThrough: -1,
      };
    },
    resume() { ready().catch(() => { /* send() retries the load */ }); },
    async send(records) {
      const jatos = await ready();
      await jatos.appendResultData(records.map((r) => JSON.stringify(r)).join('\n') + '\n');
      return records[records.length - 1].seq;
    },
    async complete() {
      const jatos = await ready();
      const end = jatos.endStudyWithoutRedirect ?? jatos.endStudyAjax;
      if (end) await end.call(jatos, true, 'completed');
      return { completionCode: null };
    },
  };
}
