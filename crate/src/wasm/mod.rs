//! The one WebAssembly boundary: handles and DTOs for JavaScript (compiled only for wasm32).
//!
//! Everything here converts: JS values in (`serde_wasm_bindgen`, with the path of a bad field
//! in the error), library calls, JS values out. No model logic lives here.
//!
//! ```js
//! import init, { Agent, Study, SimulatedHuman } from './pkg/trustaware.js';
//! await init();
//! // A whole mission of a study (the page's way; see study.rs): sites, clock, health, records.
//! const study = new Study({ mission: config.mission, practice: config.practice, agent: config.agent });
//! const mission = study.mission(0, 'adaptive', 42);
//! // Or the agent alone, for one's own task:
//! const agent = new Agent({ strategy: 'adaptive', num_sites: 40, robot_health_weight: 0.5,
//!                           threat_prior: 0.575 });
//! agent.rate(0.6);                                   // pre-mission rating
//! const rec = agent.recommend(0.92);                 // { recommendation, q, beliefs, ... }
//! agent.observe({ action: 1, threat: true }, 0.7);   // what the participant did, their rating
//! ```
//!
//! Every byte here counts against the module's 300 KB budget (docs/benchmarks.md): what a
//! page stores (a mission, a simulated person) is kept as small plain data (a mission's log, an
//! array of numbers) because each type read from JS costs the module its own serde code.

// The JS conversions both wasm modules use (crate/src/js.rs), under the names study.rs uses.
pub(crate) use crate::js::{field_error, from_js, into_error, js_error, plain_error, seed, to_js};
use crate::record::{AgentBeliefsRecord, RecommendationRecord};
use crate::reward::Action;
use crate::sim::SimulatedHuman as CoreHuman;
use crate::sim::person::{PersonModel, SimulatedPerson};
use crate::strategy::{Agent as CoreAgent, AgentConfig, Outcome};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use wasm_bindgen::prelude::*;

mod study;
pub use study::{Mission, Study, fallback_order_js, study_design};

// The records, configs and views are declared in `types.d.ts`, generated from the Rust types
// (`trustaware schema`, crate/src/schema.rs; scripts/build writes it beside this module's own
// declarations), not restated here.
#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &str = r#"
export type * from "./types.js";
import type {
  Action, AgentBeliefsRecord, AgentConfig, Briefing, Costs, Beliefs, FitReport, MissionStart, MissionSummary,
  MissionSnapshot, MissionView, Observed, RecordKind, SiteDone, Recommendation, RecommendationRecord, Site, Strategy,
  StudyDesign, StudyWarning,
  StudyMissions, TrialRecord, TrustParams,
} from "./types.js";
/** The strategy names (`Strategy` in types.d.ts). */
export type StrategyName = Strategy;
"#;

/// The trust-aware agent for one mission.
#[wasm_bindgen]
pub struct Agent {
    inner: CoreAgent,
}

#[wasm_bindgen]
impl Agent {
    /// An agent from an `AgentConfig` object; throws naming the bad field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: JsValue) -> Result<Agent, JsValue> {
        let config: AgentConfig = from_js("agent config", config)?;
        let inner = CoreAgent::new(config).map_err(into_error)?;
        Ok(Agent { inner })
    }

    /// The next site (0-based).
    #[wasm_bindgen(getter)]
    pub fn site(&self) -> usize {
        self.inner.site()
    }

    /// Sites in the mission.
    #[wasm_bindgen(getter, js_name = numSites)]
    pub fn num_sites(&self) -> usize {
        self.inner.config().num_sites
    }

    /// A rating between sites (the pre-mission rating), in [0, 1]; returns the `FitReport`.
    #[wasm_bindgen(unchecked_return_type = "FitReport")]
    pub fn rate(&mut self, rating: f64) -> Result<JsValue, JsValue> {
        let fit = self.inner.rate(rating).map_err(into_error)?;
        to_js(&fit)
    }

    /// The recommendation for drone reading `reading` at the current site
    /// (`RecommendationDto`).
    #[wasm_bindgen(unchecked_return_type = "RecommendationRecord")]
    pub fn recommend(&mut self, reading: f64) -> Result<JsValue, JsValue> {
        let rec = self.inner.recommend(reading).map_err(into_error)?;
        let beliefs = AgentBeliefsRecord::new(&rec, &self.inner.beliefs());
        to_js(&RecommendationRecord { rec, beliefs })
    }

    /// Learns from `{action, threat}` at the pending site and the rating after it (or
    /// `undefined`); returns `Observed`.
    #[wasm_bindgen(unchecked_return_type = "Observed")]
    pub fn observe(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "{ action: Action; threat: boolean }")]
        outcome: JsValue,
        rating: Option<f64>,
    ) -> Result<JsValue, JsValue> {
        let outcome: Outcome = from_js("outcome", outcome)?;
        let observed = self.inner.observe(outcome, rating).map_err(into_error)?;
        to_js(&observed)
    }

    /// Everything the agent believes now (`Beliefs`).
    #[wasm_bindgen(unchecked_return_type = "Beliefs")]
    pub fn beliefs(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.beliefs())
    }

    /// The pending recommendation, if any (after a reload, to show it again).
    #[wasm_bindgen(unchecked_return_type = "Recommendation | null")]
    pub fn pending(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.pending())
    }
}

/// A fresh random seed from the browser's `crypto.getRandomValues` (for a participant whose
/// mission is not given a seed by the study), below 2^53 so it is exact as a JS number.
#[wasm_bindgen(js_name = randomSeed)]
pub fn random_seed() -> Result<f64, JsValue> {
    let mut bytes = [0u8; 8];
    getrandom::fill(&mut bytes).map_err(into_error)?;
    Ok((u64::from_le_bytes(bytes) >> 11) as f64)
}

/// The build's version as the page records it (`session_meta.app_version`) and shows it.
#[wasm_bindgen(js_name = appVersion)]
pub fn app_version() -> String {
    crate::record::WEB_APP_VERSION.into()
}

/// The record kinds' names on the wire, in order (`session_meta`, `trial`, ...): the page's
/// list of them, for the survey platform's one field per kind (web/app/parent-fields.js).
#[wasm_bindgen(js_name = recordKinds, unchecked_return_type = "RecordKind[]")]
pub fn record_kinds() -> Vec<String> {
    crate::record::RecordKind::ALL
        .map(|k| k.name().to_owned())
        .to_vec()
}

/// The simulated participant of seed `person_seed`, with the page's population
/// (`trustaware::sim::person::PersonModel::default`).
fn person(person_seed: f64) -> Result<SimulatedPerson, JsValue> {
    Ok(SimulatedPerson::draw(
        seed(person_seed)?,
        0,
        &PersonModel::default(),
    ))
}

/// A simulated participant that plays the real page (`?simulate=1`).
#[wasm_bindgen]
pub struct SimulatedHuman {
    inner: CoreHuman,
    rng: ChaCha8Rng,
}

#[wasm_bindgen]
impl SimulatedHuman {
    /// The human of the simulated participant of seed `person_seed` for mission `slot`
    /// (`"practice"` or 0-2), deciding and judging with `study`'s decision costs: participant 0
    /// of `trustaware pilot --seed person_seed` (`trustaware::sim::person::SimulatedPerson`,
    /// the one home of the person's draws).
    ///
    /// `previous` is the human of the mission the page played before (taken over: the JS
    /// object is spent), or nothing; a mission after the first starts from the trust it ended
    /// with, keeping `trust_memory` of it (0-1; default `trustaware::sim::TRUST_MEMORY`), as
    /// `trustaware pilot --trust-memory` plays it. The Rust side decides when trust carries.
    #[wasm_bindgen(constructor)]
    pub fn new(
        study: &Study,
        person_seed: f64,
        slot: JsValue,
        previous: Option<SimulatedHuman>,
        trust_memory: Option<f64>,
    ) -> Result<SimulatedHuman, JsValue> {
        let memory = trust_memory.unwrap_or(crate::sim::TRUST_MEMORY);
        crate::error::check_range("trust_memory", memory, 0.0, 1.0)
            .map_err(|e| field_error(e, ""))?;
        let model = PersonModel {
            trust_memory: memory,
            ..PersonModel::default()
        };
        let (inner, rng) = SimulatedPerson::draw(seed(person_seed)?, 0, &model)
            .human(
                study::slot(&slot)?,
                study.missions().decision_costs(),
                previous.as_ref().map(|p| &p.inner),
            )
            .map_err(|e| field_error(e, ""))?;
        Ok(SimulatedHuman { inner, rng })
    }

    /// The fraction of a mission's trust a simulated person carries into the next unless told
    /// otherwise (`trustaware::sim::TRUST_MEMORY`, the pilot's default).
    #[wasm_bindgen(js_name = defaultTrustMemory)]
    pub fn default_trust_memory() -> f64 {
        crate::sim::TRUST_MEMORY
    }

    /// The preference slider's position (0-100) that person reports before mission
    /// `position` (0-2).
    #[wasm_bindgen(js_name = reportedPreference)]
    pub fn reported_preference(person_seed: f64, position: u32) -> Result<f64, JsValue> {
        let p = person(person_seed)?;
        let r = p
            .reported_preferences
            .get(position as usize)
            .ok_or_else(|| js_error("mission", "the mission must be a position 0, 1 or 2"))?;
        Ok((100.0 * r).round())
    }

    /// The fresh site seed of that person's mission `position` (what the page plays when the
    /// study fixes no seed).
    #[wasm_bindgen(js_name = missionSeed)]
    pub fn mission_seed(person_seed: f64, position: u32) -> Result<f64, JsValue> {
        Ok(person(person_seed)?.mission_seed(position) as f64)
    }

    /// Its true health weight.
    #[wasm_bindgen(getter, js_name = healthWeight)]
    pub fn health_weight(&self) -> f64 {
        self.inner.health_weight()
    }

    /// Its trust parameters (`TrustParams`).
    #[wasm_bindgen(unchecked_return_type = "TrustParams")]
    pub fn params(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.params())
    }

    /// Its mean trust now.
    #[wasm_bindgen(getter)]
    pub fn trust(&self) -> f64 {
        self.inner.trust().mean()
    }

    /// The action (0 or 1) it takes after `recommendation` (0 or 1) at reading `reading`.
    pub fn choose(&mut self, reading: f64, recommendation: u8) -> Result<u8, JsValue> {
        let rec = Action::from_index(recommendation).ok_or_else(|| {
            plain_error(&format!(
                "recommendation must be 0 or 1, got {recommendation}"
            ))
        })?;
        Ok(self.inner.choose(reading, rec, &mut self.rng).into())
    }

    /// Sees the outcome and updates its trust; returns whether it judged the recommendation a
    /// success.
    pub fn experience(
        &mut self,
        recommendation: u8,
        threat: bool,
        reading: f64,
    ) -> Result<bool, JsValue> {
        let rec = Action::from_index(recommendation).ok_or_else(|| {
            plain_error(&format!(
                "recommendation must be 0 or 1, got {recommendation}"
            ))
        })?;
        Ok(self.inner.experience(rec, threat, reading))
    }

    /// The milliseconds it takes to decide at a site, drawn (log-normal; see
    /// `trustaware::sim::SimulatedHuman::response_time_ms`): under simulation the mission clock
    /// advances by these, not by the page's wall clock, so the records do not depend on
    /// `?speed=`.
    #[wasm_bindgen(js_name = responseTimeMs)]
    pub fn response_time_ms(&mut self) -> f64 {
        self.inner.response_time_ms(&mut self.rng)
    }

    /// A trust rating in [0, 1] sampled from its trust distribution.
    pub fn rate(&mut self) -> f64 {
        self.inner
            .rate(crate::sim::RatingNoise::Beta, &mut self.rng)
    }

    /// Its whole state, random stream position included, as a plain JSON-safe object, so a
    /// reloaded page continues with exactly the draws it would have made.
    pub fn snapshot(&self) -> Result<JsValue, JsValue> {
        let stream = self.rng.get_stream();
        let pos = self.rng.get_word_pos();
        // One array of numbers (a struct here cost the module 12 KB to read): the human's
        // parts, then the 32-bit words of the seed (8), the stream (2) and the word position
        // (4), most significant first, since JS numbers are exact only below 2^53.
        let mut words: Vec<f64> = self.inner.to_parts().to_vec();
        let seed = self.rng.get_seed();
        words.extend(
            seed.chunks(4)
                .map(|c| f64::from(u32::from_le_bytes([c[0], c[1], c[2], c[3]]))),
        );
        words.extend([(stream >> 32) as u32, stream as u32].map(f64::from));
        words.extend([0, 1, 2, 3].map(|i| f64::from((pos >> (96 - 32 * i)) as u32)));
        to_js(&words)
    }

    /// A human exactly as it was when `snapshot` was taken.
    pub fn restore(snapshot: JsValue) -> Result<SimulatedHuman, JsValue> {
        let words: Vec<f64> = from_js("human snapshot", snapshot)?;
        if words.len() != 11 + 8 + 2 + 4 {
            return Err(plain_error("invalid human snapshot: must hold 25 numbers"));
        }
        let inner = CoreHuman::from_parts(&words[..11])
            .map_err(|e| plain_error(&format!("invalid human snapshot: {e}")))?;
        let word = |x: f64| -> Result<u32, JsValue> {
            if (0.0..=f64::from(u32::MAX)).contains(&x) && x.fract() == 0.0 {
                Ok(x as u32)
            } else {
                Err(plain_error(&format!(
                    "invalid human snapshot: {x} is not a 32-bit word"
                )))
            }
        };
        let mut seed = [0u8; 32];
        for (i, w) in words[11..19].iter().enumerate() {
            seed[4 * i..4 * i + 4].copy_from_slice(&word(*w)?.to_le_bytes());
        }
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream((u64::from(word(words[19])?) << 32) | u64::from(word(words[20])?));
        let mut pos = 0u128;
        for w in &words[21..25] {
            pos = (pos << 32) | u128::from(word(*w)?);
        }
        rng.set_word_pos(pos);
        Ok(SimulatedHuman { inner, rng })
    }
}
