//! The simulation study's side of the analysis module: the sweeps the simulation explorer
//! (`web/sim/`) runs in Web Workers, and what the page would otherwise restate from the core:
//! the axis syntax, the summary columns, the strategies (docs/reproduction.md). Here, not in
//! the study module, whose size budget the study page alone should carry.

use crate::js::{from_js, into_error, plain_error, to_js};
use crate::sim::sweep::{CellSummary, HumanRow, SweepSpec, parse_axis, summarize};
use crate::strategy::Strategy;
use serde::Serialize;
use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_SIM_TYPES: &str = r#"
export interface StrategyInfo { name: StrategyName; label: string; }
"#;

/// An axis of a sweep (`x`, `a,b,c` or `start:step:end`) as `trustaware simulate` parses it,
/// so the page's cells, and with them their seeds, are the CLI's. Throws the parser's message.
#[wasm_bindgen(js_name = parseAxis, unchecked_return_type = "number[]")]
pub fn parse_axis_js(text: &str) -> Result<JsValue, JsValue> {
    to_js(&parse_axis(text).map_err(|e| plain_error(&e))?)
}

/// The columns of a sweep's summary table, in order: the CSV header `trustaware simulate`
/// writes, and the keys of each `CellSummary` that `Simulation.runCells` returns.
#[wasm_bindgen(js_name = summaryColumns, unchecked_return_type = "string[]")]
pub fn summary_columns() -> Result<JsValue, JsValue> {
    // Through serde like every other value here: `Vec<String>`'s own ABI costs more code.
    to_js(&CellSummary::COLUMNS)
}

/// The columns of the per-human table (`HumanRow`), in order: the header of `trustaware
/// simulate --per-human` and the keys of each row `Simulation.runCellsWithHumans` returns.
#[wasm_bindgen(js_name = humanColumns, unchecked_return_type = "string[]")]
pub fn human_columns() -> Result<JsValue, JsValue> {
    to_js(&HumanRow::COLUMNS)
}

/// The `#` provenance lines of a sweep's CSV (`SweepSpec::csv_preamble`), the same lines
/// `trustaware simulate --format csv` starts with (`perHuman`: the per-human table's, as with
/// `--per-human`); throws naming a bad field.
#[wasm_bindgen(js_name = sweepCsvPreamble)]
pub fn sweep_csv_preamble(spec: JsValue, per_human: bool) -> Result<String, JsValue> {
    let spec: SweepSpec = from_js("sweep spec", spec)?;
    // JavaScript's number formatting: Rust's would add some 20 KB to the module.
    let number = |v: f64| {
        String::from(
            js_sys::Number::from(v)
                .to_string_with_radix(10)
                .unwrap_or_default(),
        )
    };
    Ok(spec.csv_preamble_with(&number, per_human))
}

/// A strategy as the page offers it.
#[derive(Serialize)]
struct StrategyInfo {
    name: &'static str,
    label: &'static str,
}

/// Every strategy in the paper's order: its name in specs and CSV, and the paper's label.
#[wasm_bindgen(unchecked_return_type = "StrategyInfo[]")]
pub fn strategies() -> Result<JsValue, JsValue> {
    let all = Strategy::ALL.map(|s| StrategyInfo {
        name: s.name(),
        label: s.label(),
    });
    to_js(&all)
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
        let rows = self
            .range(start, end)?
            .iter()
            .map(|c| self.spec.run_cell(c))
            .collect::<Result<Vec<_>, _>>()
            .map_err(into_error)?;
        to_js(&rows)
    }

    /// Runs the cells `start..end` and returns `{cells: CellSummary[], humans: HumanRow[]}`:
    /// the summaries and, in cell order, one row per simulated human.
    #[wasm_bindgen(js_name = runCellsWithHumans)]
    pub fn run_cells_with_humans(&self, start: usize, end: usize) -> Result<JsValue, JsValue> {
        #[derive(Serialize)]
        struct Both {
            cells: Vec<CellSummary>,
            humans: Vec<HumanRow>,
        }
        let mut both = Both {
            cells: Vec::new(),
            humans: Vec::new(),
        };
        for cell in self.range(start, end)? {
            let humans = self.spec.run_humans(cell).map_err(into_error)?;
            both.cells.push(summarize(cell, &humans));
            both.humans.extend(humans);
        }
        to_js(&both)
    }

    /// The cells `start..end`, or an error naming the range.
    fn range(&self, start: usize, end: usize) -> Result<&[crate::sim::sweep::Cell], JsValue> {
        if start > end || end > self.cells.len() {
            return Err(plain_error(&format!(
                "cell range {start}..{end} is not within 0..{}",
                self.cells.len()
            )));
        }
        Ok(&self.cells[start..end])
    }
}
