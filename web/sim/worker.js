// One simulation worker: receives the compiled wasm module and a SweepSpec, then runs ranges
// of cells on request and answers with their summaries.
//
//   in:  {type: 'init', module: WebAssembly.Module, spec}   out: {type: 'ready', numCells}
//   in:  {type: 'run', start, end, humans}                   out: {type: 'rows', start, rows, humans}
//        (`humans`: also one row per simulated human, in cell order; else null)
//   out on any failure: {type: 'error', message}
import init, { Simulation } from '../pkg/trustaware.js';

let simulation = null;

self.onmessage = async (event) => {
  const msg = event.data;
  try {
    if (msg.type === 'init') {
      await init({ module_or_path: msg.module });
      simulation = new Simulation(msg.spec);
      self.postMessage({ type: 'ready', numCells: simulation.numCells });
    } else if (msg.type === 'run') {
      if (msg.humans) {
        const { cells, humans } = simulation.runCellsWithHumans(msg.start, msg.end);
        self.postMessage({ type: 'rows', start: msg.start, rows: cells, humans });
      } else {
        self.postMessage({ type: 'rows', start: msg.start, rows: simulation.runCells(msg.start, msg.end), humans: null });
      }
    }
  } catch (e) {
    self.postMessage({ type: 'error', message: e instanceof Error ? e.message : String(e) });
  }
};
