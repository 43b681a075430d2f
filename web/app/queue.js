// The record queue: every record gets the next `seq`, is written to browser storage at once,
// and stays there until the endpoint acknowledges it. Flushing retries with exponential
// backoff on network errors and non-2xx answers; the "sent" mark moves only after success.
//
// A 409 (the endpoint already holds that seq with other content) is not a network problem and
// retrying the same batch would fail forever: it means two writers numbered records alike (the
// same participant in two browsers) or a bug. The queue records an `event` `seq_conflict`,
// renumbers its unacknowledged records above what the endpoint holds, and sends them again, so
// nothing collides and nothing is lost.

const MAX_BATCH = 200;

/**
 * How long the endpoint asked to wait before the next try, in ms (0 if it did not): an error's
 * `retryAfterMs`, or the collector's 429/503 body `retry_after_s` (its Retry-After header, for
 * an endpoint whose error carries only the status and the body).
 */
export function retryAfterMs(error) {
  if (Number.isFinite(error?.retryAfterMs) && error.retryAfterMs > 0) return error.retryAfterMs;
  const s = error?.body?.retry_after_s;
  return (error?.status === 429 || error?.status === 503) && Number.isFinite(s) && s > 0 ? s * 1000 : 0;
}
/** Conflicts in a row (without a successful batch between) before the queue gives up. */
export const MAX_CONFLICTS = 8;

export class RecordQueue {
  /**
   * @param {object} o
   * @param {{getItem(key: string): string|null, setItem(key: string, value: string): void, removeItem(key: string): void}} o.storage
   *   localStorage (or a stand-in: web/app/storage.js's SafeStorage)
   * @param {string} o.key           storage key of this session's queue
   * @param {import('./timers.js').Timers} o.timers
   * @param {(status: {state: 'saving'|'saved'|'retrying'|'offline'|'error', pending: number, error?: string}) => void} o.onStatus
   * @param {() => number} [o.random]  for the retry jitter
   */
  constructor({ storage, key, timers, onStatus = () => {}, random = Math.random }) {
    this.storage = storage;
    this.key = key;
    this.timers = timers;
    this.onStatus = onStatus;
    this.random = random;
    const saved = JSON.parse(storage.getItem(key) ?? 'null');
    this.nextSeq = saved?.nextSeq ?? 0;
    this.ackedThrough = saved?.ackedThrough ?? -1;
    this.records = saved?.records ?? [];
    this.log = JSON.parse(storage.getItem(`${key}:log`) ?? '[]');
    this.endpoint = null;
    this.failures = 0;
    this.conflicts = 0;
    this.conflictFloor = -1;
    this.gaveUp = false;
    this.flushing = null;
    this.again = false;
    this.retryCancel = null;
    this.firstFailureAt = null;
    this.lastError = '';
  }

  persist() {
    this.storage.setItem(this.key, JSON.stringify({ nextSeq: this.nextSeq, ackedThrough: this.ackedThrough, records: this.records }));
  }

  persistLog() {
    this.storage.setItem(`${this.key}:log`, JSON.stringify(this.log));
  }

  get pending() { return this.records.length; }

  /** Every record of the session, acknowledged or not (for a download). */
  all() { return this.log; }

  /** Queues one record of `kind` and starts a flush. Returns its seq. */
  push(kind, data) {
    const rec = { seq: this.nextSeq++, kind, data, client_ts: Date.now() };
    this.records.push(rec);
    this.log.push(rec);
    this.persistLog();
    this.persist();
    this.flushSoon();
    return rec.seq;
  }

  /**
   * Makes every seq from now on at least `floor` (the endpoint's `next_seq`: what it already
   * holds from another browser or from before storage was cleared). Unacknowledged records
   * numbered below it are renumbered from `floor` up, in order. Returns how many were.
   */
  rebase(floor) {
    if (!Number.isInteger(floor) || floor < 0) return 0;
    const low = this.records.filter((r) => r.seq < floor);
    if (low.length === 0) {
      this.nextSeq = Math.max(this.nextSeq, floor);
      this.persist();
      return 0;
    }
    this.renumberFrom(floor);
    return low.length;
  }

  /** Renumbers every unacknowledged record from `start` up (the log follows). */
  renumberFrom(start) {
    const moved = new Map();
    this.records.forEach((r, i) => { moved.set(r.seq, start + i); });
    this.records = this.records.map((r) => ({ ...r, seq: moved.get(r.seq) }));
    // The log holds the same records (by seq) with the old numbers: it follows, so a download
    // has each record once, under the number the endpoint has it.
    const pendingOld = new Set(moved.keys());
    const kept = this.log.filter((r) => !pendingOld.has(r.seq));
    this.log = [...kept, ...this.records];
    this.nextSeq = Math.max(start + this.records.length, this.nextSeq);
    this.persist();
    this.persistLog();
  }

  /** Attaches the endpoint (after the session exists) and drops what it already has. */
  attach(endpoint, ackedThrough = -1) {
    this.endpoint = endpoint;
    this.acknowledge(ackedThrough);
    this.flushSoon();
  }

  acknowledge(ackedThrough) {
    if (typeof ackedThrough !== 'number' || ackedThrough <= this.ackedThrough) return;
    this.ackedThrough = ackedThrough;
    this.records = this.records.filter((r) => r.seq > ackedThrough);
    this.persist();
  }

  status(state) {
    this.onStatus({ state, pending: this.records.length, error: this.lastError });
  }

  flushSoon() {
    if (!this.endpoint || this.retryCancel || this.gaveUp) return;
    this.flush();
  }

  /**
   * Sends what is queued, batch by batch; resolves true when nothing is left. A call while a
   * flush runs resolves after that flush and the one it then starts for records pushed
   * meanwhile.
   */
  flush() {
    if (!this.endpoint || this.gaveUp) return Promise.resolve(false);
    if (this.flushing) {
      this.again = true;
      return this.flushing.then(() => this.flushing ?? this.records.length === 0);
    }
    this.again = false;
    const run = this.sendAll().finally(() => {
      this.flushing = null;
      // A push while sendAll was finishing (even synchronously, before `flushing` was cleared)
      // set `again` after sendAll last looked: start the flush it asked for, unless a retry is
      // already scheduled.
      if (this.again && !this.retryCancel && !this.gaveUp && this.records.length > 0) this.flush();
      this.again = false;
    });
    this.flushing = run;
    return run;
  }

  async sendAll() {
    try {
      do {
        this.again = false;
        while (this.records.length > 0) {
          this.status('saving');
          const batch = this.records.slice(0, MAX_BATCH);
          let acked;
          try {
            acked = await this.endpoint.send(batch);
          } catch (e) {
            if (e?.status !== 409) throw e;
            await this.conflict(batch, e);
            continue;
          }
          this.conflicts = 0;
          this.acknowledge(acked);
          if (acked < batch[batch.length - 1].seq) throw new Error(`endpoint acknowledged through ${acked}, sent through ${batch[batch.length - 1].seq}`);
        }
      } while (this.again);
      this.failures = 0;
      this.firstFailureAt = null;
      this.lastError = '';
      this.status('saved');
      return true;
    } catch (e) {
      this.failures += 1;
      this.firstFailureAt ??= this.timers.now();
      this.lastError = e.message;
      if (this.gaveUp) { this.status('error'); return false; }
      // 0.5 s, 1 s, 2 s ... capped at 30 s, with jitter so many participants do not retry in step;
      // never sooner than the endpoint asked (a 429 or 503 with Retry-After).
      const backoff = Math.min(30000, 500 * 2 ** (this.failures - 1)) * (0.75 + this.random() * 0.5);
      const delay = Math.max(backoff, retryAfterMs(e));
      this.status(this.failures >= 3 ? 'offline' : 'retrying');
      this.retryCancel?.();
      this.retryCancel = this.timers.after(delay, () => { this.retryCancel = null; this.flush(); });
      return false;
    }
  }

  /**
   * The endpoint refused `batch` with 409. Records an `event` naming the seqs, then renumbers
   * the unacknowledged records above the highest seq the endpoint may hold: its `next_seq` (in
   * the answer, or asked with `endpoint.nextSeq()`), raised past the previous attempt each time
   * so a stubborn conflict never resends an identical batch. After MAX_CONFLICTS in a row the
   * queue stops sending (the records stay for the download fallback).
   */
  async conflict(batch, error) {
    this.conflicts += 1;
    let serverNext = Number.isInteger(error.body?.next_seq) ? error.body.next_seq : -1;
    if (serverNext < 0 && this.endpoint.nextSeq) {
      try { serverNext = await this.endpoint.nextSeq(); } catch { /* the floor below still moves */ }
    }
    const from = batch[0].seq;
    const start = Math.max(serverNext, this.conflictFloor, this.ackedThrough + 1, from + 1);
    this.renumberFrom(start);
    const rec = {
      seq: this.nextSeq++, kind: 'event', client_ts: Date.now(),
      data: {
        name: 'seq_conflict', error: error.message, refused_first_seq: from,
        refused_last_seq: batch[batch.length - 1].seq, renumbered_from: start,
        server_next_seq: serverNext, attempt: this.conflicts,
      },
    };
    this.records.push(rec);
    this.log.push(rec);
    this.conflictFloor = this.nextSeq;
    this.persist();
    this.persistLog();
    if (this.conflicts >= MAX_CONFLICTS) {
      this.gaveUp = true;
      throw new Error(`the endpoint refused ${MAX_CONFLICTS} batches in a row as conflicting (${error.message}); stopped sending`);
    }
  }

  /** Retries now (the participant pressed "try again"). */
  retryNow() {
    this.retryCancel?.();
    this.retryCancel = null;
    if (this.gaveUp) { this.gaveUp = false; this.conflicts = 0; }
    return this.flush();
  }

  /** Study milliseconds since sending first failed without success since (null when fine). */
  failingFor() {
    return this.firstFailureAt === null ? null : this.timers.now() - this.firstFailureAt;
  }

  /** Hands what is queued to `sendBeacon` (page being hidden); the records stay queued. */
  beacon() {
    if (this.endpoint?.beacon && this.records.length > 0 && !this.gaveUp) this.endpoint.beacon(this.records);
  }
}
