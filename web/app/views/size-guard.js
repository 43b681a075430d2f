// The window-size check. The study needs a window of at least `min_screen` CSS pixels; a
// participant can shrink the window or zoom in (Ctrl +) at any moment, which makes the CSS
// viewport smaller. While the window is too small a modal message covers the study and says how
// to fix it; the study underneath is left exactly as it was (same screen, same site, same
// answers typed), and when the window is big enough again the message goes and the participant
// carries on. This module owns the message's selectors (#size-guard); its words are the
// interface strings' (strings.js) and the config's min_screen.message.
import { h } from './dom.js';
import { t, tParts } from '../strings.js';

export class SizeGuard {
  /**
   * @param {{width: number, height: number, message: string}} min  the config's min_screen
   * @param {{onChange?: (tooSmall: boolean, size: {width: number, height: number}) => void}} [o]
   */
  constructor(min, { onChange = () => {} } = {}) {
    this.min = min;
    this.onChange = onChange;
    this.shown = false;
    this.size = h('p', { id: 'size-guard-now', class: 'muted' });
    this.dialog = h('dialog', { id: 'size-guard', class: 'size-guard', 'aria-labelledby': 'size-guard-title' },
      h('h2', { id: 'size-guard-title', tabindex: '-1' }, t('size.title')),
      h('p', {}, min.message),
      h('p', { id: 'size-guard-fix' }, tParts('size.fix', { ctrl: h('kbd', {}, 'Ctrl'), zero: h('kbd', {}, '0'), cmd: h('kbd', {}, 'Cmd') })),
      this.size,
      h('p', {}, t('size.continues')));
    this.dialog.addEventListener('cancel', (ev) => ev.preventDefault()); // Esc cannot dismiss it
    // While shown, no key reaches the study (U/N must not choose behind the message); the
    // browser's own shortcuts (Ctrl+0, Tab) still work, as only propagation is stopped.
    window.addEventListener('keydown', (ev) => { if (this.shown) ev.stopPropagation(); }, true);
  }

  tooSmall() {
    return window.innerWidth < this.min.width || window.innerHeight < this.min.height;
  }

  /** Starts watching: resizes, and zoom (which changes the CSS viewport and fires both). */
  start() {
    document.body.append(this.dialog);
    const check = () => this.check();
    window.addEventListener('resize', check);
    // matchMedia reports crossing the threshold even where a zoom step fires no resize.
    const query = window.matchMedia(`(min-width: ${this.min.width}px) and (min-height: ${this.min.height}px)`);
    query.addEventListener('change', check);
    // A modal dialog opened later (the feedback dialog after a search) would sit above the
    // message in the top layer: raise the message again.
    new MutationObserver((records) => {
      if (this.shown && records.some((r) => r.target !== this.dialog && r.target instanceof HTMLDialogElement && r.target.open)) this.raise();
    }).observe(document.body, { subtree: true, attributes: true, attributeFilter: ['open'] });
    this.check();
  }

  check() {
    const small = this.tooSmall();
    // Pixel sizes as digits, ungrouped (1024, not 1,024).
    this.size.textContent = t('size.now', { width: String(this.min.width), height: String(this.min.height), window_width: String(window.innerWidth), window_height: String(window.innerHeight) });
    if (small === this.shown) return;
    this.shown = small;
    if (small) {
      this.raise();
    } else {
      this.dialog.close();
      // Back to where the participant was (a modal underneath takes focus back by itself).
      if (this.returnFocus instanceof HTMLElement && this.returnFocus.isConnected) this.returnFocus.focus({ preventScroll: true });
    }
    document.documentElement.dataset.tooSmall = String(small);
    this.onChange(small, { width: window.innerWidth, height: window.innerHeight });
  }

  /** Shows the message as the topmost modal dialog. */
  raise() {
    const active = document.activeElement;
    if (active && !this.dialog.contains(active)) this.returnFocus = active;
    if (this.dialog.open) this.dialog.close();
    this.dialog.showModal();
    /** @type {HTMLElement} */ (this.dialog.querySelector('h2')).focus({ preventScroll: true });
  }
}
