//! Each participant's trust parameters `(alpha0, beta0, ws, wf)` fitted from the trust ratings
//! of their missions, by the agent's own maximum-likelihood fit ([`crate::estimate::fit`]);
//! `trustaware fit` runs it on a study's export (docs/analysis.md, "Fitting participants'
//! trust parameters").
//!
//! The observations of one mission are what the agent's fit would be given, in its order: the
//! pre-mission rating with no outcome seen yet, then after each site its rating, with the
//! successes and failures counted over the sites so far. A site's outcome is a success or a
//! failure as the person judges it, by the model's rule ([`crate::reward::performance`]) with
//! the recommendation, the threat and the reading the person saw and the health weight the
//! person reported for that mission (the preference slider), with the study's decision costs
//! ([`crate::study::StudyMissions::decision_costs`], the ones the agent assumes). That is how a simulated participant judges
//! (crate::sim), so a population fitted here behaves, when simulated, as its ratings say.
//! Counts start from zero in every mission, as the agent's do.

use crate::estimate::{FitBounds, FitOptions, FitReport, RatingObservation, fit, standard_errors};
use crate::mission::MissionConfig;
use crate::record::TrialRecord;
use crate::reward::{Costs, PerformanceRule, performance};
use crate::strategy::{AgentConfig, Strategy};
use crate::study::{MissionSlot, StudyMissions};
use crate::trust::TrustParams;
use serde::Serialize;

/// A fit needs more ratings than the four parameters it estimates.
pub const MIN_RATINGS: usize = 5;

/// The parameter names, in the order of the arrays here and of the population file's fields.
pub const PARAMETERS: [&str; 4] = ["alpha0", "beta0", "ws", "wf"];

/// How outcomes are judged and how the fit is run.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSettings {
    /// The performance rule.
    pub rule: PerformanceRule,
    /// The costs the person judges outcomes with.
    pub costs: Costs,
    /// Where the fit starts (the agent's `initial_trust`).
    pub start: TrustParams,
    /// The fit's box.
    pub bounds: FitBounds,
    /// Its stopping rules.
    pub options: FitOptions,
}

impl Default for FitSettings {
    /// The user study's defaults: the mission's health loss and robot time (5 and 15) as the
    /// person's costs, and the agent's default rule, start, box and stopping rules.
    fn default() -> Self {
        let mission = MissionConfig::default();
        FitSettings::with_costs(
            &AgentConfig::new(Strategy::NonLearner, 1, 0.5, 0.5),
            Costs {
                health: mission.health_loss,
                time: mission.rarv_time_s,
            },
        )
    }
}

impl FitSettings {
    /// The settings of a study's config: its agent's rule, start, box and stopping rules, and
    /// the person's costs from its mission.
    pub fn from_study(study: &StudyMissions) -> Self {
        let agent = study.agent_config(MissionSlot::Position(0), Strategy::NonLearner);
        FitSettings::with_costs(&agent, study.decision_costs())
    }

    fn with_costs(agent: &AgentConfig, costs: Costs) -> Self {
        FitSettings {
            rule: agent.performance_rule,
            costs,
            start: agent.initial_trust,
            bounds: agent.fit_bounds,
            options: agent.fit_options,
        }
    }
}

/// Why a mission's or a participant's ratings were not fitted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NotFitted {
    /// The mission has no reported preference to judge its outcomes with.
    #[error("no reported preference (mission_summary) to judge the outcomes with")]
    NoPreference,
    /// A site between the first and the last has no trial: the counts after it are unknown.
    #[error("site {site} has no trial record, so the outcomes counted after it are unknown")]
    MissingSite {
        /// The first site missing.
        site: u32,
    },
    /// Fewer than [`MIN_RATINGS`] ratings.
    #[error("{ratings} trust ratings; the fit needs at least {MIN_RATINGS}")]
    TooFewRatings {
        /// How many there are.
        ratings: usize,
    },
    /// The observed information is singular: the ratings cannot tell the parameters apart.
    #[error(
        "the ratings cannot tell the parameters apart (singular observed information; \
         {successes} successes and {failures} failures seen)"
    )]
    NotIdentifiable {
        /// Successes seen before the last rating of each mission, summed.
        successes: u32,
        /// Failures likewise.
        failures: u32,
    },
    /// The optimizer stopped at its iteration limit.
    #[error("the fit did not converge in {iterations} iterations (gradient norm {gradient_norm})")]
    NotConverged {
        /// Iterations taken.
        iterations: u32,
        /// The projected gradient's norm where it stopped.
        gradient_norm: f64,
    },
}

/// One mission's ratings as the fit's observations.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionRatings {
    /// In the agent's order, clipped as the agent clips them.
    pub ratings: Vec<RatingObservation>,
    /// Successes over the mission's sites.
    pub successes: u32,
    /// Failures over them.
    pub failures: u32,
}

/// The observations of one mission: `trials` (one per site, any order), the pre-mission
/// rating if one was given, and the health weight the person reported for the mission.
pub fn mission_ratings(
    trials: &[&TrialRecord],
    initial_rating: Option<f64>,
    reported_health_weight: Option<f64>,
    settings: &FitSettings,
) -> Result<MissionRatings, NotFitted> {
    let weight = reported_health_weight.ok_or(NotFitted::NoPreference)?;
    let mut by_site: Vec<&TrialRecord> = trials.to_vec();
    by_site.sort_by_key(|t| t.site);
    if let Some(site) = (0..)
        .zip(&by_site)
        .find(|(i, t)| t.site != *i)
        .map(|(i, _)| i)
    {
        return Err(NotFitted::MissingSite { site });
    }
    let mut out = MissionRatings {
        ratings: initial_rating
            .map(|r| RatingObservation::new(r, 0, 0))
            .into_iter()
            .collect(),
        successes: 0,
        failures: 0,
    };
    for t in by_site {
        let success = performance(
            settings.rule,
            t.recommendation,
            t.threat,
            t.reading,
            weight,
            settings.costs,
        );
        if success {
            out.successes += 1;
        } else {
            out.failures += 1;
        }
        if let Some(r) = t.trust_rating {
            out.ratings
                .push(RatingObservation::new(r, out.successes, out.failures));
        }
    }
    Ok(out)
}

/// A participant's fitted parameters and how the fit went.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParticipantFit {
    /// `theta^hat`.
    pub params: TrustParams,
    /// Standard errors ([`standard_errors`]): `None` for a parameter on a bound.
    pub standard_errors: [Option<f64>; 4],
    /// The parameters on a bound of the box, by name.
    pub at_bound: Vec<&'static str>,
    /// Ratings fitted.
    pub ratings: usize,
    /// Successes over the missions fitted.
    pub successes: u32,
    /// Failures over them.
    pub failures: u32,
    /// The fit itself: likelihood, iterations, gradient norm, convergence.
    pub report: FitReport,
}

/// Fits the ratings of one or more missions (their counts each starting from zero).
pub fn fit_missions(
    missions: &[MissionRatings],
    settings: &FitSettings,
) -> Result<ParticipantFit, NotFitted> {
    let ratings: Vec<RatingObservation> = missions
        .iter()
        .flat_map(|m| m.ratings.iter().copied())
        .collect();
    if ratings.len() < MIN_RATINGS {
        return Err(NotFitted::TooFewRatings {
            ratings: ratings.len(),
        });
    }
    let report = fit(
        &ratings,
        settings.start,
        &settings.bounds,
        &settings.options,
    );
    if !report.converged {
        return Err(NotFitted::NotConverged {
            iterations: report.iterations,
            gradient_norm: report.gradient_norm,
        });
    }
    let theta = report.theta;
    let x = [theta.alpha0, theta.beta0, theta.v_s, theta.v_f];
    let b = settings.bounds;
    let at_bound: Vec<&'static str> = [b.alpha0, b.beta0, b.ws, b.wf]
        .iter()
        .zip(x)
        .zip(PARAMETERS)
        .filter(|((bound, v), _)| *v <= bound[0] || *v >= bound[1])
        .map(|(_, name)| name)
        .collect();
    let se = standard_errors(&theta, &ratings, &settings.bounds);
    let successes = missions.iter().map(|m| m.successes).sum();
    let failures = missions.iter().map(|m| m.failures).sum();
    if at_bound.len() < 4 && se.iter().all(Option::is_none) {
        return Err(NotFitted::NotIdentifiable {
            successes,
            failures,
        });
    }
    Ok(ParticipantFit {
        params: theta,
        standard_errors: se,
        at_bound,
        ratings: ratings.len(),
        successes,
        failures,
        report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reward::Action;

    /// A trial at `site`: only the fields the counts read matter, the rest are placeholders.
    fn trial(site: u32, recommendation: Action, threat: bool, rating: Option<f64>) -> TrialRecord {
        let placeholder = serde_json::json!({
            "mission": 0, "strategy": "non-learner", "site": site, "reading": 0.5,
            "threat": threat, "recommendation": recommendation, "action": recommendation,
            "followed": true, "health_before": 100, "health_after": 100, "time_before_s": 0,
            "time_after_s": 0, "trust_rating": rating,
            "agent": {"trust_estimate": 0.5, "theta_hat": {"alpha0": 1, "beta0": 1, "ws": 1,
                      "wf": 1}, "health_weight_estimate": 0.5, "posterior": [1],
                      "robot_health_weight": 0.5, "q": [0, 0]},
        });
        serde_json::from_value(placeholder).unwrap()
    }

    /// Hand-solved counts: with the person's costs (5, 15) a robot recommended at a threat is a
    /// success iff `5 w >= 15 (1 - w)`, i.e. `w >= 0.75`; not using it without a threat always
    /// is; using it without a threat never is (15 (1 - w) > 0 for w < 1).
    #[test]
    fn counts_follow_the_persons_weight() {
        let ts = [
            trial(2, Action::Use, false, Some(0.3)),
            trial(0, Action::Use, true, Some(1.0)),
            trial(1, Action::NotUse, false, None),
        ];
        let refs: Vec<&TrialRecord> = ts.iter().collect();
        let s = FitSettings::default();
        let high = mission_ratings(&refs, Some(0.6), Some(0.8), &s).unwrap();
        assert_eq!(
            high.ratings,
            vec![
                RatingObservation::new(0.6, 0, 0),
                RatingObservation::new(0.99, 1, 0),
                RatingObservation::new(0.3, 2, 1),
            ]
        );
        let low = mission_ratings(&refs, None, Some(0.7), &s).unwrap();
        assert_eq!((low.successes, low.failures), (1, 2));
        assert_eq!(low.ratings[0], RatingObservation::new(0.99, 0, 1));
        assert_eq!(
            mission_ratings(&refs, None, None, &s),
            Err(NotFitted::NoPreference)
        );
        let gap = [&ts[0], &ts[1]];
        assert_eq!(
            mission_ratings(&gap, None, Some(0.7), &s),
            Err(NotFitted::MissingSite { site: 1 })
        );
    }

    #[test]
    fn too_few_or_uninformative_ratings_are_not_fitted() {
        let s = FitSettings::default();
        let m = |ratings: Vec<RatingObservation>| MissionRatings {
            successes: ratings.last().map_or(0, |r| r.successes),
            failures: ratings.last().map_or(0, |r| r.failures),
            ratings,
        };
        let four = m((0..4).map(|k| RatingObservation::new(0.5, k, 0)).collect());
        assert_eq!(
            fit_missions(&[four], &s).unwrap_err(),
            NotFitted::TooFewRatings { ratings: 4 }
        );
        // Successes only: `wf` never enters the likelihood, so the information is singular.
        let wiggly = [0.5, 0.6, 0.55, 0.7, 0.65, 0.8, 0.75];
        let only = m((0..7)
            .map(|k| RatingObservation::new(wiggly[k as usize], k, 0))
            .collect());
        assert!(matches!(
            fit_missions(&[only], &s).unwrap_err(),
            NotFitted::NotIdentifiable { failures: 0, .. }
        ));
    }
}
