//! The trust-aware agent and its three strategies (docs/model.md).
//!
//! One [`Agent`] type; the [`Strategy`] decides how it uses the human's health weight:
//!
//! | strategy | `w^hat_h` (performance, trust, behavior) | `w^r_h` (optimized) |
//! |---|---|---|
//! | non-learner | its own `w^r_h` | fixed |
//! | non-adaptive learner | posterior mean of the IRL belief | fixed |
//! | adaptive learner | posterior mean of the IRL belief | `:= w^hat_h` at every site |
//!
//! At each site the agent [`recommend`](Agent::recommend)s from the drone reading, then
//! [`observe`](Agent::observe)s what the human did, the ground truth and (optionally) the trust
//! rating: it updates the IRL belief with the trust it estimated at that site, judges its own
//! performance with the updated `w^hat_h`, counts the success or failure, and refits `theta` by
//! maximum likelihood to every rating so far (warm-started from the previous fit).

use crate::error::{FieldError, check_range};
use crate::estimate::{FitBounds, FitOptions, FitReport, Fitter, RatingObservation};
use crate::human::BehaviorModel;
use crate::irl::HealthWeightBelief;
use crate::planner::{PlanInput, Planner};
use crate::reward::{Action, Costs, PerformanceRule, performance};
use crate::threat::{SensorParams, ThreatBelief};
use crate::trust::{TrustParams, TrustState};
use serde::{Deserialize, Serialize};

/// How the agent treats the human's health weight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "kebab-case")]
pub enum Strategy {
    /// Assumes the human's weights equal its own.
    NonLearner,
    /// Learns `w^hat_h` but optimizes its own fixed weight.
    NonAdaptive,
    /// Learns `w^hat_h` and adopts it as its own.
    Adaptive,
}

impl Strategy {
    /// All three, in the order the paper lists them.
    pub const ALL: [Strategy; 3] = [
        Strategy::NonLearner,
        Strategy::NonAdaptive,
        Strategy::Adaptive,
    ];

    /// The name used in configs, CSV and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::NonLearner => "non-learner",
            Strategy::NonAdaptive => "non-adaptive",
            Strategy::Adaptive => "adaptive",
        }
    }

    /// The paper's name for it, as the pages show it.
    ///
    /// ```
    /// use trustaware::strategy::Strategy;
    /// assert_eq!(Strategy::NonAdaptive.label(), "non-adaptive learner");
    /// ```
    pub fn label(self) -> &'static str {
        match self {
            Strategy::NonLearner => "non-learner",
            Strategy::NonAdaptive => "non-adaptive learner",
            Strategy::Adaptive => "adaptive learner",
        }
    }

    /// Parses [`Strategy::name`].
    pub fn from_name(name: &str) -> Option<Strategy> {
        Strategy::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Whether the strategy runs the IRL update.
    pub fn learns(self) -> bool {
        !matches!(self, Strategy::NonLearner)
    }
}

/// The `kappa` the agent assumes for the human by default (the reference code's 0.2).
pub const DEFAULT_KAPPA: f64 = 0.2;
/// The discount `gamma` by default (the reference code's 0.9).
pub const DEFAULT_DISCOUNT: f64 = 0.9;

fn default_kappa() -> f64 {
    DEFAULT_KAPPA
}
fn default_discount() -> f64 {
    DEFAULT_DISCOUNT
}
fn default_grid_step() -> f64 {
    0.05
}
fn default_initial_trust() -> TrustParams {
    // The means of the 45 fitted participants (crate/data), rounded: a neutral first guess.
    TrustParams::new_unchecked(60.0, 37.0, 13.0, 18.0)
}

/// Everything that configures an agent. Every field but `strategy`, `num_sites`,
/// `robot_health_weight` and `threat_prior` has the reference code's default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct AgentConfig {
    /// Which strategy.
    pub strategy: Strategy,
    /// `M`: sites in the mission.
    pub num_sites: usize,
    /// `w^r_h`: the agent's own health weight (the start value for the adaptive learner).
    pub robot_health_weight: f64,
    /// `d`: the threat probability the planner assumes at sites not yet scanned.
    pub threat_prior: f64,
    /// The `kappa` the agent assumes for the human (default 0.2).
    #[serde(default = "default_kappa")]
    pub kappa: f64,
    /// `gamma` (default 0.9).
    #[serde(default = "default_discount")]
    pub discount: f64,
    /// `H` and `C` in reward units (default 10 and 10).
    #[serde(default)]
    pub costs: Costs,
    /// Step of the IRL grid over `[0, 1]` (default 0.05: 21 points).
    #[serde(default = "default_grid_step")]
    pub grid_step: f64,
    /// Prior weights on the grid (default uniform).
    #[serde(default)]
    pub health_weight_prior: Option<Vec<f64>>,
    /// The agent's guess of `theta` before any rating.
    #[serde(default = "default_initial_trust")]
    pub initial_trust: TrustParams,
    /// Box for the trust fit.
    #[serde(default)]
    pub fit_bounds: FitBounds,
    /// Stopping rules for the trust fit.
    #[serde(default)]
    pub fit_options: FitOptions,
    /// How performance is judged.
    #[serde(default)]
    pub performance_rule: PerformanceRule,
    /// What the agent takes the drone's reading to mean (default: the reading is the threat
    /// probability, the paper's model). Like `sensor`, not read or written in wasm: the study
    /// module's agents get it from the study.
    #[serde(default)]
    #[cfg_attr(target_arch = "wasm32", serde(skip))]
    pub threat_belief: ThreatBelief,
    /// The drone's reading distributions, for [`ThreatBelief::Posterior`] (default the
    /// paper's). Not read or written in wasm (the study module's agents get theirs from the
    /// study, [`crate::study::StudyMissions::agent_config`]): its (de)serializer would cost the
    /// module some kilobytes.
    #[serde(default)]
    #[cfg_attr(target_arch = "wasm32", serde(skip))]
    pub sensor: SensorParams,
}

impl AgentConfig {
    /// A config with the defaults for everything but the four required fields.
    pub fn new(
        strategy: Strategy,
        num_sites: usize,
        robot_health_weight: f64,
        threat_prior: f64,
    ) -> Self {
        AgentConfig {
            strategy,
            num_sites,
            robot_health_weight,
            threat_prior,
            kappa: default_kappa(),
            discount: default_discount(),
            costs: Costs::default(),
            grid_step: default_grid_step(),
            health_weight_prior: None,
            initial_trust: default_initial_trust(),
            fit_bounds: FitBounds::default(),
            fit_options: FitOptions::default(),
            performance_rule: PerformanceRule::default(),
            threat_belief: ThreatBelief::default(),
            sensor: SensorParams::default(),
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.num_sites == 0 || self.num_sites > 10_000 {
            return Err(FieldError::new(
                "num_sites",
                format!("must be in 1..=10000, got {}", self.num_sites),
            ));
        }
        check_range("robot_health_weight", self.robot_health_weight, 0.0, 1.0)?;
        check_range("threat_prior", self.threat_prior, 0.0, 1.0)?;
        check_range("kappa", self.kappa, 0.0, 1e6)?;
        check_range("discount", self.discount, 0.0, 1.0)?;
        check_range("costs.health", self.costs.health, 0.0, 1e9)?;
        check_range("costs.time", self.costs.time, 0.0, 1e9)?;
        crate::threat::DroneSensor::from_params(self.sensor)
            .map_err(|e| FieldError::new("sensor", e.to_string()))?;
        self.initial_trust
            .validate()
            .map_err(|e| FieldError::new(format!("initial_trust.{}", e.field), e.to_string()))?;
        self.fit_bounds
            .validate()
            .map_err(|e| FieldError::new(format!("fit_bounds.{}", e.field), e.to_string()))?;
        if self.fit_options.max_iterations == 0 {
            return Err(FieldError::new(
                "fit_options.max_iterations",
                "must be at least 1",
            ));
        }
        check_range(
            "fit_options.gradient_tolerance",
            self.fit_options.gradient_tolerance,
            0.0,
            1e6,
        )?;
        HealthWeightBelief::new(self.grid_step, self.health_weight_prior.as_deref()).map_err(
            |e| {
                let field = match e {
                    crate::irl::BeliefError::BadStep { .. } => "grid_step",
                    _ => "health_weight_prior",
                };
                FieldError::new(field, e.to_string())
            },
        )?;
        Ok(())
    }

    /// The threat probability the agent assumes at a site whose drone reads `reading`
    /// ([`AgentConfig::threat_belief`] at the mission's `threat_prior`).
    pub fn threat_probability(&self, reading: f64) -> f64 {
        self.threat_belief
            .threat_probability(reading, self.threat_prior, &self.sensor)
    }

    fn behavior(&self) -> BehaviorModel {
        BehaviorModel {
            kappa: self.kappa,
            costs: self.costs,
        }
    }
}

/// Misuse of the agent's protocol or a bad observation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AgentError {
    /// `recommend` after the last site.
    #[error("the mission is over: all {num_sites} sites are done")]
    MissionOver {
        /// Sites in the mission.
        num_sites: usize,
    },
    /// `observe` without a pending recommendation.
    #[error("no recommendation is pending at site {site}: call recommend first")]
    NothingPending {
        /// The current site.
        site: usize,
    },
    /// `recommend` again at the same site with another reading.
    #[error("site {site} already has a recommendation for reading {pending}, not {reading}")]
    AlreadyRecommended {
        /// The current site.
        site: usize,
        /// The reading of the pending recommendation.
        pending: f64,
        /// The new reading.
        reading: f64,
    },
    /// A reading outside `[0, 1]`.
    #[error("threat reading must be in [0, 1], got {reading}")]
    BadReading {
        /// The offending reading.
        reading: f64,
    },
    /// A rating outside `[0, 1]`.
    #[error("trust rating must be in [0, 1], got {rating}")]
    BadRating {
        /// The offending rating.
        rating: f64,
    },
    /// `rate` while a recommendation is pending.
    #[error("a rating between sites cannot be given while site {site} is pending")]
    RatingWhilePending {
        /// The current site.
        site: usize,
    },
}

/// A recommendation at the current site.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct Recommendation {
    /// 0-based site index.
    pub site: usize,
    /// `a^r`.
    pub recommendation: Action,
    /// `[Q_0(0, 0), Q_0(0, 1)]`.
    pub q: [f64; 2],
    /// The drone reading it was made for.
    pub reading: f64,
    /// The agent's trust estimate (mean) at this site.
    pub trust_estimate: f64,
    /// `w^hat_h` when it planned.
    pub health_weight_estimate: f64,
    /// `w^r_h` it optimized.
    pub robot_health_weight: f64,
}

/// What the human did and what was there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Outcome {
    /// `a^h`.
    pub action: Action,
    /// `D_i`.
    pub threat: bool,
}

/// What [`Agent::observe`] concluded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct Observed {
    /// Whether the human followed the recommendation.
    pub followed: bool,
    /// `P_i` as the agent judged it.
    pub success: bool,
    /// The refit, if a rating came with the observation.
    pub fit: Option<FitReport>,
}

/// Everything the agent believes, for logging.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct Beliefs {
    /// The next site to recommend at (0-based); equals `num_sites` when done.
    pub site: usize,
    /// `theta^hat`.
    pub theta_hat: TrustParams,
    /// `(alpha_i, beta_i)` from `theta^hat` and the counts.
    pub trust: TrustState,
    /// The mean of `trust`.
    pub trust_estimate: f64,
    /// `w^hat_h`.
    pub health_weight_estimate: f64,
    /// The IRL posterior on the grid (unchanged prior for the non-learner).
    pub posterior: Vec<f64>,
    /// `w^r_h` now.
    pub robot_health_weight: f64,
    /// Successes counted.
    pub successes: u32,
    /// Failures counted.
    pub failures: u32,
    /// The last fit, if any rating was received.
    pub fit: Option<FitReport>,
}

/// The trust-aware agent. Serializable as a whole: a snapshot restores it exactly.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Agent {
    config: AgentConfig,
    site: usize,
    belief: HealthWeightBelief,
    robot_health_weight: f64,
    theta: TrustParams,
    fit: Option<FitReport>,
    successes: u32,
    failures: u32,
    ratings: Vec<RatingObservation>,
    pending: Option<Recommendation>,
    #[serde(skip)]
    planner: Planner,
    /// The fit of `ratings`, kept between sites (empty in a restored snapshot until the next
    /// rating rebuilds it).
    #[serde(skip)]
    fitter: Fitter,
}

impl PartialEq for Agent {
    fn eq(&self, other: &Self) -> bool {
        // The planner is a scratch buffer and the fitter a cache of `ratings`, not state.
        self.config == other.config
            && self.site == other.site
            && self.belief == other.belief
            && self.robot_health_weight == other.robot_health_weight
            && self.theta == other.theta
            && self.fit == other.fit
            && self.successes == other.successes
            && self.failures == other.failures
            && self.ratings == other.ratings
            && self.pending == other.pending
    }
}

impl Agent {
    /// A fresh agent at site 0.
    pub fn new(config: AgentConfig) -> Result<Agent, FieldError> {
        config.validate()?;
        let belief =
            HealthWeightBelief::new(config.grid_step, config.health_weight_prior.as_deref())
                .map_err(|e| FieldError::new("grid_step", e.to_string()))?;
        Ok(Agent {
            site: 0,
            belief,
            robot_health_weight: config.robot_health_weight,
            theta: config.fit_bounds.clamp(config.initial_trust),
            fit: None,
            successes: 0,
            failures: 0,
            ratings: Vec::new(),
            pending: None,
            planner: Planner::new(),
            fitter: Fitter::default(),
            config,
        })
    }

    /// Checks a deserialized agent (a snapshot from storage) for internal consistency: a valid
    /// config, a posterior on its grid summing to 1, counts that add up to the site, a
    /// pending recommendation for the current site, `theta` and ratings in range.
    pub fn validate(&self) -> Result<(), FieldError> {
        self.config.validate().map_err(|e| e.within("config"))?;
        let expected = HealthWeightBelief::new(self.config.grid_step, None)
            .map_err(|e| FieldError::new("config.grid_step", e.to_string()))?;
        if self.belief.grid != expected.grid {
            return Err(FieldError::new(
                "belief.grid",
                "does not match config.grid_step",
            ));
        }
        if self.belief.posterior.len() != expected.grid.len()
            || self
                .belief
                .posterior
                .iter()
                .any(|p| !(p.is_finite() && *p >= 0.0))
            || (self.belief.posterior.iter().sum::<f64>() - 1.0).abs() > 1e-9
        {
            return Err(FieldError::new(
                "belief.posterior",
                "must be non-negative, one weight per grid point, summing to 1",
            ));
        }
        if self.site > self.config.num_sites {
            return Err(FieldError::new("site", "is past the last site"));
        }
        if (self.successes + self.failures) as usize != self.site {
            return Err(FieldError::new(
                "successes",
                "successes + failures must equal site",
            ));
        }
        if let Some(p) = &self.pending {
            if p.site != self.site {
                return Err(FieldError::new("pending.site", "must equal site"));
            }
            check_range("pending.reading", p.reading, 0.0, 1.0)?;
            check_range("pending.trust_estimate", p.trust_estimate, 0.0, 1.0)?;
        }
        check_range("robot_health_weight", self.robot_health_weight, 0.0, 1.0)?;
        self.theta
            .validate()
            .map_err(|e| FieldError::new(format!("theta.{}", e.field), e.to_string()))?;
        for (i, r) in self.ratings.iter().enumerate() {
            check_range(&format!("ratings[{i}].rating"), r.rating, 0.0, 1.0)?;
            let whole = |c: f64| c >= 0.0 && c.fract() == 0.0;
            if !(whole(r.successes) && whole(r.failures)) {
                return Err(FieldError::new(
                    format!("ratings[{i}]"),
                    "the agent's counts must be whole numbers, not negative",
                ));
            }
            if r.successes > f64::from(self.successes) || r.failures > f64::from(self.failures) {
                return Err(FieldError::new(
                    format!("ratings[{i}]"),
                    "counts more successes or failures than the agent has seen",
                ));
            }
        }
        Ok(())
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &AgentConfig {
        &self.config
    }

    /// The next site (0-based).
    pub fn site(&self) -> usize {
        self.site
    }

    /// The recommendation awaiting an observation, if any.
    pub fn pending(&self) -> Option<&Recommendation> {
        self.pending.as_ref()
    }

    /// `w^hat_h`: the robot's own weight for the non-learner, the posterior mean otherwise.
    pub fn health_weight_estimate(&self) -> f64 {
        if self.config.strategy.learns() {
            self.belief.mean()
        } else {
            self.robot_health_weight
        }
    }

    /// `(alpha_i, beta_i)` from `theta^hat` and the counts.
    pub fn trust_state(&self) -> TrustState {
        self.theta.state_after(self.successes, self.failures)
    }

    /// A rating given between sites (the pre-mission rating before site 0), in `[0, 1]`.
    /// It joins the ratings the fit uses, with the counts so far.
    pub fn rate(&mut self, rating: f64) -> Result<FitReport, AgentError> {
        if let Some(p) = &self.pending {
            return Err(AgentError::RatingWhilePending { site: p.site });
        }
        check_rating(rating)?;
        Ok(self.add_rating(rating))
    }

    /// The recommendation at the current site for drone reading `reading`.
    ///
    /// Asking again with the same reading returns the pending recommendation (a reloaded page
    /// can ask twice); another reading is an error.
    pub fn recommend(&mut self, reading: f64) -> Result<Recommendation, AgentError> {
        if !(reading.is_finite() && (0.0..=1.0).contains(&reading)) {
            return Err(AgentError::BadReading { reading });
        }
        if let Some(p) = &self.pending {
            return if p.reading == reading {
                Ok(p.clone())
            } else {
                Err(AgentError::AlreadyRecommended {
                    site: self.site,
                    pending: p.reading,
                    reading,
                })
            };
        }
        if self.site >= self.config.num_sites {
            return Err(AgentError::MissionOver {
                num_sites: self.config.num_sites,
            });
        }
        let health_weight_estimate = self.health_weight_estimate();
        if self.config.strategy == Strategy::Adaptive {
            self.robot_health_weight = health_weight_estimate;
        }
        let trust = self.trust_state();
        let plan = self.planner.plan(&PlanInput {
            trust,
            v_s: self.theta.v_s,
            v_f: self.theta.v_f,
            horizon: self.config.num_sites - self.site,
            reading: self.config.threat_probability(reading),
            threat_prior: self.config.threat_prior,
            robot_health_weight: self.robot_health_weight,
            human_health_weight: health_weight_estimate,
            behavior: self.config.behavior(),
            discount: self.config.discount,
            rule: self.config.performance_rule,
        });
        let rec = Recommendation {
            site: self.site,
            recommendation: plan.recommendation,
            q: plan.q,
            reading,
            trust_estimate: trust.mean(),
            health_weight_estimate,
            robot_health_weight: self.robot_health_weight,
        };
        self.pending = Some(rec.clone());
        Ok(rec)
    }

    /// Learns from the outcome of the pending site and moves to the next one.
    ///
    /// `rating`, in `[0, 1]`, is the trust rating the human gave after this site. Nothing
    /// changes if the call fails.
    pub fn observe(
        &mut self,
        outcome: Outcome,
        rating: Option<f64>,
    ) -> Result<Observed, AgentError> {
        let Some(pending) = self.pending.clone() else {
            return Err(AgentError::NothingPending { site: self.site });
        };
        if let Some(r) = rating {
            check_rating(r)?;
        }
        let followed = outcome.action == pending.recommendation;
        let threat_probability = self.config.threat_probability(pending.reading);
        if self.config.strategy.learns() {
            self.belief.update(
                followed,
                pending.recommendation,
                pending.trust_estimate,
                threat_probability,
                &self.config.behavior(),
            );
        }
        let success = performance(
            self.config.performance_rule,
            pending.recommendation,
            outcome.threat,
            threat_probability,
            self.health_weight_estimate(),
            self.config.costs,
        );
        if success {
            self.successes += 1;
        } else {
            self.failures += 1;
        }
        self.pending = None;
        self.site += 1;
        let fit = rating.map(|r| self.add_rating(r));
        Ok(Observed {
            followed,
            success,
            fit,
        })
    }

    fn add_rating(&mut self, rating: f64) -> FitReport {
        if self.fitter.len() != self.ratings.len() {
            self.fitter = Fitter::new(&self.ratings);
        }
        let rating = RatingObservation::new(rating, self.successes, self.failures);
        self.ratings.push(rating);
        self.fitter.push(&rating);
        let report = self.fitter.fit(
            self.theta,
            &self.config.fit_bounds,
            &self.config.fit_options,
        );
        self.theta = report.theta;
        self.fit = Some(report);
        report
    }

    /// Everything it believes now.
    pub fn beliefs(&self) -> Beliefs {
        let trust = self.trust_state();
        Beliefs {
            site: self.site,
            theta_hat: self.theta,
            trust,
            trust_estimate: trust.mean(),
            health_weight_estimate: self.health_weight_estimate(),
            posterior: self.belief.posterior.clone(),
            robot_health_weight: self.robot_health_weight,
            successes: self.successes,
            failures: self.failures,
            fit: self.fit,
        }
    }

    /// The ratings the fit uses (clipped), in order.
    pub fn ratings(&self) -> &[RatingObservation] {
        &self.ratings
    }
}

fn check_rating(rating: f64) -> Result<(), AgentError> {
    if rating.is_finite() && (0.0..=1.0).contains(&rating) {
        Ok(())
    } else {
        Err(AgentError::BadRating { rating })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agent(strategy: Strategy) -> Agent {
        Agent::new(AgentConfig::new(strategy, 5, 0.3, 0.7)).unwrap()
    }

    #[test]
    fn protocol_errors_change_nothing() {
        let mut a = agent(Strategy::Adaptive);
        let before = a.clone();
        let outcome = Outcome {
            action: Action::Use,
            threat: true,
        };
        assert_eq!(
            a.observe(outcome, None),
            Err(AgentError::NothingPending { site: 0 })
        );
        assert!(matches!(
            a.recommend(1.5),
            Err(AgentError::BadReading { .. })
        ));
        assert_eq!(a, before);
        a.recommend(0.8).unwrap();
        let pending = a.clone();
        assert!(matches!(
            a.observe(outcome, Some(1.2)),
            Err(AgentError::BadRating { .. })
        ));
        assert!(matches!(
            a.rate(0.5),
            Err(AgentError::RatingWhilePending { .. })
        ));
        assert!(matches!(
            a.recommend(0.3),
            Err(AgentError::AlreadyRecommended { .. })
        ));
        assert_eq!(a, pending);
        assert_eq!(a.recommend(0.8).unwrap().site, 0);
    }

    #[test]
    fn restored_state_is_checked() {
        let mut a = agent(Strategy::Adaptive);
        a.rate(0.5).unwrap();
        a.recommend(0.8).unwrap();
        a.observe(
            Outcome {
                action: Action::Use,
                threat: true,
            },
            Some(0.6),
        )
        .unwrap();
        assert!(a.validate().is_ok());
        let mut bad = a.clone();
        bad.successes += 1;
        assert_eq!(bad.validate().unwrap_err().field, "successes");
        let mut bad = a.clone();
        bad.belief.posterior.pop();
        assert_eq!(bad.validate().unwrap_err().field, "belief.posterior");
        let mut bad = a.clone();
        bad.ratings[1].failures = 5.0;
        assert_eq!(bad.validate().unwrap_err().field, "ratings[1]");
        let mut bad = a.clone();
        bad.ratings[0].successes = 0.5;
        assert!(bad.validate().unwrap_err().message().contains("whole"));
        let mut bad = a.clone();
        bad.config.kappa = f64::NAN;
        assert_eq!(bad.validate().unwrap_err().field, "config.kappa");
    }

    #[test]
    fn mission_over_after_last_site() {
        let mut a = agent(Strategy::NonLearner);
        for _ in 0..5 {
            a.recommend(0.5).unwrap();
            a.observe(
                Outcome {
                    action: Action::NotUse,
                    threat: false,
                },
                Some(0.6),
            )
            .unwrap();
        }
        assert_eq!(
            a.recommend(0.5),
            Err(AgentError::MissionOver { num_sites: 5 })
        );
    }

    #[test]
    fn non_learner_keeps_its_weight_and_prior() {
        let mut a = agent(Strategy::NonLearner);
        let prior = a.beliefs().posterior;
        a.recommend(0.9).unwrap();
        a.observe(
            Outcome {
                action: Action::Use,
                threat: true,
            },
            Some(0.7),
        )
        .unwrap();
        assert_eq!(a.health_weight_estimate(), 0.3);
        assert_eq!(a.beliefs().posterior, prior);
    }

    #[test]
    fn adaptive_adopts_estimate_non_adaptive_does_not() {
        for strategy in [Strategy::Adaptive, Strategy::NonAdaptive] {
            let mut a = agent(strategy);
            for _ in 0..3 {
                a.recommend(0.9).unwrap();
                a.observe(
                    Outcome {
                        action: Action::Use,
                        threat: true,
                    },
                    Some(0.7),
                )
                .unwrap();
            }
            let r = a.recommend(0.9).unwrap();
            assert!(
                r.health_weight_estimate > 0.5,
                "learned a risk-averse human"
            );
            match strategy {
                Strategy::Adaptive => assert_eq!(r.robot_health_weight, r.health_weight_estimate),
                _ => assert_eq!(r.robot_health_weight, 0.3),
            }
        }
    }

    #[test]
    fn config_errors_name_the_field() {
        let mut c = AgentConfig::new(Strategy::Adaptive, 40, 0.5, 0.7);
        c.kappa = -1.0;
        assert_eq!(Agent::new(c.clone()).unwrap_err().field, "kappa");
        c.kappa = 0.2;
        c.grid_step = 0.3;
        assert_eq!(Agent::new(c.clone()).unwrap_err().field, "grid_step");
        c.grid_step = 0.05;
        c.fit_bounds.beta0 = [5.0, 1.0];
        assert_eq!(Agent::new(c.clone()).unwrap_err().field, "fit_bounds.beta0");
        c.fit_bounds = FitBounds::default();
        c.num_sites = 0;
        assert_eq!(Agent::new(c).unwrap_err().field, "num_sites");
    }

    #[test]
    fn strategy_names_round_trip() {
        for s in Strategy::ALL {
            assert_eq!(Strategy::from_name(s.name()), Some(s));
        }
        assert_eq!(Strategy::from_name("learner"), None);
    }
}
