// The saving indicator in the header (a polite live region) and the notice under it (an alert)
// for what the participant must know, such as answers not surviving a reload; the words are the
// interface strings' (strings.js). The researcher's pilot warnings are in English.
import { t } from '../strings.js';

export class StatusView {
  constructor(el, noticeEl = null) { this.el = el; this.noticeEl = noticeEl; }
  show({ state, pending, kept = true }) {
    const key = {
      saving: 'status.saving',
      saved: 'status.saved',
      retrying: 'status.retrying',
      offline: kept ? 'status.offline_kept' : 'status.offline',
      error: 'status.refused',
    }[state];
    const text = key ? t(key, { pending }) : '';
    this.el.textContent = text;
    this.el.dataset.state = state;
  }
  /** Browser storage is unavailable: the answers live only in this page. */
  storageUnavailable() {
    if (!this.noticeEl || !this.noticeEl.hidden) return;
    this.noticeEl.textContent = t('notice.storage');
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
