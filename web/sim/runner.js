// Runs the simulation page's work across Web Workers (one per core): a SweepSpec's cells
// (runSweep), a power analysis' replications (runPower) or a design check's (runCheck). The wasm module (the analysis module,
// web/pkg-analysis) is compiled once here and handed to each worker; the units are dealt out in
// chunks from one queue, so a fast worker takes more; progress and a time-left estimate are
// reported after every chunk; cancel terminates every worker at once. Every cell is seeded by
// its own coordinates and every replication by its index (in Rust), so the numbers do not
// depend on the worker count, and sweep rows come back in cell order whatever it is.
import { CheckPlan, PowerPlan, Simulation } from '../pkg-analysis/analysis.js';

const WASM_URL = new URL('../pkg-analysis/analysis_bg.wasm', import.meta.url);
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
 * Deals the units 0..total of a job out to `workers` workers in chunks (about 16 a worker:
 * progress moves smoothly and the queue balances the load, while each message still carries
 * enough work to make its cost negligible). `job` is the worker's init message (worker.js);
 * `take(answer)` gets each chunk's answer ({start, end, ...}). Returns {done: Promise<void>,
 * cancel(), size, workers}; `onProgress({done, total, elapsedMs, remainingMs, workers})`.
 */
function runPool(total, job, take, { workers, onProgress, now, makeWorker }) {
  const count = Math.max(1, Math.min(workers, total));
  const chunk = Math.max(1, Math.ceil(total / (count * 16)));
  const pool = [];
  let next = 0;
  let unitsDone = 0;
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
    const remainingMs = unitsDone > 0 ? (elapsedMs * (total - unitsDone)) / unitsDone : NaN;
    onProgress({ done: unitsDone, total, elapsedMs, remainingMs, workers: pool.length });
  };
  const feed = (w) => {
    if (next >= total) return;
    const start = next;
    next = Math.min(total, next + chunk);
    w.postMessage({ type: 'run', start, end: next });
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
        } else if (data.type === 'result') {
          try {
            take(data);
          } catch (e) {
            fail(e);
            return;
          }
          unitsDone += data.end - data.start;
          report();
          if (unitsDone === total) {
            finished = true;
            stopAll();
            resolveRun();
          } else {
            feed(w);
          }
        }
      };
      w.postMessage({ type: 'init', module, job });
    }
    report();
  }, fail);

  return {
    done,
    cancel: () => fail(new Cancelled()),
    /** Workers this run uses. */
    size: count,
    /** Live workers (0 once finished or cancelled). */
    get workers() { return pool.length; },
  };
}

const poolDefaults = (o) => ({
  workers: navigator.hardwareConcurrency || 2,
  onProgress: () => {},
  now: () => performance.now(),
  makeWorker: defaultWorker,
  ...o,
});

/**
 * Starts a sweep (the wasm module must be initialized on this thread: the spec is checked and
 * its cells counted by the core's `Simulation` here, so a bad spec throws, naming the field,
 * before any worker starts). Returns {done: Promise<CellSummary[]>, cancel(), size, workers}.
 * `onProgress({missionsDone, totalMissions, cellsDone, numCells, elapsedMs, remainingMs, workers})`
 * `now()` is injected for the estimate (performance.now in the page). With `humans`, the
 * handle's `humans` holds, once done, one row per simulated human (`HumanRow[]`, cell order).
 */
export function runSweep(spec, { humans = false, ...options } = {}) {
  const sweep = new Simulation(spec);
  const { numCells, totalMissions } = sweep;
  sweep.free();
  const rows = new Array(numCells);
  const humanRows = humans ? new Array(numCells) : null;
  const o = poolDefaults(options);
  const take = (data) => {
    data.rows.forEach((r, k) => { rows[data.start + k] = r; });
    if (humanRows) data.rows.forEach((r, k) => { humanRows[data.start + k] = data.humans.slice(k * spec.sims, (k + 1) * spec.sims); });
  };
  const onProgress = (p) => o.onProgress({
    missionsDone: p.done * spec.sims, totalMissions, cellsDone: p.done, numCells,
    elapsedMs: p.elapsedMs, remainingMs: p.remainingMs, workers: p.workers,
  });
  const run = runPool(numCells, { kind: 'sweep', spec, humans }, take, { ...o, onProgress });
  let complete = false;
  return {
    done: run.done.then(() => { complete = true; return rows; }),
    cancel: run.cancel,
    size: run.size,
    get workers() { return run.workers; },
    /** With `humans`, once done: every simulated human's row, in cell order; else null. */
    get humans() { return humanRows && complete ? humanRows.flat() : null; },
  };
}

/**
 * Starts a power analysis of the study config `study` (its JSON text) with `options` (the
 * `PowerPlan`'s: the CLI's flags), checked here first, so a bad setting throws naming the
 * field before any worker starts. Each worker runs ranges of replications; their counts are
 * merged into this thread's plan. Returns {done: Promise<PowerPlan>, cancel(), size, workers};
 * `onProgress({done, total, elapsedMs, remainingMs, workers})` in replications.
 */
export function runPower(study, options, poolOptions = {}) {
  const plan = new PowerPlan(study, options);
  const take = (data) => plan.add(data.start, data.end, data.counts);
  const run = runPool(plan.replications, { kind: 'power', study, options }, take, poolDefaults(poolOptions));
  run.done.catch(() => plan.free());
  return { ...run, done: run.done.then(() => plan), get workers() { return run.workers; } };
}

/**
 * Starts a design check of the study config `study` (its JSON text) with `options` (the
 * `CheckPlan`'s: `trustaware check`'s flags), checked here first, so a bad setting throws naming
 * the field before any worker starts. Each worker runs ranges of replications; their counts are
 * merged into this thread's plan, whose `report()` then runs the one large pilot and words the
 * check. Returns {done: Promise<CheckPlan>, cancel(), size, workers}.
 */
export function runCheck(study, options, poolOptions = {}) {
  const plan = new CheckPlan(study, options);
  const take = (data) => plan.add(data.start, data.end, data.counts);
  const run = runPool(plan.replications, { kind: 'check', study, options }, take, poolDefaults(poolOptions));
  run.done.catch(() => plan.free());
  return { ...run, done: run.done.then(() => plan), get workers() { return run.workers; } };
}
