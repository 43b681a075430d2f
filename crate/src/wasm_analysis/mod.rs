//! The browser's analysis module (the `analysis` feature, built into `web/pkg-analysis` by
//! `scripts/build`; docs/analysis.md, "In the browser"): `trustaware analyze`'s report of an
//! export and its HTML page, by the same library calls as the CLI ([`crate::report::analyze`],
//! [`crate::report::html::html`]), so the page shows the CLI's numbers; and the simulation
//! page's work (`web/sim/`): the sweeps of `trustaware simulate` ([`sim`]), the power
//! analysis of `trustaware power` ([`power`]) and the design check of `trustaware check`
//! ([`check`]). A module of its own: the report's parser and
//! statistics do not fit the study module's size budget, and the study page needs none of it.
//!
//! ```js
//! import init, { ExportFile } from './pkg-analysis/analysis.js';
//! await init();
//! const exported = new ExportFile(file.size);
//! for await (const chunk of file.stream()) exported.push(chunk);
//! const html = exported.analyze({ include_simulated: false });
//! ```
//!
//! An [`ExportFile`] holds the export in this module's memory, read chunk by chunk, so the page
//! never holds it as a JS string beside it (a 28 MB export cost the renderer that much and its
//! decoding again; docs/benchmarks.md "analysis of a study's export"). [`analyze_export`] takes
//! a string already in JS.

use serde::Deserialize;
use wasm_bindgen::prelude::*;

use crate::js::plain_error as error;
use crate::report::{self, Options};
use crate::scoring::{DEFAULT_MIN_ANSWERED, MissingRule};

pub mod check;
pub mod power;
pub mod sim;
pub use check::CheckPlan;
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

/// The most an [`ExportFile`] takes: wasm32's memory is 4 GiB, and the report needs room
/// beside the file. Larger exports are for `trustaware analyze`.
const MAX_EXPORT_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// A collector export read into the module's memory (see the module's doc), analyzed as often
/// as the page's options change.
#[wasm_bindgen]
pub struct ExportFile {
    bytes: Vec<u8>,
}

#[wasm_bindgen]
impl ExportFile {
    /// An empty export with room for `size` bytes (the file's size; 0 when not known). Throws
    /// when that is more than the browser can analyze.
    #[wasm_bindgen(constructor)]
    pub fn new(size: f64) -> Result<ExportFile, JsValue> {
        let size = if size.is_finite() && size > 0.0 {
            size
        } else {
            0.0
        };
        too_large(size)?;
        Ok(ExportFile {
            bytes: Vec::with_capacity(size as usize),
        })
    }

    /// Appends the next `chunk` of the export. Throws when the export grows past what the
    /// browser can analyze (nothing is appended then).
    pub fn push(&mut self, chunk: &[u8]) -> Result<(), JsValue> {
        too_large((self.bytes.len() + chunk.len()) as f64)?;
        self.bytes.extend_from_slice(chunk);
        Ok(())
    }

    /// The bytes read so far.
    #[wasm_bindgen(getter)]
    pub fn size(&self) -> f64 {
        self.bytes.len() as f64
    }

    /// The HTML report of the export, as [`analyze_export`] makes it. Throws when the export is
    /// not UTF-8 text (naming the first bad byte's offset) or as [`analyze_export`] does.
    pub fn analyze(&self, options: JsValue) -> Result<String, JsValue> {
        let text = std::str::from_utf8(&self.bytes).map_err(|e| {
            error(&format!(
                "the export is not UTF-8 text: byte {} is not",
                e.valid_up_to()
            ))
        })?;
        analyze_export(text, options)
    }
}

/// The error for an export of `bytes` bytes past [`MAX_EXPORT_BYTES`].
fn too_large(bytes: f64) -> Result<(), JsValue> {
    if bytes > MAX_EXPORT_BYTES {
        return Err(error(&format!(
            "the export is {bytes} bytes, more than the browser can analyze ({MAX_EXPORT_BYTES}): use `trustaware analyze` on it"
        )));
    }
    Ok(())
}
