//! The one WebAssembly boundary: handles and DTOs for JavaScript (compiled only for wasm32).
//!
//! Everything here converts: JS values in (`serde_wasm_bindgen`, with the path of a bad field
//! in the error), library calls, JS values out. No model logic lives here.
//!
//! ```js
//! import init, { Agent, generateSites, SimulatedHuman, Simulation } from './pkg/trustaware.js';
//! await init();
//! const agent = new Agent({ strategy: 'adaptive', num_sites: 40, robot_health_weight: 0.5,
//!                           threat_prior: 0.575 });
//! agent.rate(0.6);                                   // pre-mission rating
//! const rec = agent.recommend(0.92);                 // { recommendation, q, beliefs, ... }
//! agent.observe({ action: 1, threat: true }, 0.7);   // what the participant did, their rating
//! localStorage.agent = JSON.stringify(agent.snapshot());
//! const again = Agent.restore(JSON.parse(localStorage.agent));
//! ```

use crate::error::{FieldError, deserialize_at};
use crate::record::AgentBeliefsRecord;
use crate::reward::{Action, Costs};
use crate::sim::{ParticipantGroup, SimulatedHuman as CoreHuman};
use crate::strategy::{Agent as CoreAgent, AgentConfig, Outcome, Recommendation};
use crate::threat::{DroneSensor, ThreatSchedule, generate_sites};
use crate::trust::TrustParams;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::Serialize;
use serde::de::DeserializeOwned;
use wasm_bindgen::prelude::*;

mod sim;
mod study;
pub use sim::{Simulation, simulate_mission_js};
pub use study::{Mission, Study, fallback_order_js, study_design};

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &str = r#"
/** 0 = search without the armored robot, 1 = deploy it. */
export type Action = 0 | 1;
export type StrategyName = "non-learner" | "non-adaptive" | "adaptive";
export interface TrustParams { alpha0: number; beta0: number; ws: number; wf: number; }
export interface AgentConfig {
  strategy: StrategyName; num_sites: number; robot_health_weight: number; threat_prior: number;
  kappa?: number; discount?: number; costs?: { health: number; time: number };
  grid_step?: number; health_weight_prior?: number[] | null; initial_trust?: TrustParams;
  fit_bounds?: { alpha0: [number, number]; beta0: [number, number]; ws: [number, number]; wf: [number, number] };
  fit_options?: { max_iterations: number; gradient_tolerance: number };
  performance_rule?: "observed" | "expected";
}
export interface FitReport { theta: TrustParams; ln_likelihood: number; iterations: number; gradient_norm: number; converged: boolean; }
export interface AgentBeliefs { trust_estimate: number; theta_hat: TrustParams; health_weight_estimate: number; posterior: number[]; robot_health_weight: number; q: [number, number]; }
export interface RecommendationDto { site: number; recommendation: Action; q: [number, number]; reading: number; trust_estimate: number; health_weight_estimate: number; robot_health_weight: number; beliefs: AgentBeliefs; }
export interface Observed { followed: boolean; success: boolean; fit: FitReport | null; }
export interface Site { threat: boolean; reading: number; }
export type ThreatSchedule = { kind: "bernoulli"; prior: number } | { kind: "fixed"; count: number };
"#;

/// A JS `Error` with `message` and a `field` property: the dotted path of the offending input
/// field (`agent.kappa`, `mission.num_sites`), or `""` when the error is not about one field.
/// Every error the module throws is one of these, so a page reads `e.field` instead of parsing
/// the message.
pub(crate) fn js_error(field: &str, message: &str) -> JsValue {
    js_error_with_reason(field, message, message)
}

/// [`js_error`] with a `reason` property besides: what is wrong, without the field's name
/// (for a list of problems that shows the field in a column of its own).
pub(crate) fn js_error_with_reason(field: &str, reason: &str, message: &str) -> JsValue {
    let e = js_sys::Error::new(message);
    // Setting a property on a fresh Error cannot fail.
    let _ = js_sys::Reflect::set(&e, &"field".into(), &field.into());
    let _ = js_sys::Reflect::set(&e, &"reason".into(), &reason.into());
    e.into()
}

/// An error that is not about one input field.
pub(crate) fn plain_error(message: &str) -> JsValue {
    js_error("", message)
}

/// Converts any error into a JS `Error` carrying its message (`field` empty).
pub(crate) fn into_error(e: impl std::fmt::Display) -> JsValue {
    plain_error(&e.to_string())
}

/// A [`FieldError`] as a JS `Error`, its field nested under `prefix`.
pub(crate) fn field_error(e: FieldError, prefix: &str) -> JsValue {
    let e = e.within(prefix);
    js_error_with_reason(&e.field, &e.reason, &e.message())
}

/// Deserializes a JS value, naming the path of the offending field (`costs.health`) on error.
///
/// `serde_wasm_bindgen` reads only the fields a struct declares, so `deny_unknown_fields` does
/// not catch a misspelt key there; [`unknown_key`] does, by comparing the input's keys with
/// those of the value re-serialized.
pub(crate) fn from_js<T: DeserializeOwned + Serialize>(
    what: &str,
    value: JsValue,
) -> Result<T, JsValue> {
    let de = serde_wasm_bindgen::Deserializer::from(value.clone());
    let parsed: T = deserialize_at(de, "").map_err(|e| {
        if e.field.is_empty() {
            js_error("", &format!("invalid {what}: {}", e.reason))
        } else {
            js_error_with_reason(
                &e.field,
                &e.reason,
                &format!("invalid {what} field `{}`: {}", e.field, e.reason),
            )
        }
    })?;
    if let Some(path) = unknown_key(&value, &to_js(&parsed)?, "") {
        return Err(js_error_with_reason(
            &path,
            "unknown field",
            &format!("invalid {what}: unknown field `{path}`"),
        ));
    }
    Ok(parsed)
}

/// The path of the first key of `input` (an object, recursively) that `canonical` lacks.
/// Keys whose value is `null` or `undefined` are ignored (they mean "absent").
fn unknown_key(input: &JsValue, canonical: &JsValue, path: &str) -> Option<String> {
    if js_sys::Array::is_array(input) && js_sys::Array::is_array(canonical) {
        let (a, b) = (js_sys::Array::from(input), js_sys::Array::from(canonical));
        return (0..a.length().min(b.length()))
            .find_map(|i| unknown_key(&a.get(i), &b.get(i), &format!("{path}[{i}]")));
    }
    if !input.is_object() || js_sys::Array::is_array(input) || !canonical.is_object() {
        return None;
    }
    let input_obj: &js_sys::Object = input.unchecked_ref();
    for key in js_sys::Object::keys(input_obj).iter() {
        let v = js_sys::Reflect::get(input, &key).unwrap_or(JsValue::UNDEFINED);
        if v.is_null() || v.is_undefined() {
            continue;
        }
        let name = key.as_string().unwrap_or_default();
        let child = if path.is_empty() {
            name.clone()
        } else {
            format!("{path}.{name}")
        };
        if !js_sys::Reflect::has(canonical, &key).unwrap_or(false) {
            return Some(child);
        }
        let c = js_sys::Reflect::get(canonical, &key).unwrap_or(JsValue::UNDEFINED);
        if let Some(p) = unknown_key(&v, &c, &child) {
            return Some(p);
        }
    }
    None
}

pub(crate) fn to_js<T: Serialize>(value: &T) -> Result<JsValue, JsValue> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(into_error)
}

/// A seed from JS: a non-negative integer below 2^53.
pub(crate) fn seed(value: f64) -> Result<u64, JsValue> {
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < 9_007_199_254_740_992.0
    {
        Ok(value as u64)
    } else {
        Err(plain_error(&format!(
            "seed must be an integer in [0, 2^53), got {value}"
        )))
    }
}

/// A recommendation with the beliefs behind it (what a trial record logs).
#[derive(Serialize)]
struct RecommendationDto {
    #[serde(flatten)]
    rec: Recommendation,
    beliefs: AgentBeliefsRecord,
}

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
    pub fn rate(&mut self, rating: f64) -> Result<JsValue, JsValue> {
        let fit = self.inner.rate(rating).map_err(into_error)?;
        to_js(&fit)
    }

    /// The recommendation for drone reading `reading` at the current site
    /// (`RecommendationDto`).
    pub fn recommend(&mut self, reading: f64) -> Result<JsValue, JsValue> {
        let rec = self.inner.recommend(reading).map_err(into_error)?;
        let beliefs = AgentBeliefsRecord::new(&rec, &self.inner.beliefs());
        to_js(&RecommendationDto { rec, beliefs })
    }

    /// Learns from `{action, threat}` at the pending site and the rating after it (or
    /// `undefined`); returns `Observed`.
    pub fn observe(&mut self, outcome: JsValue, rating: Option<f64>) -> Result<JsValue, JsValue> {
        let outcome: Outcome = from_js("outcome", outcome)?;
        let observed = self.inner.observe(outcome, rating).map_err(into_error)?;
        to_js(&observed)
    }

    /// Everything the agent believes now (`Beliefs`).
    pub fn beliefs(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.beliefs())
    }

    /// The pending recommendation, if any (after a reload, to show it again).
    pub fn pending(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.pending())
    }

    /// The whole agent state as a plain object (JSON-safe), for `Agent.restore`.
    pub fn snapshot(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner)
    }

    /// An agent exactly as it was when `snapshot` was taken.
    pub fn restore(snapshot: JsValue) -> Result<Agent, JsValue> {
        let inner: CoreAgent = from_js("agent snapshot", snapshot)?;
        inner
            .validate()
            .map_err(|e| plain_error(&format!("invalid agent snapshot: {e}")))?;
        Ok(Agent { inner })
    }
}

/// The ground truth and drone readings of a mission (`Site[]`), from a `ThreatSchedule` and a
/// seed.
#[wasm_bindgen(js_name = generateSites)]
pub fn generate_sites_js(
    schedule: JsValue,
    num_sites: usize,
    seed_value: f64,
) -> Result<JsValue, JsValue> {
    let schedule: ThreatSchedule = from_js("threat schedule", schedule)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed(seed_value)?);
    let sites = generate_sites(schedule, num_sites, &DroneSensor::default(), &mut rng)
        .map_err(into_error)?;
    to_js(&sites)
}

/// A fresh random seed from the browser's `crypto.getRandomValues` (for a participant whose
/// mission is not given a seed by the study), below 2^53 so it is exact as a JS number.
#[wasm_bindgen(js_name = randomSeed)]
pub fn random_seed() -> Result<f64, JsValue> {
    let mut bytes = [0u8; 8];
    getrandom::fill(&mut bytes).map_err(into_error)?;
    Ok((u64::from_le_bytes(bytes) >> 11) as f64)
}

/// A simulated participant that plays the real page (`?simulate=1`).
#[wasm_bindgen]
pub struct SimulatedHuman {
    inner: CoreHuman,
    rng: ChaCha8Rng,
}

#[wasm_bindgen]
impl SimulatedHuman {
    /// A human with health weight `health_weight`; `params` (`TrustParams`) or, if `undefined`,
    /// a draw from `group` (`"all"`, `"bayesian-decision-maker"`, `"disbeliever"`,
    /// `"oscillator"`); `costs` `{health, time}` or `undefined` for 10/10.
    #[wasm_bindgen(constructor)]
    pub fn new(
        health_weight: f64,
        params: JsValue,
        group: Option<String>,
        costs: JsValue,
        seed_value: f64,
    ) -> Result<SimulatedHuman, JsValue> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed(seed_value)?);
        let params: TrustParams = if params.is_undefined() || params.is_null() {
            let group: ParticipantGroup = match group {
                Some(g) => from_js("participant group", JsValue::from_str(&g))?,
                None => ParticipantGroup::All,
            };
            group.draw(&mut rng)
        } else {
            from_js("trust params", params)?
        };
        let costs: Costs = if costs.is_undefined() || costs.is_null() {
            Costs::default()
        } else {
            from_js("costs", costs)?
        };
        let inner = CoreHuman::new(params, health_weight, costs).map_err(into_error)?;
        Ok(SimulatedHuman { inner, rng })
    }

    /// Its trust parameters (`TrustParams`).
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
        self.inner.rate(&mut self.rng)
    }

    /// Its whole state, random stream position included, as a plain JSON-safe object, so a
    /// reloaded page continues with exactly the draws it would have made.
    pub fn snapshot(&self) -> Result<JsValue, JsValue> {
        let stream = self.rng.get_stream();
        let pos = self.rng.get_word_pos();
        to_js(&HumanSnapshot {
            human: self.inner.clone(),
            seed: self.rng.get_seed().to_vec(),
            stream: [(stream >> 32) as u32, stream as u32],
            word_pos: [0, 1, 2, 3].map(|i| (pos >> (96 - 32 * i)) as u32),
        })
    }

    /// A human exactly as it was when `snapshot` was taken.
    pub fn restore(snapshot: JsValue) -> Result<SimulatedHuman, JsValue> {
        let snap: HumanSnapshot = from_js("human snapshot", snapshot)?;
        snap.human
            .validate()
            .map_err(|e| plain_error(&format!("invalid human snapshot: {e}")))?;
        let seed: [u8; 32] =
            snap.seed.as_slice().try_into().map_err(|_| {
                plain_error("invalid human snapshot field `seed`: must hold 32 bytes")
            })?;
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream((u64::from(snap.stream[0]) << 32) | u64::from(snap.stream[1]));
        rng.set_word_pos(
            snap.word_pos
                .iter()
                .fold(0u128, |acc, w| (acc << 32) | u128::from(*w)),
        );
        Ok(SimulatedHuman {
            inner: snap.human,
            rng,
        })
    }
}

/// What `SimulatedHuman.snapshot` stores; the 64- and 128-bit stream counters as 32-bit words
/// (most significant first), because JS numbers are exact only below 2^53.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct HumanSnapshot {
    human: CoreHuman,
    seed: Vec<u8>,
    stream: [u32; 2],
    word_pos: [u32; 4],
}
