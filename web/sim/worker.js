// One simulation worker: receives the compiled wasm module (the analysis module) and a job, then
// runs ranges of it on request and answers with their results.
//
//   in:  {type: 'init', module: WebAssembly.Module, job}    out: {type: 'ready'}
//        job: {kind: 'sweep', spec, humans} (a SweepSpec's cells; `humans`: also one row per
//             simulated human, in cell order), {kind: 'power', study, options} (a PowerPlan's
//             replications) or {kind: 'check', study, options} (a CheckPlan's replications)
//   in:  {type: 'run', start, end}
//   out: {type: 'result', start, end, rows, humans}  (sweep: CellSummary[], HumanRow[] or null)
//        {type: 'result', start, end, counts}        (power, check: the replications' counts)
//   out on any failure: {type: 'error', message}
import init, { CheckPlan, PowerPlan, Simulation } from '../pkg-analysis/analysis.js';

/** Per job kind: from the init message, a function running units start..end. */
const JOBS = {
  sweep: ({ spec, humans }) => {
    const simulation = new Simulation(spec);
    return (start, end) => {
      if (!humans) return { rows: simulation.runCells(start, end), humans: null };
      const { cells, humans: rows } = simulation.runCellsWithHumans(start, end);
      return { rows: cells, humans: rows };
    };
  },
  power: ({ study, options }) => {
    const plan = new PowerPlan(study, options);
    return (start, end) => ({ counts: plan.runReplications(start, end) });
  },
  check: ({ study, options }) => {
    const plan = new CheckPlan(study, options);
    return (start, end) => ({ counts: plan.runReplications(start, end) });
  },
};

let run = null;

self.onmessage = async (event) => {
  const msg = event.data;
  try {
    if (msg.type === 'init') {
      await init({ module_or_path: msg.module });
      run = JOBS[msg.job.kind](msg.job);
      self.postMessage({ type: 'ready' });
    } else if (msg.type === 'run') {
      self.postMessage({ type: 'result', start: msg.start, end: msg.end, ...run(msg.start, msg.end) });
    }
  } catch (e) {
    self.postMessage({ type: 'error', message: e instanceof Error ? e.message : String(e) });
  }
};
