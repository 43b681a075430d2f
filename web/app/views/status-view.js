// The saving indicator in the header (a polite live region) and the notice under it (an alert)
// for what the participant must know, such as answers not surviving a reload.
export class StatusView {
  constructor(el, noticeEl = null) { this.el = el; this.noticeEl = noticeEl; }
  show({ state, pending, kept = true }) {
    const text = {
      saving: 'Saving…',
      saved: 'All responses saved',
      retrying: `Connection problem, retrying (${pending} waiting)`,
      offline: kept
        ? `Cannot reach the server; your responses are kept in this browser (${pending} waiting)`
        : `Cannot reach the server; still trying (${pending} waiting). Please keep this page open`,
      error: `The server refused some responses (${pending} waiting); they will be offered as a download at the end`,
    }[state] ?? '';
    this.el.textContent = text;
    this.el.dataset.state = state;
  }
  /** Browser storage is unavailable: the answers live only in this page. */
  storageUnavailable() {
    if (!this.noticeEl || !this.noticeEl.hidden) return;
    this.noticeEl.textContent = 'Your browser does not let this page store your answers (a private window, or blocked storage). Please do not reload or close this page until the end: a reload would start the study again.';
    this.noticeEl.hidden = false;
  }
  /**
   * The researcher's warnings that the study is not ready to go live (a pilot, or a visitor
   * without a platform id): a closed flag in the header, opened on demand, so it takes no room
   * from the study.
   */
  pilotWarnings(problems) {
    const bar = this.el.parentElement;
    if (!bar || bar.querySelector('#pilot-warnings')) return;
    const d = document.createElement('details');
    d.id = 'pilot-warnings';
    d.className = 'pilot-flag';
    const summary = document.createElement('summary');
    summary.textContent = `Not ready to go live (${problems.length})`;
    const list = document.createElement('ul');
    for (const p of problems) {
      const li = document.createElement('li');
      const code = document.createElement('code');
      code.textContent = p.field;
      li.append(code, `: ${p.reason}`);
      list.append(li);
    }
    d.append(summary, list);
    bar.insertBefore(d, this.el);
  }
}
