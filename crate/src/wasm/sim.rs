//! The simulation study's side of the wasm boundary: one simulated mission and the sweeps the
//! simulation explorer (`web/sim/`) runs in Web Workers.

use super::{from_js, into_error, plain_error, seed, to_js};
use crate::sim::sweep::SweepSpec;
use crate::sim::{MissionSpec, simulate_mission};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use wasm_bindgen::prelude::*;

/// One simulated mission from a `MissionSpec` and a seed: the same trace as the native
/// `trustaware::sim::simulate_mission` for the same seed.
#[wasm_bindgen(js_name = simulateMission)]
pub fn simulate_mission_js(spec: JsValue, seed_value: f64) -> Result<JsValue, JsValue> {
    let spec: MissionSpec = from_js("mission spec", spec)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed(seed_value)?);
    let trace = simulate_mission(&spec, &mut rng).map_err(into_error)?;
    to_js(&trace)
}

/// A simulation sweep a Web Worker runs cell by cell.
#[wasm_bindgen]
pub struct Simulation {
    spec: SweepSpec,
    cells: Vec<crate::sim::sweep::Cell>,
}

#[wasm_bindgen]
impl Simulation {
    /// A sweep from a `SweepSpec` object; throws naming the bad field.
    #[wasm_bindgen(constructor)]
    pub fn new(spec: JsValue) -> Result<Simulation, JsValue> {
        let spec: SweepSpec = from_js("sweep spec", spec)?;
        spec.validate().map_err(into_error)?;
        let cells = spec.cells();
        Ok(Simulation { spec, cells })
    }

    /// Cells in the sweep.
    #[wasm_bindgen(getter, js_name = numCells)]
    pub fn num_cells(&self) -> usize {
        self.cells.len()
    }

    /// Missions in the sweep.
    #[wasm_bindgen(getter, js_name = totalMissions)]
    pub fn total_missions(&self) -> usize {
        self.spec.total_missions()
    }

    /// The cell at `index` (`Cell`).
    pub fn cell(&self, index: usize) -> Result<JsValue, JsValue> {
        let cell = self.cells.get(index).ok_or_else(|| {
            plain_error(&format!(
                "cell index {index} out of range (0..{})",
                self.cells.len()
            ))
        })?;
        to_js(cell)
    }

    /// Runs the cells `start..end` and returns their summaries (`CellSummary[]`), so a worker
    /// can report progress between chunks.
    #[wasm_bindgen(js_name = runCells)]
    pub fn run_cells(&self, start: usize, end: usize) -> Result<JsValue, JsValue> {
        if start > end || end > self.cells.len() {
            return Err(plain_error(&format!(
                "cell range {start}..{end} is not within 0..{}",
                self.cells.len()
            )));
        }
        let rows = self.cells[start..end]
            .iter()
            .map(|c| self.spec.run_cell(c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(into_error)?;
        to_js(&rows)
    }
}
