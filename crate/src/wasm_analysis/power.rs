//! The power analysis' side of the analysis module: the simulation page's "Plan a study" view
//! (`web/sim/`) runs `trustaware power` ([`crate::sim::power`]; docs/planning.md) by ranges of
//! replications in its Web Workers and merges their counts here, so the page's CSV and SVG are
//! the CLI's bytes for the same settings and seed. JavaScript only splits the work and renders.
//!
//! ```js
//! const plan = new PowerPlan(studyJson, { participants: '6:6:60', replications: 1000,
//!   alpha: 0.05, targets: [0.8, 0.9], seed: 0, health_weight: 'uniform',
//!   preference_noise: 0.05, null: null });
//! plan.add(0, 10, plan.runReplications(0, 10));  // in a worker, then on the page
//! if (plan.done === plan.replications) download(plan.csv());
//! ```

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::error::FieldError;
use crate::js::{field_error, from_js, into_error, plain_error, seed, to_js};
use crate::sim::pilot::{PilotStudy, WeightDistribution};
use crate::sim::power::{self, Counts, PowerEstimate, PowerSpec, Tally, parse_grid, write};
use crate::strategy::Strategy;

/// `trustaware power`'s flags, as a JS object (the 45 fitted participants only: the page reads
/// no population file).
#[derive(Deserialize, Serialize)]
struct PlanOptions {
    /// `--participants`: `A:S:B`, `N` or `N1,N2,...`.
    participants: String,
    replications: usize,
    alpha: f64,
    targets: Vec<f64>,
    /// An integer below 2^53.
    seed: f64,
    /// `--health-weight`: `uniform`, `beta:A,B` or a number.
    health_weight: String,
    preference_noise: f64,
    null: Option<Strategy>,
}

/// `trustaware power`'s defaults ([`power::defaults`]) as the page's form takes them: `{participants,
/// replications, alpha, targets, seed, health_weight, preference_noise}` (`targets` as the
/// flag's text).
#[wasm_bindgen(js_name = powerDefaults)]
pub fn power_defaults() -> Result<JsValue, JsValue> {
    use power::defaults as d;
    to_js(&serde_json::json!({
        "participants": d::PARTICIPANTS, "replications": d::REPLICATIONS, "alpha": d::ALPHA,
        "targets": d::TARGETS, "seed": d::SEED, "health_weight": d::HEALTH_WEIGHT,
        "preference_noise": d::PREFERENCE_NOISE,
    }))
}

/// A power analysis of one study the page runs in shares ([`Tally`]).
#[wasm_bindgen]
pub struct PowerPlan {
    study: PilotStudy,
    spec: PowerSpec,
    tally: Tally,
}

#[wasm_bindgen]
impl PowerPlan {
    /// The analysis of the study config `study` (web/studies/*.json's text) with `options`
    /// (`{participants, replications, alpha, targets, seed, health_weight, preference_noise,
    /// null}`, the CLI's flags); throws naming the bad field (`study.…` for the config).
    #[wasm_bindgen(constructor)]
    pub fn new(study: &str, options: JsValue) -> Result<PowerPlan, JsValue> {
        let study = PilotStudy::parse(study).map_err(|e| field_error(e, "study"))?;
        let o: PlanOptions = from_js("power options", options)?;
        let spec = PowerSpec {
            participants: parse_grid(&o.participants)
                .map_err(|reason| field_error(FieldError::new("participants", reason), ""))?,
            replications: o.replications,
            alpha: o.alpha,
            targets: o.targets,
            seed: seed(o.seed)?,
            health_weight: WeightDistribution::parse(&o.health_weight)
                .map_err(|reason| field_error(FieldError::new("health_weight", reason), ""))?,
            preference_noise: o.preference_noise,
            population: None,
            null: o.null,
        };
        spec.validate().map_err(|e| field_error(e, ""))?;
        let tally = Tally::new(&spec);
        Ok(PowerPlan { study, spec, tally })
    }

    /// Replications per design.
    #[wasm_bindgen(getter)]
    pub fn replications(&self) -> usize {
        self.spec.replications
    }

    /// Replications counted so far ([`PowerPlan::add`]).
    #[wasm_bindgen(getter)]
    pub fn done(&self) -> usize {
        self.tally.done()
    }

    /// The designs' participant counts.
    #[wasm_bindgen(getter, unchecked_return_type = "number[]")]
    pub fn participants(&self) -> Result<JsValue, JsValue> {
        to_js(&self.spec.participants)
    }

    /// Runs the replications `start..end` and returns their rejection counts, flat (design,
    /// measure, test), for [`PowerPlan::add`] on the page's own plan.
    #[wasm_bindgen(js_name = runReplications)]
    pub fn run_replications(&self, start: usize, end: usize) -> Result<Vec<u32>, JsValue> {
        if start > end || end > self.spec.replications {
            return Err(plain_error(&format!(
                "replications {start}..{end} are not within 0..{}",
                self.spec.replications
            )));
        }
        let counts =
            power::replications(&self.study, &self.spec, start..end).map_err(into_error)?;
        Ok(counts
            .iter()
            .flatten()
            .flatten()
            .map(|&c| c as u32)
            .collect())
    }

    /// Counts the replications `start..end` ([`PowerPlan::run_replications`]'s `counts`); throws
    /// for a range counted already or outside the plan.
    pub fn add(&mut self, start: usize, end: usize, counts: &[u32]) -> Result<(), JsValue> {
        if !counts.len().is_multiple_of(16) {
            return Err(plain_error("counts must hold 16 numbers per design"));
        }
        let designs: Counts = counts
            .chunks(16)
            .map(|d| std::array::from_fn(|m| std::array::from_fn(|t| d[4 * m + t] as usize)))
            .collect();
        self.tally
            .add(start..end, &designs)
            .map_err(|e| plain_error(&e))
    }

    fn finished(&self) -> Result<PowerEstimate, JsValue> {
        self.tally.estimate(&self.spec).ok_or_else(|| {
            plain_error(&format!(
                "{} of {} replications counted",
                self.tally.done(),
                self.spec.replications
            ))
        })
    }

    /// The estimate (`trustaware power --format json`'s `estimate`: per measure and test the
    /// power per design and the smallest N reaching each target); throws until every
    /// replication is counted.
    pub fn estimate(&self) -> Result<JsValue, JsValue> {
        to_js(&self.finished()?)
    }

    /// The CSV, `trustaware power --format csv`'s bytes.
    pub fn csv(&self) -> Result<String, JsValue> {
        Ok(write::csv(&self.finished()?))
    }

    /// The SVG power curves, `trustaware power --format svg`'s bytes.
    pub fn svg(&self) -> Result<String, JsValue> {
        Ok(write::svg(
            &self.study.study_id,
            &self.spec,
            &self.finished()?,
        ))
    }
}
