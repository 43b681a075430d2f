// The one tracked timer helper (lab.js style): every delay, clock and animation in the page goes
// through it, so `?speed=N` makes all of them N times faster and nothing is left ticking when a
// screen is torn down.
//
// Times given to and returned by a Timers are in *study* milliseconds: at speed N one study
// second lasts 1/N real seconds.

export class Timers {
  /** @param {number} speed  study milliseconds per real millisecond (>= 1 in practice). */
  constructor(speed = 1, { now = () => performance.now() } = {}) {
    this.speed = speed;
    this.realNow = now;
    this.pending = new Set();
  }

  /** Study milliseconds since the page loaded (monotonic). */
  now() {
    return this.realNow() * this.speed;
  }

  /** Calls `fn` after `ms` study milliseconds; returns a cancel function. */
  after(ms, fn) {
    const id = setTimeout(() => { this.pending.delete(cancel); fn(); }, Math.max(0, ms / this.speed));
    const cancel = () => { clearTimeout(id); this.pending.delete(cancel); };
    this.pending.add(cancel);
    return cancel;
  }

  /** Calls `fn` every `ms` study milliseconds; returns a cancel function. */
  every(ms, fn) {
    const id = setInterval(fn, Math.max(1, ms / this.speed));
    const cancel = () => { clearInterval(id); this.pending.delete(cancel); };
    this.pending.add(cancel);
    return cancel;
  }

  /** A promise resolved after `ms` study milliseconds. */
  sleep(ms) {
    return new Promise((resolve) => this.after(ms, resolve));
  }

  /** Cancels every timer still pending. */
  cancelAll() {
    for (const cancel of [...this.pending]) cancel();
  }
}

/**
 * A pausable stopwatch over a Timers, counting study seconds: the time a participant spends
 * deciding at a site, which the flow charges to the mission engine's clock when they choose.
 * `elapsed()` is `base` plus the running stretch; `pause()` folds the stretch into `base`.
 */
export class Stopwatch {
  constructor(timers, baseSeconds = 0) {
    this.timers = timers;
    this.base = baseSeconds;
    this.startedAt = null;
  }
  get running() { return this.startedAt !== null; }
  start() { if (this.startedAt === null) this.startedAt = this.timers.now(); }
  pause() {
    if (this.startedAt !== null) {
      this.base += (this.timers.now() - this.startedAt) / 1000;
      this.startedAt = null;
    }
  }
  /** Adds `seconds` (a search's cost) to the clock. */
  add(seconds) { this.base += seconds; }
  elapsed() {
    return this.base + (this.startedAt === null ? 0 : (this.timers.now() - this.startedAt) / 1000);
  }
}
