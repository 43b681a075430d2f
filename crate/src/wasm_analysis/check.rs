//! The design check's side of the analysis module: the simulation page's "Plan a study" view
//! runs `trustaware check` ([`crate::sim::check`]; docs/planning.md, "The design check") by
//! ranges of replications in its Web Workers and merges their counts here; the pilot and the
//! report are made here too, so the page shows the CLI's check, its text lines and its
//! warnings, for the same settings and seed. JavaScript only splits the work and renders.
//!
//! ```js
//! const plan = new CheckPlan(studyJson, { participants: 24, grid: '6:6:96',
//!   replications: 150, alpha: 0.05, target: 0.8, seed: 1, health_weight: 'uniform' });
//! plan.add(0, 10, plan.runReplications(0, 10));  // in a worker, then on the page
//! if (plan.done === plan.replications) show(plan.report('studies/default.json'));
//! ```

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::error::FieldError;
use crate::js::{field_error, from_js, into_error, plain_error, seed, to_js};
use crate::sim::check::{self, CheckCounts, CheckSpec, defaults};
use crate::sim::pilot::{PilotStudy, WeightDistribution};
use crate::sim::power::parse_grid;

/// `trustaware check`'s flags, as a JS object.
#[derive(Deserialize, Serialize)]
struct CheckOptions {
    /// `--participants`: the planned N.
    participants: usize,
    /// `--grid`: `A:S:B`, `N` or `N1,N2,...`.
    grid: String,
    replications: usize,
    alpha: f64,
    target: f64,
    /// An integer below 2^53.
    seed: f64,
    /// `--health-weight`: `uniform`, `beta:A,B` or a number.
    health_weight: String,
    /// `--pilot-participants` (`None`: the CLI's default).
    #[serde(default)]
    pilot_participants: Option<usize>,
    /// `--trust-memory` (`None`: the CLI's default).
    #[serde(default)]
    trust_memory: Option<f64>,
}

/// `trustaware check`'s defaults ([`defaults`]) as the page's form takes them:
/// `{participants, grid, replications, alpha, target, seed, health_weight, pilot_participants}`.
#[wasm_bindgen(js_name = checkDefaults)]
pub fn check_defaults() -> Result<JsValue, JsValue> {
    to_js(&serde_json::json!({
        "participants": defaults::PARTICIPANTS, "grid": defaults::GRID,
        "replications": defaults::REPLICATIONS, "alpha": defaults::ALPHA,
        "target": defaults::TARGET, "seed": defaults::SEED, "health_weight": "uniform",
        "pilot_participants": defaults::PILOT_PARTICIPANTS,
        "trust_memory": crate::sim::TRUST_MEMORY,
    }))
}

/// A design check of one study the page runs in shares.
#[wasm_bindgen]
pub struct CheckPlan {
    study: PilotStudy,
    spec: CheckSpec,
    counts: CheckCounts,
    counted: Vec<bool>,
}

#[wasm_bindgen]
impl CheckPlan {
    /// The check of the study config `study` (web/studies/*.json's text, its `hypotheses`
    /// checked, else the paper's) with `options` (`{participants, grid, replications, alpha,
    /// target, seed, health_weight, pilot_participants}`, the CLI's flags); throws naming the
    /// bad field (`study.…` for the config, `study.hypotheses[1]` for a bad hypothesis).
    #[wasm_bindgen(constructor)]
    pub fn new(study: &str, options: JsValue) -> Result<CheckPlan, JsValue> {
        let study = PilotStudy::parse(study).map_err(|e| field_error(e, "study"))?;
        let o: CheckOptions = from_js("check options", options)?;
        let spec = CheckSpec {
            planned: o.participants,
            grid: parse_grid(&o.grid)
                .map_err(|reason| field_error(FieldError::new("grid", reason), ""))?,
            replications: o.replications,
            alpha: o.alpha,
            target: o.target,
            seed: seed(o.seed)?,
            health_weight: WeightDistribution::parse(&o.health_weight)
                .map_err(|reason| field_error(FieldError::new("health_weight", reason), ""))?,
            preference_noise: crate::sim::PREFERENCE_NOISE,
            trust_memory: o.trust_memory.unwrap_or(crate::sim::TRUST_MEMORY),
            pilot_participants: o.pilot_participants.unwrap_or(defaults::PILOT_PARTICIPANTS),
            hypotheses: None,
        };
        spec.validate().map_err(|e| field_error(e, ""))?;
        Ok(CheckPlan {
            counts: check::zero_counts(&spec),
            counted: vec![false; spec.replications],
            study,
            spec,
        })
    }

    /// Simulated studies per N.
    #[wasm_bindgen(getter)]
    pub fn replications(&self) -> usize {
        self.spec.replications
    }

    /// Replications counted so far ([`CheckPlan::add`]).
    #[wasm_bindgen(getter)]
    pub fn done(&self) -> usize {
        self.counted.iter().filter(|&&c| c).count()
    }

    /// Runs the replications `start..end` and returns their counts, flat ([`check::flatten`]),
    /// for [`CheckPlan::add`] on the page's own plan.
    #[wasm_bindgen(js_name = runReplications)]
    pub fn run_replications(&self, start: usize, end: usize) -> Result<Vec<u32>, JsValue> {
        if start > end || end > self.spec.replications {
            return Err(plain_error(&format!(
                "replications {start}..{end} are not within 0..{}",
                self.spec.replications
            )));
        }
        let counts = check::replications(&self.study, &self.spec, start..end)
            .map_err(|e| into_error(e.message()))?;
        Ok(check::flatten(&counts)
            .into_iter()
            .map(|c| c as u32)
            .collect())
    }

    /// Counts the replications `start..end` ([`CheckPlan::run_replications`]'s `counts`);
    /// throws for a range counted already or outside the check, or counts of other designs.
    pub fn add(&mut self, start: usize, end: usize, counts: &[u32]) -> Result<(), JsValue> {
        let flat: Vec<usize> = counts.iter().map(|&c| c as usize).collect();
        let designs = check::unflatten(&flat)
            .filter(|d| d.len() == self.counts.len())
            .ok_or_else(|| {
                plain_error(&format!(
                    "counts must hold {} numbers per design, for {} designs",
                    check::PER_DESIGN,
                    self.counts.len()
                ))
            })?;
        let total = self.counted.len();
        let share = self.counted.get_mut(start..end.max(start)).ok_or_else(|| {
            plain_error(&format!(
                "replications {start}..{end} are not within 0..{total}"
            ))
        })?;
        if share.iter().any(|&c| c) {
            return Err(plain_error(&format!(
                "replications {start}..{end} were counted already"
            )));
        }
        share.iter_mut().for_each(|c| *c = true);
        check::add_counts(&mut self.counts, &designs);
        Ok(())
    }

    /// The check (`trustaware check --format json`'s) with its report in plain words, as the
    /// CLI prints it (`name`: the study's name in its first line): `{check, text}`, `text` one
    /// string per line. Runs the check's one large pilot (here, on the calling thread); throws
    /// until every replication is counted.
    pub fn report(&self, name: &str) -> Result<JsValue, JsValue> {
        if self.done() < self.spec.replications {
            return Err(plain_error(&format!(
                "{} of {} replications counted",
                self.done(),
                self.spec.replications
            )));
        }
        let pilot =
            check::pilot_summary(&self.study, &self.spec).map_err(|e| into_error(e.message()))?;
        let result = check::assemble(&self.study, &self.spec, &pilot, &self.counts);
        to_js(&serde_json::json!({
            "text": result.text_lines(name),
            "check": result,
        }))
    }
}
