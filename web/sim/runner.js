// Runs a SweepSpec across Web Workers (one per core): the wasm module is compiled once here and
// handed to each worker; cells are dealt out in chunks from one queue, so a fast worker takes
// more; progress and a time-left estimate are reported after every chunk; cancel terminates
// every worker at once. Rows come back in cell order whatever the worker count, and every cell
// is seeded by its own coordinates, so the numbers do not depend on it either.
import { Simulation } from '../pkg/trustaware.js';

const WASM_URL = new URL('../pkg/trustaware_bg.wasm', import.meta.url);
let compiled = null;

/** The compiled wasm module (compiled once per page). */
export function wasmModule() {
  if (!compiled) {
    compiled = (async () => {
      const response = await fetch(WASM_URL);
      if (!response.ok) throw new Error(`could not load ${WASM_URL.pathname}: HTTP ${response.status}`);
      if (WebAssembly.compileStreaming && response.headers.get('content-type')?.startsWith('application/wasm')) {
        return WebAssembly.compileStreaming(response);
      }
      return WebAssembly.compile(await response.arrayBuffer());
    })();
    compiled.catch(() => { compiled = null; });
  }
  return compiled;
}

export class Cancelled extends Error {
  constructor() {
    super('cancelled');
    this.name = 'Cancelled';
  }
}

const defaultWorker = () => new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });

/**
 * Starts a sweep (the wasm module must be initialized on this thread: the spec is checked and
 * its cells counted by the core's `Simulation` here, so a bad spec throws, naming the field,
 * before any worker starts). Returns {done: Promise<CellSummary[]>, cancel(), size, workers}.
 * `onProgress({missionsDone, totalMissions, cellsDone, numCells, elapsedMs, remainingMs, workers})`
 * `now()` is injected for the estimate (performance.now in the page). With `humans`, the
 * handle's `humans` holds, once done, one row per simulated human (`HumanRow[]`, cell order).
 */
export function runSweep(spec, {
  humans = false,
  workers = navigator.hardwareConcurrency || 2,
  onProgress = () => {},
  now = () => performance.now(),
  makeWorker = defaultWorker,
} = {}) {
  const sweep = new Simulation(spec);
  const { numCells, totalMissions } = sweep;
  sweep.free();
  const count = Math.max(1, Math.min(workers, numCells));
  // About 16 chunks per worker: progress moves smoothly and the queue balances the load, while
  // each message still carries enough work (tens of missions) to make its cost negligible.
  const chunk = Math.max(1, Math.ceil(numCells / (count * 16)));
  const rows = new Array(numCells);
  const humanRows = humans ? new Array(numCells) : null;
  const pool = [];
  let next = 0;
  let cellsDone = 0;
  let finished = false;
  const started = now();
  let rejectRun;
  let resolveRun;
  const done = new Promise((resolve, reject) => { resolveRun = resolve; rejectRun = reject; });

  const stopAll = () => {
    for (const w of pool) w.terminate();
    pool.length = 0;
  };
  const fail = (error) => {
    if (finished) return;
    finished = true;
    stopAll();
    rejectRun(error);
  };
  const report = () => {
    const elapsedMs = now() - started;
    const missionsDone = cellsDone * spec.sims;
    const remainingMs = missionsDone > 0 ? (elapsedMs * (totalMissions - missionsDone)) / missionsDone : NaN;
    onProgress({ missionsDone, totalMissions, cellsDone, numCells, elapsedMs, remainingMs, workers: pool.length });
  };
  const feed = (w) => {
    if (next >= numCells) return;
    const start = next;
    next = Math.min(numCells, next + chunk);
    w.postMessage({ type: 'run', start, end: next, humans });
  };

  wasmModule().then((module) => {
    if (finished) return;
    for (let i = 0; i < count; i++) {
      const w = makeWorker();
      pool.push(w);
      w.onerror = (e) => fail(new Error(`simulation worker failed: ${e.message ?? 'unknown error'}`));
      w.onmessage = ({ data }) => {
        if (finished) return;
        if (data.type === 'error') {
          fail(new Error(data.message));
        } else if (data.type === 'ready') {
          feed(w);
        } else if (data.type === 'rows') {
          data.rows.forEach((r, k) => { rows[data.start + k] = r; });
          if (humanRows) data.rows.forEach((r, k) => { humanRows[data.start + k] = data.humans.slice(k * spec.sims, (k + 1) * spec.sims); });
          cellsDone += data.rows.length;
          report();
          if (cellsDone === numCells) {
            finished = true;
            stopAll();
            resolveRun(rows);
          } else {
            feed(w);
          }
        }
      };
      w.postMessage({ type: 'init', module, spec });
    }
    report();
  }, fail);

  return {
    done,
    cancel: () => fail(new Cancelled()),
    /** Workers this sweep uses. */
    size: count,
    /** Live workers (0 once finished or cancelled). */
    get workers() { return pool.length; },
    /** With `humans`, once done: every simulated human's row, in cell order; else null. */
    get humans() { return humanRows && cellsDone === numCells ? humanRows.flat() : null; },
  };
}
