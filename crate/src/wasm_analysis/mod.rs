//! The browser's analysis module (the `analysis` feature, built into `web/pkg-analysis` by
//! `scripts/build`; docs/analysis.md, "In the browser"): `trustaware analyze`'s report of an
//! export and its HTML page, by the same library calls as the CLI ([`crate::report::analyze`],
//! [`crate::report::html::html`]), so the page shows the CLI's numbers; and the simulation
//! page's work (`web/sim/`): the sweeps of `trustaware simulate` ([`sim`]) and the power
//! analysis of `trustaware power` ([`power`]). A module of its own: the report's parser and
//! statistics do not fit the study module's size budget, and the study page needs none of it.
//!
//! ```js
//! import init, { analyzeExport } from './pkg-analysis/analysis.js';
//! await init();
//! const html = analyzeExport(await file.text(), { include_simulated: false });
//! ```

use serde::Deserialize;
use wasm_bindgen::prelude::*;

use crate::js::plain_error as error;
use crate::report::{self, Options};
use crate::scoring::{DEFAULT_MIN_ANSWERED, MissingRule};

pub mod power;
pub mod sim;
pub use power::PowerPlan;
pub use sim::Simulation;

// The configs and views are declared in `types.d.ts`, generated from the Rust types
// (`trustaware schema`; scripts/build writes it beside each module's own declarations).
#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &str = r#"
export type * from "./types.js";
import type { Strategy } from "./types.js";
/** The strategy names (`Strategy` in types.d.ts). */
export type StrategyName = Strategy;
"#;

/// The CLI's flags, as a JS object (every key optional).
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
struct AnalyzeOptions {
    include_simulated: bool,
    include_incomplete: bool,
    study: Option<String>,
    strict: bool,
    min_answered: f64,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            include_simulated: false,
            include_incomplete: false,
            study: None,
            strict: false,
            min_answered: DEFAULT_MIN_ANSWERED,
        }
    }
}

/// The HTML report (`trustaware analyze --format html`) of the collector's JSON export
/// `text`; `options` as the CLI's flags (`{include_simulated, include_incomplete, study,
/// strict, min_answered}`, `undefined` for the defaults). Throws an `Error` whose message is
/// the CLI's.
#[wasm_bindgen(js_name = analyzeExport)]
pub fn analyze_export(text: &str, options: JsValue) -> Result<String, JsValue> {
    let o: AnalyzeOptions = if options.is_undefined() || options.is_null() {
        AnalyzeOptions::default()
    } else {
        serde_wasm_bindgen::from_value(options)
            .map_err(|e| error(&format!("invalid options: {e}")))?
    };
    let missing = MissingRule::new(o.min_answered)
        .map_err(|e| error(&format!("invalid min_answered: {}", e.reason)))?;
    let options = Options {
        include_simulated: o.include_simulated,
        include_incomplete: o.include_incomplete,
        study: o.study,
        strict: o.strict,
        missing,
    };
    let r = report::analyze(text, &options).map_err(|e| error(&e.to_string()))?;
    Ok(report::html::html(&r))
}
