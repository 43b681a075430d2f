//! Simulated humans and simulated missions (docs/model.md; the simulation study: docs/reproduction.md).
//!
//! A simulated human draws `theta` from the 45 fitted participants ([`participants`]), has true
//! health weight `w^h_h`, acts by the bounded-rationality disuse model with `kappa = 1` at its
//! mean trust, judges performance with its true weights and the observed outcome, and reports
//! a rating sampled from `Beta(alpha_i, beta_i)`. Every draw comes from the caller's RNG.

#[cfg(any(not(target_arch = "wasm32"), feature = "analysis"))]
pub mod check;
pub mod participants;
pub mod person;
// Natively, and in the browser's analysis module (the `analysis` feature: the report's
// statistics they need are there); never in the study module.
#[cfg(any(not(target_arch = "wasm32"), feature = "analysis"))]
pub mod pilot;
pub mod population;
#[cfg(any(not(target_arch = "wasm32"), feature = "analysis"))]
pub mod power;
pub mod sweep;

use crate::error::FieldError;
use crate::human::BehaviorModel;
use crate::mission::{Mission, MissionConfig, MissionError, MissionPhase};
use crate::record::TrialRecord;
use crate::reward::{Action, Costs, PerformanceRule, performance};
use crate::strategy::AgentConfig;
use crate::threat::{DroneSensor, SensorParams, Site, ThreatSchedule, generate_sites};
use crate::trust::{TrustParams, TrustState};
use rand::Rng;
use rand::RngExt;
use rand_distr::{Beta, Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Which fitted participants a simulated human's `theta` is drawn from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParticipantGroup {
    /// All 45, uniformly: the groups with their frequencies 31/9/5.
    #[default]
    All,
    /// The 31 "Bayesian decision makers".
    BayesianDecisionMaker,
    /// The 9 "disbelievers".
    Disbeliever,
    /// The 5 "oscillators".
    Oscillator,
}

impl ParticipantGroup {
    /// The name configs, the CLI's `--group` and CSV provenance use (serde's spelling).
    pub fn name(self) -> &'static str {
        match self {
            ParticipantGroup::All => "all",
            ParticipantGroup::BayesianDecisionMaker => "bayesian-decision-maker",
            ParticipantGroup::Disbeliever => "disbeliever",
            ParticipantGroup::Oscillator => "oscillator",
        }
    }

    /// The participants of the group.
    pub fn members(self) -> Vec<TrustParams> {
        use participants::*;
        match self {
            ParticipantGroup::All => BAYESIAN_DECISION_MAKER
                .iter()
                .chain(&DISBELIEVER)
                .chain(&OSCILLATOR)
                .copied()
                .collect(),
            ParticipantGroup::BayesianDecisionMaker => BAYESIAN_DECISION_MAKER.to_vec(),
            ParticipantGroup::Disbeliever => DISBELIEVER.to_vec(),
            ParticipantGroup::Oscillator => OSCILLATOR.to_vec(),
        }
    }

    /// One participant's `theta`, uniformly from the group.
    pub fn draw<R: Rng + ?Sized>(self, rng: &mut R) -> TrustParams {
        draw_from(&self.members(), rng)
    }
}

/// One of `members`, uniformly (one draw from `rng`). Panics if `members` is empty.
pub fn draw_from<R: Rng + ?Sized>(members: &[TrustParams], rng: &mut R) -> TrustParams {
    members[rng.random_range(0..members.len())]
}

/// A simulated participant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulatedHuman {
    params: TrustParams,
    trust: TrustState,
    health_weight: f64,
    behavior: BehaviorModel,
    rule: PerformanceRule,
}

/// How a rating is drawn from the simulated human's trust `Beta(alpha_i, beta_i)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
// Externally tagged (`"beta"`, `{"normal": {"sd": 0.1}}`): an internally tagged enum would pull
// serde's buffering deserializer into the wasm module.
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum RatingNoise {
    /// A draw from `Beta(alpha_i, beta_i)` (the paper's simulated humans; our default).
    #[default]
    Beta,
    /// The mean `alpha_i / (alpha_i + beta_i)`, no noise.
    None,
    /// The mean plus normal noise of standard deviation `sd`, clipped to `[0, 1]`.
    Normal {
        /// The noise's standard deviation, in rating units (0-1).
        sd: f64,
    },
}

impl RatingNoise {
    /// Parses `beta`, `none` or `normal:SD` (the command line's spelling).
    ///
    /// ```
    /// use trustaware::sim::RatingNoise;
    /// assert_eq!(RatingNoise::parse("normal:0.1"), Ok(RatingNoise::Normal { sd: 0.1 }));
    /// assert!(RatingNoise::parse("normal:-1").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self, String> {
        let noise = match text.trim() {
            "beta" => RatingNoise::Beta,
            "none" => RatingNoise::None,
            t => match t.strip_prefix("normal:").map(str::parse::<f64>) {
                Some(Ok(sd)) => RatingNoise::Normal { sd },
                _ => return Err(format!("`{t}` is not `beta`, `none` or `normal:SD`")),
            },
        };
        noise.validate().map_err(|e| e.reason)?;
        Ok(noise)
    }

    /// Checks the noise's spread.
    pub fn validate(self) -> Result<(), FieldError> {
        match self {
            RatingNoise::Normal { sd } => crate::error::check_range("sd", sd, 0.0, 1.0),
            _ => Ok(()),
        }
    }
}

/// The modelling choices of a simulated human the paper leaves open (docs/reproduction.md,
/// "Sensitivity"). The default is the one this project simulates with.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HumanModel {
    /// The rationality `kappa` of its choices (1).
    pub kappa: f64,
    /// How it judges a recommendation ([`PerformanceRule::Observed`]).
    pub rule: PerformanceRule,
    /// How its ratings are drawn ([`RatingNoise::Beta`]).
    pub ratings: RatingNoise,
    /// `alpha0` and `beta0` of its `theta` are multiplied by this (1): its initial trust keeps
    /// its mean and weighs as much as `prior_scale` times as many experiences.
    pub prior_scale: f64,
}

impl Default for HumanModel {
    fn default() -> Self {
        HumanModel {
            kappa: 1.0,
            rule: PerformanceRule::Observed,
            ratings: RatingNoise::Beta,
            prior_scale: 1.0,
        }
    }
}

impl HumanModel {
    /// Checks every choice; the error names the field.
    pub fn validate(&self) -> Result<(), FieldError> {
        crate::error::check_range("kappa", self.kappa, 0.0, 1e6)?;
        crate::error::check_range("prior_scale", self.prior_scale, 1e-3, 1e3)?;
        self.ratings.validate().map_err(|e| e.within("ratings"))
    }
}

impl SimulatedHuman {
    /// A human with trust dynamics `params`, true health weight `health_weight`, judging with
    /// costs `costs` as the default [`HumanModel`] does (`kappa = 1`, observed-outcome
    /// performance).
    pub fn new(params: TrustParams, health_weight: f64, costs: Costs) -> Result<Self, FieldError> {
        SimulatedHuman::with_model(params, health_weight, costs, &HumanModel::default())
    }

    /// A human as [`SimulatedHuman::new`], with `model`'s choices.
    pub fn with_model(
        params: TrustParams,
        health_weight: f64,
        costs: Costs,
        model: &HumanModel,
    ) -> Result<Self, FieldError> {
        model.validate().map_err(|e| e.within("human_model"))?;
        let params = TrustParams::new_unchecked(
            params.alpha0 * model.prior_scale,
            params.beta0 * model.prior_scale,
            params.v_s,
            params.v_f,
        );
        params
            .validate()
            .map_err(|e| FieldError::new(format!("params.{}", e.field), e.to_string()))?;
        crate::error::check_range("health_weight", health_weight, 0.0, 1.0)?;
        Ok(SimulatedHuman {
            params,
            trust: params.state_after(0, 0),
            health_weight,
            behavior: BehaviorModel {
                kappa: model.kappa,
                costs,
            },
            rule: model.rule,
        })
    }

    /// Checks a deserialized human (a snapshot from storage): valid `theta` and weight, a
    /// positive finite trust state, a finite non-negative `kappa` and costs.
    pub fn validate(&self) -> Result<(), FieldError> {
        SimulatedHuman::new(self.params, self.health_weight, self.behavior.costs)?;
        let t = self.trust;
        if !(t.alpha.is_finite() && t.alpha > 0.0 && t.beta.is_finite() && t.beta > 0.0) {
            return Err(FieldError::new(
                "trust",
                "alpha and beta must be positive and finite",
            ));
        }
        crate::error::check_range("behavior.kappa", self.behavior.kappa, 0.0, 1e6)?;
        Ok(())
    }

    /// Its whole state as numbers, for a compact snapshot: `theta` (4), the trust state (2),
    /// the health weight, `kappa`, the costs (2) and the performance rule
    /// ([`PerformanceRule::code`]). [`SimulatedHuman::from_parts`] reads it back, validated.
    pub fn to_parts(&self) -> [f64; 11] {
        let p = self.params;
        [
            p.alpha0,
            p.beta0,
            p.v_s,
            p.v_f,
            self.trust.alpha,
            self.trust.beta,
            self.health_weight,
            self.behavior.kappa,
            self.behavior.costs.health,
            self.behavior.costs.time,
            f64::from(self.rule.code()),
        ]
    }

    /// The human [`SimulatedHuman::to_parts`] described; the error names the bad part.
    pub fn from_parts(parts: &[f64]) -> Result<Self, FieldError> {
        let [a0, b0, vs, vf, alpha, beta, w, kappa, h, c, rule] = parts else {
            return Err(FieldError::new("parts", "must hold 11 numbers"));
        };
        let Some(&rule) = PerformanceRule::ALL
            .iter()
            .find(|r| f64::from(r.code()) == *rule)
        else {
            return Err(FieldError::new("rule", "must be 0, 1 or 2"));
        };
        let human = SimulatedHuman {
            params: TrustParams::new_unchecked(*a0, *b0, *vs, *vf),
            trust: TrustState {
                alpha: *alpha,
                beta: *beta,
            },
            health_weight: *w,
            behavior: BehaviorModel {
                kappa: *kappa,
                costs: Costs {
                    health: *h,
                    time: *c,
                },
            },
            rule,
        };
        human.validate()?;
        Ok(human)
    }

    /// Starts from the trust `previous` (the same person's human of the mission before)
    /// ended with, keeping the fraction `memory` of what it learned
    /// ([`TrustParams::carried`]); the error names a memory outside `[0, 1]` or a previous
    /// human of other trust dynamics.
    pub fn remember(&mut self, previous: &SimulatedHuman, memory: f64) -> Result<(), FieldError> {
        crate::error::check_range("trust_memory", memory, 0.0, 1.0)?;
        if previous.params != self.params {
            return Err(FieldError::new(
                "previous",
                "is another person's human (other trust parameters)",
            ));
        }
        self.trust = self.params.carried(previous.trust, memory);
        Ok(())
    }

    /// Its trust dynamics.
    pub fn params(&self) -> TrustParams {
        self.params
    }

    /// `w^h_h`.
    pub fn health_weight(&self) -> f64 {
        self.health_weight
    }

    /// Its trust distribution now.
    pub fn trust(&self) -> TrustState {
        self.trust
    }

    /// Chooses an action at a site with drone reading `reading` after `recommendation`.
    pub fn choose<R: Rng + ?Sized>(
        &self,
        reading: f64,
        recommendation: Action,
        rng: &mut R,
    ) -> Action {
        let p = self.behavior.choice_probabilities(
            self.trust.mean(),
            recommendation,
            self.health_weight,
            reading,
        );
        if rng.random::<f64>() < p[1] {
            Action::Use
        } else {
            Action::NotUse
        }
    }

    /// Updates its trust after seeing the outcome; returns `P_i` as it judged it.
    pub fn experience(&mut self, recommendation: Action, threat: bool, reading: f64) -> bool {
        let success = performance(
            self.rule,
            recommendation,
            threat,
            reading,
            self.health_weight,
            self.behavior.costs,
        );
        self.trust = self.trust.updated(success, &self.params);
        success
    }

    /// The milliseconds it takes to decide at a site: log-normal with median
    /// [`RESPONSE_TIME_MEDIAN_MS`] and log-scale spread [`RESPONSE_TIME_SIGMA`], rounded to
    /// whole milliseconds (a stand-in for a person's deliberation, so that a simulated mission
    /// spends mission time deciding as a person's does).
    pub fn response_time_ms<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let z: f64 = StandardNormal.sample(rng);
        (RESPONSE_TIME_MEDIAN_MS * libm::exp(RESPONSE_TIME_SIGMA * z)).round()
    }

    /// A trust rating drawn from its trust as `noise` says (the page's participant: a draw
    /// from `Beta(alpha_i, beta_i)`).
    pub fn rate<R: Rng + ?Sized>(&self, noise: RatingNoise, rng: &mut R) -> f64 {
        let mean = self.trust.mean();
        match noise {
            RatingNoise::Beta => match Beta::new(self.trust.alpha, self.trust.beta) {
                Ok(b) => b.sample(rng),
                // Parameters are validated positive and only grow, so this is unreachable; the
                // mean is the sensible answer if it ever were not.
                Err(_) => mean,
            },
            RatingNoise::None => mean,
            RatingNoise::Normal { sd } => {
                let z: f64 = StandardNormal.sample(rng);
                (mean + sd * z).clamp(0.0, 1.0)
            }
        }
    }
}

/// Half-width of the uniform noise on a simulated participant's reported preference, on the
/// 0-1 scale (the page's; the pilot's default).
pub const PREFERENCE_NOISE: f64 = 0.05;

/// The fraction of the trust a simulated participant learned in one mission that they carry
/// into the next ([`crate::trust::TrustParams::carried`]), the pilot's, the power's, the
/// check's and the page's default (docs/planning.md, "Memory between missions").
pub const TRUST_MEMORY: f64 = 0.0;

/// The reported preference (in `[0, 1]`, on the slider's 0-100 positions) of a person of true
/// weight `w`, with a uniform draw `u` in `[0, 1)` and noise of half-width `noise`: the rule
/// [`person::SimulatedPerson::draw`] reports by, for the pilot and the page's simulated
/// participant alike.
///
/// ```
/// use trustaware::sim::reported_preference;
/// assert_eq!(reported_preference(0.5, 0.75, 0.05), 0.53); // 0.5 + 0.5 * 0.05 = 0.525 -> 53
/// assert_eq!(reported_preference(0.99, 0.99, 0.05), 1.0);
/// ```
pub fn reported_preference(w: f64, u: f64, noise: f64) -> f64 {
    (100.0 * (w + (2.0 * u - 1.0) * noise))
        .round()
        .clamp(0.0, 100.0)
        / 100.0
}

/// The median time a simulated human takes to decide at a site, in milliseconds.
pub const RESPONSE_TIME_MEDIAN_MS: f64 = 2500.0;
/// The spread of the log of a simulated human's decision time.
pub const RESPONSE_TIME_SIGMA: f64 = 0.5;

/// A whole simulated mission, trial by trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissionTrace {
    /// The human's trust dynamics.
    pub human: TrustParams,
    /// The sites played.
    pub sites: Vec<Site>,
    /// The pre-mission rating, if one was asked.
    pub initial_rating: Option<f64>,
    /// One record per site.
    pub trials: Vec<TrialRecord>,
}

impl MissionTrace {
    /// The last rating (end-of-mission trust).
    pub fn end_trust(&self) -> Option<f64> {
        self.trials.last().and_then(|t| t.trust_rating)
    }

    /// The mean of the post-site ratings.
    pub fn average_trust(&self) -> Option<f64> {
        let r: Vec<f64> = self.trials.iter().filter_map(|t| t.trust_rating).collect();
        (!r.is_empty()).then(|| r.iter().sum::<f64>() / r.len() as f64)
    }

    /// How many times the human followed the recommendation.
    pub fn agreements(&self) -> usize {
        self.trials.iter().filter(|t| t.followed).count()
    }
}

/// The step of the study page's trust sliders, on their 0-100 scale.
pub const TRUST_SLIDER_STEP: f64 = 2.0;

/// A rating in `[0, 1]` as a 0-100 slider of `step` records it: the nearest position, over
/// 100 (the page's simulated participant sets its sliders so: `round(r * 50) * 2 / 100` for
/// step 2).
///
/// ```
/// use trustaware::sim::{TRUST_SLIDER_STEP, on_slider};
/// assert_eq!(on_slider(0.4149, TRUST_SLIDER_STEP), 0.42);
/// assert_eq!(on_slider(0.409, TRUST_SLIDER_STEP), 0.4);
/// ```
pub fn on_slider(rating: f64, step: f64) -> f64 {
    (rating * (100.0 / step)).round() * step / 100.0
}

/// Plays a mission (the engine, [`crate::mission::Mission`], already begun) with `human`:
/// at each site the human chooses after the recommendation, experiences the outcome and rates
/// their trust, in that order of draws, the order the study page's simulated participant uses.
/// With `response_times`, the human first draws the time it takes to decide at each site
/// ([`SimulatedHuman::response_time_ms`], charged to the mission clock and recorded), as the
/// page's simulated participant does; without, deciding takes no mission time (the paper's
/// simulations, which have no clock). With `slider_step`, each rating is recorded as a slider
/// of that step shows it ([`on_slider`]), as on the page; without, as drawn.
pub fn play_mission<R: Rng + ?Sized>(
    mission: &mut Mission,
    human: &mut SimulatedHuman,
    response_times: bool,
    noise: RatingNoise,
    slider_step: Option<f64>,
    rng: &mut R,
) -> Result<Vec<TrialRecord>, MissionError> {
    let mut trials = Vec::with_capacity(mission.sites().len());
    loop {
        let view = mission.decide()?;
        let (Some(reading), Some(recommendation)) = (view.reading, view.recommendation) else {
            break; // ended (by the clock)
        };
        let rt = response_times.then(|| human.response_time_ms(rng));
        let action = human.choose(reading, recommendation, rng);
        let view = mission.choose(action, rt.unwrap_or(0.0), rt)?;
        let Some(outcome) = view.outcome else {
            break; // deciding used up the clock
        };
        human.experience(recommendation, outcome.threat, reading);
        let drawn = human.rate(noise, rng);
        let rating = slider_step.map_or(drawn, |step| on_slider(drawn, step));
        trials.push(mission.rate(rating)?);
        if mission.phase() == MissionPhase::Ended {
            break;
        }
    }
    Ok(trials)
}

/// Plays `agent_config`'s agent against `human` over `sites` through the mission engine, the
/// human rating (as `noise` says) after every site and before the first if `initial_rating`.
#[allow(clippy::too_many_arguments)]
pub fn run_mission<R: Rng + ?Sized>(
    agent_config: AgentConfig,
    human: &mut SimulatedHuman,
    sites: &[Site],
    mission: &MissionConfig,
    initial_rating: bool,
    noise: RatingNoise,
    mission_index: u32,
    rng: &mut R,
) -> Result<MissionTrace, MissionError> {
    let mut engine = Mission::new(
        Some(mission_index),
        0,
        *mission,
        agent_config,
        sites.to_vec(),
    )?;
    let initial = initial_rating.then(|| human.rate(noise, rng));
    engine.begin(None, initial)?;
    let trials = play_mission(&mut engine, human, false, noise, None, rng)?;
    Ok(MissionTrace {
        human: human.params(),
        sites: sites.to_vec(),
        initial_rating: initial,
        trials,
    })
}

/// Everything one simulated mission needs besides the RNG.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSpec {
    /// The agent (its `num_sites` is the mission length).
    pub agent: AgentConfig,
    /// `w^h_h` of the simulated human.
    pub human_health_weight: f64,
    /// Where the human's `theta` comes from (ignored if `human_params` is given).
    #[serde(default)]
    pub group: ParticipantGroup,
    /// A fixed `theta` for the human instead of a draw.
    #[serde(default)]
    pub human_params: Option<TrustParams>,
    /// How threats are placed.
    pub schedule: ThreatSchedule,
    /// Health and time bookkeeping.
    #[serde(default)]
    pub mission: MissionConfig,
    /// Whether the human rates trust before the first site.
    #[serde(default = "default_true")]
    pub initial_rating: bool,
    /// The modelling choices the paper leaves open.
    #[serde(default)]
    #[cfg_attr(target_arch = "wasm32", serde(skip))]
    pub modelling: Modelling,
}

/// The modelling choices of a simulation the paper leaves open: the humans' and the drone's
/// (docs/reproduction.md, "Sensitivity"). Native only in a spec (serde-skipped in wasm): the
/// simulation page keeps the defaults, and their deserializers would cost the wasm module
/// some 9 KB.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Modelling {
    /// The simulated humans' choices.
    pub human: HumanModel,
    /// The drone's reading distributions.
    pub sensor: SensorParams,
}

impl Modelling {
    /// Checks both; the error names the field (`human.kappa`, `sensor`).
    pub fn validate(&self) -> Result<(), FieldError> {
        self.human.validate().map_err(|e| e.within("human"))?;
        self.drone().map(drop)
    }

    /// The drone these reading distributions describe.
    pub fn drone(&self) -> Result<DroneSensor, FieldError> {
        DroneSensor::from_params(self.sensor).map_err(|e| FieldError::new("sensor", e.to_string()))
    }
}

fn default_true() -> bool {
    true
}

/// Draws the human and the sites, then plays the mission: everything from `rng`, in a fixed
/// order (human `theta`, sites, then the mission), so a seed fixes the whole trace.
pub fn simulate_mission<R: Rng + ?Sized>(
    spec: &MissionSpec,
    rng: &mut R,
) -> Result<MissionTrace, FieldError> {
    spec.agent.validate().map_err(|e| e.within("agent"))?;
    spec.mission.validate().map_err(|e| e.within("mission"))?;
    let params = match spec.human_params {
        Some(p) => p,
        None => spec.group.draw(rng),
    };
    let mut human = SimulatedHuman::with_model(
        params,
        spec.human_health_weight,
        spec.agent.costs,
        &spec.modelling.human,
    )
    .map_err(|e| FieldError::new(format!("human_{}", e.field), e.reason))?;
    let sensor = spec.modelling.drone().map_err(|e| e.within("modelling"))?;
    let sites = generate_sites(spec.schedule, spec.agent.num_sites, &sensor, rng)
        .map_err(|e| FieldError::new("schedule", e.to_string()))?;
    // The agent's posterior belief, if it holds one, is about the drone it meets.
    let mut agent = spec.agent.clone();
    agent.sensor = spec.modelling.sensor;
    run_mission(
        agent,
        &mut human,
        &sites,
        &spec.mission,
        spec.initial_rating,
        spec.modelling.human.ratings,
        0,
        rng,
    )
    .map_err(|e| FieldError::new("agent", e.to_string()))
}

/// Mixes a seed with stream indices into an independent 64-bit seed (SplitMix64 finalizer),
/// so each simulated mission has its own reproducible stream whatever order they run in.
pub fn mix_seed(seed: u64, streams: &[u64]) -> u64 {
    let mut z = seed;
    for &s in streams {
        z = z
            .wrapping_add(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(s.wrapping_mul(0xD1B5_4A32_D192_ED03));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

    #[test]
    fn group_sizes() {
        assert_eq!(ParticipantGroup::All.members().len(), 45);
        assert_eq!(ParticipantGroup::BayesianDecisionMaker.members().len(), 31);
        assert_eq!(ParticipantGroup::Disbeliever.members().len(), 9);
        assert_eq!(ParticipantGroup::Oscillator.members().len(), 5);
    }

    #[test]
    fn human_at_full_trust_always_follows() {
        let p = TrustParams::new(1e9, 1e-3, 1.0, 1.0).unwrap();
        let h = SimulatedHuman::new(p, 0.1, Costs::default()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..200 {
            assert_eq!(h.choose(0.9, Action::Use, &mut rng), Action::Use);
        }
    }

    #[test]
    fn agent_default_guess_is_the_rounded_participant_mean() {
        let all = ParticipantGroup::All.members();
        let n = all.len() as f64;
        let mean = |f: fn(&TrustParams) -> f64| all.iter().map(f).sum::<f64>() / n;
        let guess =
            AgentConfig::new(crate::strategy::Strategy::Adaptive, 40, 0.5, 0.5).initial_trust;
        assert_eq!(guess.alpha0, mean(|p| p.alpha0).round());
        assert_eq!(guess.beta0, mean(|p| p.beta0).round());
        assert_eq!(guess.v_s, mean(|p| p.v_s).round());
        assert_eq!(guess.v_f, mean(|p| p.v_f).round());
    }

    #[test]
    fn rating_noise_models() {
        let p = TrustParams::new(30.0, 10.0, 1.0, 1.0).unwrap();
        let h = SimulatedHuman::new(p, 0.5, Costs::default()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        // No noise: exactly the mean alpha / (alpha + beta) = 0.75.
        assert_eq!(h.rate(RatingNoise::None, &mut rng), 0.75);
        // Normal noise: within [0, 1], centred on the mean (SE of 2,000 draws of SD <= 0.5: 0.011).
        let draws: Vec<f64> = (0..2000)
            .map(|_| h.rate(RatingNoise::Normal { sd: 0.5 }, &mut rng))
            .collect();
        assert!(draws.iter().all(|r| (0.0..=1.0).contains(r)));
        assert!(draws.contains(&1.0), "clipped at 1");
        let beta: Vec<f64> = (0..2000)
            .map(|_| h.rate(RatingNoise::Beta, &mut rng))
            .collect();
        let mean = beta.iter().sum::<f64>() / 2000.0;
        // Beta(30, 10): mean 0.75, SD 0.068, so the mean of 2,000 draws is within 0.01.
        assert!((mean - 0.75).abs() < 0.01, "{mean}");
        assert!(RatingNoise::parse("normal:2").is_err());
        assert!(RatingNoise::parse("gauss").is_err());
        assert_eq!(RatingNoise::parse(" none "), Ok(RatingNoise::None));
    }

    #[test]
    fn human_model_scales_the_prior_and_sets_kappa_and_rule() {
        let p = TrustParams::new(30.0, 10.0, 2.0, 3.0).unwrap();
        let model = HumanModel {
            kappa: 5.0,
            rule: PerformanceRule::Expected,
            prior_scale: 4.0,
            ..HumanModel::default()
        };
        let h = SimulatedHuman::with_model(p, 0.3, Costs::default(), &model).unwrap();
        assert_eq!(h.params(), TrustParams::new(120.0, 40.0, 2.0, 3.0).unwrap());
        assert_eq!((h.trust().alpha, h.trust().beta), (120.0, 40.0));
        // The snapshot keeps the rule and kappa, and reads back the same human.
        let parts = h.to_parts();
        assert_eq!((parts[7], parts[10]), (5.0, 2.0));
        assert_eq!(SimulatedHuman::from_parts(&parts).unwrap(), h);
        let mut bad = parts;
        bad[10] = 3.0;
        assert_eq!(SimulatedHuman::from_parts(&bad).unwrap_err().field, "rule");
        let zero = HumanModel {
            prior_scale: 0.0,
            ..HumanModel::default()
        };
        let e = SimulatedHuman::with_model(p, 0.3, Costs::default(), &zero).unwrap_err();
        assert_eq!(e.field, "human_model.prior_scale");
    }

    #[test]
    fn mix_seed_separates_streams() {
        assert_ne!(mix_seed(1, &[0, 1]), mix_seed(1, &[1, 0]));
        assert_ne!(mix_seed(1, &[0]), mix_seed(2, &[0]));
        assert_eq!(mix_seed(5, &[3, 4]), mix_seed(5, &[3, 4]));
    }
}
