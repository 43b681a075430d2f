//! The power analysis' side of the analysis module: the simulation page's "Plan a study" view
//! (`web/sim/`) runs `trustaware power` ([`crate::sim::power`]; docs/planning.md) by ranges of
//! replications in its Web Workers and merges their counts here, so the page's CSV and SVG are
//! the CLI's bytes for the same settings and seed. JavaScript only splits the work and renders.
//!
//! ```js
//! const plan = new PowerPlan(studyJson, { participants: '6:6:60', replications: 1000,
//!   alpha: 0.05, targets: [0.8, 0.9], seed: 0, health_weight: 'uniform',
//!   preference_noise: 0.05, null: null, hypotheses: null });
//! plan.add(0, 10, plan.runReplications(0, 10));  // in a worker, then on the page
//! if (plan.done === plan.replications) download(plan.csv());
//! ```

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::error::FieldError;
use crate::js::{field_error, from_js, into_error, plain_error, seed, to_js};
use crate::sim::pilot::{PilotStudy, WeightDistribution};
use crate::sim::power::{
    self, Counts, Effects, PowerEstimate, PowerSpec, Tally, parse_grid, write,
};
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
    /// `--hypothesis`, each as written (`None`: the study config's, else the paper's).
    #[serde(default)]
    hypotheses: Option<Vec<String>>,
    /// `--effect-participants` (`None`: the CLI's default).
    #[serde(default)]
    effect_participants: Option<usize>,
    /// `--trust-memory` (`None`: the CLI's default).
    #[serde(default)]
    trust_memory: Option<f64>,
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
        "preference_noise": d::PREFERENCE_NOISE, "trust_memory": crate::sim::TRUST_MEMORY,
    }))
}

/// A power analysis of one study the page runs in shares ([`Tally`]).
#[wasm_bindgen]
pub struct PowerPlan {
    study: PilotStudy,
    spec: PowerSpec,
    tally: Tally,
    /// The pairs' effects ([`power::pilot_effects`]), made once, when first asked for.
    effects: std::cell::OnceCell<Effects>,
}

/// Numbers per design in the flat counts: 4 measures x 4 tests x 2 ways.
const PER_DESIGN: usize = 32;

#[wasm_bindgen]
impl PowerPlan {
    /// The analysis of the study config `study` (web/studies/*.json's text) with `options`
    /// (`{participants, replications, alpha, targets, seed, health_weight, preference_noise,
    /// null}`, the CLI's flags); throws naming the bad field (`study.…` for the config).
    #[wasm_bindgen(constructor)]
    pub fn new(study: &str, options: JsValue) -> Result<PowerPlan, JsValue> {
        let study = PilotStudy::parse(study).map_err(|e| field_error(e, "study"))?;
        let o: PlanOptions = from_js("power options", options)?;
        let hypotheses = match &o.hypotheses {
            Some(h) => {
                crate::hypothesis::parse_list("hypotheses", h).map_err(|e| field_error(e, ""))?
            }
            None => study
                .hypotheses
                .clone()
                .unwrap_or_else(crate::hypothesis::paper),
        };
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
            trust_memory: o.trust_memory.unwrap_or(crate::sim::TRUST_MEMORY),
            population: None,
            null: o.null,
            hypotheses,
            effect_participants: o
                .effect_participants
                .unwrap_or(power::defaults::EFFECT_PARTICIPANTS),
        };
        spec.validate().map_err(|e| field_error(e, ""))?;
        let tally = Tally::new(&spec);
        Ok(PowerPlan {
            study,
            spec,
            tally,
            effects: std::cell::OnceCell::new(),
        })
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
    /// measure, test, way: [`power::rejections`]), for [`PowerPlan::add`] on the page's own
    /// plan.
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
            .flatten()
            .map(|&c| c as u32)
            .collect())
    }

    /// Counts the replications `start..end` ([`PowerPlan::run_replications`]'s `counts`); throws
    /// for a range counted already or outside the plan.
    pub fn add(&mut self, start: usize, end: usize, counts: &[u32]) -> Result<(), JsValue> {
        if !counts.len().is_multiple_of(PER_DESIGN) {
            return Err(plain_error(&format!(
                "counts must hold {PER_DESIGN} numbers per design"
            )));
        }
        let designs: Counts = counts
            .chunks(PER_DESIGN)
            .map(|d| {
                std::array::from_fn(|m| {
                    std::array::from_fn(|t| std::array::from_fn(|w| d[8 * m + 2 * t + w] as usize))
                })
            })
            .collect();
        self.tally
            .add(start..end, &designs)
            .map_err(|e| plain_error(&e))
    }

    fn finished(&self) -> Result<PowerEstimate, JsValue> {
        let unfinished = || {
            plain_error(&format!(
                "{} of {} replications counted",
                self.tally.done(),
                self.spec.replications
            ))
        };
        if self.tally.done() < self.spec.replications {
            return Err(unfinished());
        }
        let effects = match self.effects.get() {
            Some(e) => e,
            None => {
                let e = power::pilot_effects(&self.study, &self.spec).map_err(into_error)?;
                self.effects.get_or_init(|| e)
            }
        };
        self.tally
            .estimate(&self.spec, effects)
            .ok_or_else(unfinished)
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
