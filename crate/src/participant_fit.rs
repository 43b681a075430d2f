//! Each participant's trust parameters `(alpha0, beta0, ws, wf)` fitted from the trust ratings
//! of their missions, by the agent's own maximum-likelihood fit ([`crate::estimate::fit`]);
//! `trustaware fit` runs it on a study's export (docs/analysis.md, "Fitting participants'
//! trust parameters").
//!
//! The observations of one mission are what the agent's fit would be given, in its order: the
//! pre-mission rating with no outcome seen yet, then after each site its rating, with the
//! successes and failures counted over the sites so far. A site's outcome is a success or a
//! failure as the person judges it, by the model's rule ([`crate::reward::performance`]) with
//! the recommendation, the threat and the reading the person saw, the study's decision costs
//! ([`crate::study::StudyMissions::decision_costs`]) and the person's health weight.
//! Counts start from zero in every mission, as the agent's do, unless the person is taken to
//! carry trust between missions ([`FitSettings::trust_memory`]): a mission after the first then
//! starts from that fraction of the counts the one before ended with
//! ([`crate::trust::TrustParams::carried`], in counts), as the simulated people do.
//!
//! **The weight is not known, only reported.** The person judges with their own weight; what
//! the export holds is the preference they reported before each mission, which may differ from
//! it by up to the preference noise (and half a slider step of rounding). So the weight is only
//! known to lie in a range ([`weight_range`]), and a site whose outcome changes inside that
//! range (a threat site when the range straddles the break-even weight) is a success for some
//! weights in it and a failure for others. [`fit_participant`] therefore cuts the range where
//! the outcomes change, fits the ratings under each piece's outcomes, and keeps the piece the
//! ratings make likeliest (its prior, the piece's share of the range, times its maximized
//! likelihood): the weight's side of each break-even is estimated with `theta`. Judging every
//! outcome by the reported preference instead (what this module did before) is confidently
//! wrong for people whose reports straddle a break-even: their ratings are fitted to outcomes
//! they did not see. The standard errors are conditional on the outcomes kept; when the ratings
//! cannot tell the pieces apart (the one kept has a posterior probability below
//! [`CLEAR_POSTERIOR`]) the fit is flagged ([`FitFlag`]).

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
    /// How far (half-width, 0-1 scale) the preference a person reports may lie from the
    /// weight they judge outcomes with, besides the slider's rounding
    /// ([`PREFERENCE_ROUNDING`]): the pilot's and the page's simulated participants'
    /// [`crate::sim::PREFERENCE_NOISE`] by default.
    pub preference_noise: f64,
    /// The fraction of a mission's counts the person carries into the next mission
    /// ([`crate::trust::TrustParams::carried`]); [`crate::sim::TRUST_MEMORY`] by default.
    pub trust_memory: f64,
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
            preference_noise: crate::sim::PREFERENCE_NOISE,
            trust_memory: crate::sim::TRUST_MEMORY,
        }
    }
}

/// Half a step of the preference slider, whose positions are hundredths: how far a reported
/// preference is from the value the person set by rounding alone.
pub const PREFERENCE_ROUNDING: f64 = 0.005;

/// A fit of fewer successes or failures than this is flagged ([`FitFlag::FewOutcomes`]): the
/// gain of the rarer kind rests on a handful of events, and the standard errors, which assume
/// many, are too small for it (seen in the pilot recovery tests: a person of 1 failure in 120
/// sites, estimates 6 standard errors off).
pub const MIN_OUTCOMES: u32 = 3;

/// A fit whose kept outcomes have a posterior probability below this is flagged
/// ([`FitFlag::AmbiguousOutcomes`]).
pub const CLEAR_POSTERIOR: f64 = 0.95;

/// How many equal cells [`fit_participant`] cuts a weight range into to find where the
/// outcomes change (outcomes are a step function of the weight; a piece's prior is its share
/// of the cells, so it is known to 1/400 of the range).
pub const RANGE_CELLS: usize = 400;

/// Where a person's health weight lies, given the preferences they reported.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WeightRange {
    /// The lowest weight the reports allow.
    pub low: f64,
    /// The highest.
    pub high: f64,
    /// False when the reports differ by more than the noise allows (no one weight lies within
    /// the noise of them all): the range is then from the lowest report's low end to the
    /// highest's high end.
    pub consistent: bool,
}

/// The range of weights within `noise` (plus [`PREFERENCE_ROUNDING`]) of every report, cut to
/// `[0, 1]`; `None` without reports.
///
/// ```
/// use trustaware::participant_fit::weight_range;
/// let r = weight_range(&[0.48, 0.51, 0.44], 0.05).unwrap();
/// assert!((r.low - 0.455).abs() < 1e-12 && (r.high - 0.495).abs() < 1e-12 && r.consistent);
/// let apart = weight_range(&[0.2, 0.7], 0.05).unwrap();
/// assert!(!apart.consistent && (apart.low - 0.145).abs() < 1e-12);
/// assert_eq!(weight_range(&[1.0], 0.05).unwrap().high, 1.0);
/// ```
pub fn weight_range(reports: &[f64], noise: f64) -> Option<WeightRange> {
    let half = noise + PREFERENCE_ROUNDING;
    let min = reports.iter().copied().reduce(f64::min)?;
    let max = reports.iter().copied().reduce(f64::max)?;
    let (low, high) = ((max - half).max(0.0), (min + half).min(1.0));
    Some(if low <= high {
        WeightRange {
            low,
            high,
            consistent: true,
        }
    } else {
        WeightRange {
            low: (min - half).max(0.0),
            high: (max + half).min(1.0),
            consistent: false,
        }
    })
}

/// One mission of a participant, as [`fit_participant`] reads it.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionObservation<'a> {
    /// Its position in the session (0-2): what it carries over from is the mission before.
    pub position: u32,
    /// Its trials, one per site, any order.
    pub trials: Vec<&'a TrialRecord>,
    /// The pre-mission rating, if one was given.
    pub initial_rating: Option<f64>,
}

/// Why a fit should not be taken at its word.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "flag", rename_all = "snake_case")]
pub enum FitFlag {
    /// The reports leave the weight on either side of a break-even, and the ratings do not
    /// tell which: the outcomes kept have a posterior probability below [`CLEAR_POSTERIOR`].
    AmbiguousOutcomes {
        /// The weight range.
        range: WeightRange,
        /// Sites whose outcome changes inside the range.
        sites: u32,
        /// The kept outcomes' posterior probability.
        posterior: f64,
    },
    /// The reports differ by more than the noise allows.
    ReportsDisagree {
        /// The range taken.
        range: WeightRange,
    },
    /// Parameters on a bound of the box: no standard error, and the estimate may lie beyond.
    OnBound {
        /// Their names.
        parameters: Vec<&'static str>,
    },
    /// The person carries trust between missions, but a mission before one fitted is not in
    /// the fit: what it left behind is unknown and counted as nothing.
    CarryUnknown {
        /// The positions (0-2) of the missions missing before a fitted one.
        missions: Vec<u32>,
    },
    /// Fewer than [`MIN_OUTCOMES`] successes or failures over the missions fitted.
    FewOutcomes {
        /// `ws` (few successes) or `wf` (few failures): the gain that rests on them.
        parameter: &'static str,
        /// How many there were.
        count: u32,
    },
    /// A standard error larger than its estimate: the ratings hardly tell the parameter.
    WeaklyIdentified {
        /// Its name.
        parameter: &'static str,
        /// The estimate.
        estimate: f64,
        /// Its standard error.
        standard_error: f64,
    },
}

impl FitFlag {
    /// The reason in words, for the fit's output.
    pub fn reason(&self) -> String {
        match self {
            FitFlag::AmbiguousOutcomes {
                range,
                sites,
                posterior,
            } => format!(
                "the reported preferences put the health weight in [{:.3}, {:.3}], across which \
                 {sites} sites' outcomes change; the ratings favour the outcomes fitted with \
                 posterior probability {posterior:.2} only (below {CLEAR_POSTERIOR}), and the \
                 standard errors leave that uncertainty out",
                range.low, range.high
            ),
            FitFlag::ReportsDisagree { range } => format!(
                "the reported preferences differ by more than the preference noise allows; the \
                 health weight is taken anywhere in [{:.3}, {:.3}]",
                range.low, range.high
            ),
            FitFlag::OnBound { parameters } => format!(
                "{} on a bound of the fit's box: no standard error, and the estimate may lie \
                 beyond it",
                parameters.join(", ")
            ),
            FitFlag::CarryUnknown { missions } => format!(
                "the person is taken to carry trust between missions, but mission(s) {} before \
                 a fitted one are not in the fit: the trust carried from them is unknown and \
                 counted as none, so alpha0 and beta0 also hold what was carried",
                missions
                    .iter()
                    .map(u32::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            FitFlag::FewOutcomes { parameter, count } => format!(
                "{parameter} rests on {count} {} (fewer than {MIN_OUTCOMES}): its estimate and \
                 the standard errors, which assume many, are not to be trusted",
                if *parameter == "ws" {
                    "successes"
                } else {
                    "failures"
                }
            ),
            FitFlag::WeaklyIdentified {
                parameter,
                estimate,
                standard_error,
            } => format!(
                "{parameter}'s standard error ({standard_error:.3}) exceeds its estimate \
                 ({estimate:.3}): the ratings hardly tell it"
            ),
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
    /// Its position in the session (0-2).
    pub position: u32,
    /// In the agent's order, clipped as the agent clips them; the counts are the mission's
    /// own, from zero (what is carried from the missions before is added by the fit).
    pub ratings: Vec<RatingObservation>,
    /// Successes over the mission's sites.
    pub successes: u32,
    /// Failures over them.
    pub failures: u32,
}

/// The observations of one mission: `trials` (one per site, any order), the pre-mission
/// rating if one was given, and the health weight the person reported for the mission.
pub fn mission_ratings(
    position: u32,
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
        position,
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
    /// The weight the outcomes were judged by, when [`fit_participant`] chose it.
    pub judged: Option<JudgedWeight>,
    /// Why the fit should not be taken at its word; empty if nothing was found.
    pub flags: Vec<FitFlag>,
}

/// The weights whose outcomes a fit kept: a piece of the reports' [`WeightRange`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JudgedWeight {
    /// The range the reports allow.
    pub range: WeightRange,
    /// The piece of it whose outcomes the fit kept, `[low, high]`.
    pub kept: [f64; 2],
    /// How many pieces with different outcomes the range has.
    pub pieces: usize,
    /// The kept piece's posterior probability (its prior share of the range times its
    /// maximized likelihood, over the same for every piece fitted).
    pub posterior: f64,
}

/// Fits one participant's missions, the outcomes judged by weights in `range` (the reports'
/// [`weight_range`]): the piece of the range whose outcomes the ratings make likeliest is
/// kept (the module's documentation), and the fit flagged when that choice, the reports or
/// the estimate are not clear.
pub fn fit_participant(
    missions: &[MissionObservation],
    range: WeightRange,
    settings: &FitSettings,
) -> Result<ParticipantFit, NotFitted> {
    let ratings_at = |w: f64| -> Result<Vec<MissionRatings>, NotFitted> {
        missions
            .iter()
            .map(|m| mission_ratings(m.position, &m.trials, m.initial_rating, Some(w), settings))
            .collect()
    };
    // The pieces: consecutive cells with the same observations, each with its cells' weights.
    let cells = if range.high > range.low {
        RANGE_CELLS
    } else {
        1
    };
    let width = (range.high - range.low) / cells as f64;
    let mut pieces: Vec<(Vec<MissionRatings>, [f64; 2], usize)> = Vec::new();
    for i in 0..cells {
        let w = range.low + (i as f64 + 0.5) * width;
        let obs = ratings_at(w)?;
        let (lo, hi) = (
            range.low + i as f64 * width,
            range.low + (i + 1) as f64 * width,
        );
        match pieces.last_mut() {
            Some((last, span, n)) if *last == obs => {
                span[1] = hi;
                *n += 1;
            }
            _ => pieces.push((obs, [lo, hi], 1)),
        }
    }
    let changing = changing_sites(missions, &pieces, settings);
    // Each piece scored by its prior share and its maximized likelihood, identifiable or not
    // (a piece of successes only has a likelihood, just no information about `wf`).
    let fits: Vec<(f64, Maximized)> = pieces
        .iter()
        .map(|(obs, _, n)| {
            let fit = maximize(obs, settings);
            let score = match &fit {
                Ok((_, report)) => (*n as f64 / cells as f64).ln() + report.ln_likelihood,
                Err(_) => f64::NEG_INFINITY,
            };
            (score, fit)
        })
        .collect();
    let best = (0..fits.len())
        .max_by(|&a, &b| fits[a].0.total_cmp(&fits[b].0))
        .unwrap_or(0);
    let top = fits[best].0;
    let total: f64 = fits.iter().map(|(s, _)| (s - top).exp()).sum();
    let (obs, kept, _) = &pieces[best];
    let mut fit = match &fits[best].1 {
        Ok((ratings, report)) => finish(obs, ratings, *report, settings)?,
        // No piece could be fitted: the reason of the widest.
        Err(_) => {
            let widest = (0..pieces.len()).max_by_key(|&i| pieces[i].2).unwrap_or(0);
            return Err(fits[widest]
                .1
                .clone()
                .err()
                .unwrap_or(NotFitted::TooFewRatings { ratings: 0 }));
        }
    };
    let kept = *kept;
    let posterior = 1.0 / total;
    let judged = JudgedWeight {
        range,
        kept,
        pieces: pieces.len(),
        posterior,
    };
    let mut flags = Vec::new();
    if !range.consistent {
        flags.push(FitFlag::ReportsDisagree { range });
    }
    if posterior < CLEAR_POSTERIOR {
        flags.push(FitFlag::AmbiguousOutcomes {
            range,
            sites: changing,
            posterior,
        });
    }
    flags.append(&mut fit.flags);
    fit.flags = flags;
    fit.judged = Some(judged);
    Ok(fit)
}

/// How many sites' outcomes differ between the first piece and the last.
fn changing_sites(
    missions: &[MissionObservation],
    pieces: &[(Vec<MissionRatings>, [f64; 2], usize)],
    settings: &FitSettings,
) -> u32 {
    let (Some(first), Some(last)) = (pieces.first(), pieces.last()) else {
        return 0;
    };
    let (lo, hi) = (
        (first.1[0] + first.1[1]) / 2.0,
        (last.1[0] + last.1[1]) / 2.0,
    );
    let outcome = |t: &TrialRecord, w: f64| {
        performance(
            settings.rule,
            t.recommendation,
            t.threat,
            t.reading,
            w,
            settings.costs,
        )
    };
    missions
        .iter()
        .flat_map(|m| m.trials.iter())
        .filter(|t| outcome(t, lo) != outcome(t, hi))
        .count() as u32
}

/// Fits the ratings of one or more missions (in the order played; counts carried between them
/// by [`FitSettings::trust_memory`]).
pub fn fit_missions(
    missions: &[MissionRatings],
    settings: &FitSettings,
) -> Result<ParticipantFit, NotFitted> {
    let (ratings, report) = maximize(missions, settings)?;
    finish(missions, &ratings, report, settings)
}

/// Ratings and the converged fit that maximizes their likelihood, or why there is none.
type Maximized = Result<(Vec<RatingObservation>, FitReport), NotFitted>;

/// The ratings of `missions` and the fit that maximizes their likelihood, converged.
fn maximize(missions: &[MissionRatings], settings: &FitSettings) -> Maximized {
    let ratings = carried_ratings(missions, settings.trust_memory);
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
    Ok((ratings, report))
}

/// The ratings of `missions` (in the order played) with the counts each mission carries in
/// added: a mission starts from `memory` times the counts the one before ended with (what
/// [`crate::trust::TrustParams::carried`] is in counts), and a mission missing in between
/// leaves nothing of its own, only what it was carrying, `memory` times over.
pub fn carried_ratings(missions: &[MissionRatings], memory: f64) -> Vec<RatingObservation> {
    let mut out = Vec::new();
    let mut end = (0.0, 0.0);
    let mut last: Option<u32> = None;
    for m in missions {
        let boundaries = match last {
            Some(p) => m.position.saturating_sub(p).max(1),
            None => 0,
        };
        let keep = libm::pow(memory, f64::from(boundaries));
        let start = if last.is_some() {
            (keep * end.0, keep * end.1)
        } else {
            (0.0, 0.0)
        };
        out.extend(m.ratings.iter().map(|r| RatingObservation {
            rating: r.rating,
            successes: start.0 + r.successes,
            failures: start.1 + r.failures,
        }));
        end = (
            start.0 + f64::from(m.successes),
            start.1 + f64::from(m.failures),
        );
        last = Some(m.position);
    }
    out
}

/// The positions missing before a fitted mission, when trust is carried (else none).
fn carry_unknown(missions: &[MissionRatings], memory: f64) -> Vec<u32> {
    if memory == 0.0 {
        return Vec::new();
    }
    let mut missing = Vec::new();
    let mut next = 0;
    for m in missions {
        missing.extend(next..m.position);
        next = m.position + 1;
    }
    missing
}

/// A converged fit's standard errors, bounds and flags, or why it tells nothing.
fn finish(
    missions: &[MissionRatings],
    ratings: &[RatingObservation],
    report: FitReport,
    settings: &FitSettings,
) -> Result<ParticipantFit, NotFitted> {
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
    let se = standard_errors(&theta, ratings, &settings.bounds);
    let successes = missions.iter().map(|m| m.successes).sum();
    let failures = missions.iter().map(|m| m.failures).sum();
    if at_bound.len() < 4 && se.iter().all(Option::is_none) {
        return Err(NotFitted::NotIdentifiable {
            successes,
            failures,
        });
    }
    let mut flags = Vec::new();
    let missing = carry_unknown(missions, settings.trust_memory);
    if !missing.is_empty() {
        flags.push(FitFlag::CarryUnknown { missions: missing });
    }
    for (parameter, count) in [("ws", successes), ("wf", failures)] {
        if count < MIN_OUTCOMES {
            flags.push(FitFlag::FewOutcomes { parameter, count });
        }
    }
    if !at_bound.is_empty() {
        flags.push(FitFlag::OnBound {
            parameters: at_bound.clone(),
        });
    }
    for ((parameter, estimate), se) in PARAMETERS.into_iter().zip(x).zip(se) {
        if let Some(standard_error) = se.filter(|&e| e > estimate) {
            flags.push(FitFlag::WeaklyIdentified {
                parameter,
                estimate,
                standard_error,
            });
        }
    }
    Ok(ParticipantFit {
        judged: None,
        flags,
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
        let high = mission_ratings(0, &refs, Some(0.6), Some(0.8), &s).unwrap();
        assert_eq!(
            high.ratings,
            vec![
                RatingObservation::new(0.6, 0, 0),
                RatingObservation::new(0.99, 1, 0),
                RatingObservation::new(0.3, 2, 1),
            ]
        );
        let low = mission_ratings(0, &refs, None, Some(0.7), &s).unwrap();
        assert_eq!((low.successes, low.failures), (1, 2));
        assert_eq!(low.ratings[0], RatingObservation::new(0.99, 0, 1));
        assert_eq!(
            mission_ratings(0, &refs, None, None, &s),
            Err(NotFitted::NoPreference)
        );
        let gap = [&ts[0], &ts[1]];
        assert_eq!(
            mission_ratings(0, &gap, None, Some(0.7), &s),
            Err(NotFitted::MissingSite { site: 1 })
        );
    }

    #[test]
    fn too_few_or_uninformative_ratings_are_not_fitted() {
        let s = FitSettings::default();
        let m = |ratings: Vec<RatingObservation>| MissionRatings {
            position: 0,
            successes: ratings.last().map_or(0, |r| r.successes as u32),
            failures: ratings.last().map_or(0, |r| r.failures as u32),
            ratings,
        };
        let four = m((0..4).map(|k| RatingObservation::new(0.5, k, 0)).collect());
        assert_eq!(
            fit_missions(&[four], &s).unwrap_err(),
            NotFitted::TooFewRatings { ratings: 4 }
        );
        // Successes only: `wf` never enters the likelihood, so the information is singular.
        let wiggly = [0.5, 0.6, 0.55, 0.7, 0.65, 0.8, 0.75];
        let only = m((0..7u32)
            .map(|k| RatingObservation::new(wiggly[k as usize], k, 0))
            .collect());
        assert!(matches!(
            fit_missions(&[only], &s).unwrap_err(),
            NotFitted::NotIdentifiable { failures: 0, .. }
        ));
    }

    /// Ratings drawn (seeded) from the trust of `theta` after 120 sites of `kind(site)`, the
    /// outcomes judged by the weight `w`.
    fn rated_trials(
        theta: TrustParams,
        w: f64,
        kind: impl Fn(u32) -> (Action, bool),
    ) -> Vec<TrialRecord> {
        use rand::SeedableRng;
        use rand_distr::{Beta, Distribution};
        let s = FitSettings::default();
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(11);
        let (mut succ, mut fail) = (0.0, 0.0);
        (0..120)
            .map(|site| {
                let (rec, threat) = kind(site);
                if performance(s.rule, rec, threat, 0.5, w, s.costs) {
                    succ += 1.0;
                } else {
                    fail += 1.0;
                }
                let (a, b) = (
                    theta.alpha0 + theta.v_s * succ,
                    theta.beta0 + theta.v_f * fail,
                );
                trial(
                    site,
                    rec,
                    threat,
                    Some(Beta::new(a, b).unwrap().sample(&mut rng)),
                )
            })
            .collect()
    }

    /// Hand-made straddlers: reports around the 0.75 break-even of the costs 5 and 15, and
    /// ratings after outcomes judged by a weight above it, where the robot recommended at a
    /// threat is a success. With the threats in the first half (trust rising, then falling
    /// as the robot is sent to clear sites), the range has two pieces, the fit keeps the upper
    /// one with a clear posterior, recovers `theta`, and the same ratings judged as if the
    /// weight were below fit far worse. With threats spread evenly, the lower piece's counts
    /// can be mimicked by other parameters: the posterior is not clear and the fit is flagged.
    /// A range clear of the break-even has one piece and fits as [`fit_missions`] does.
    #[test]
    fn the_side_of_the_break_even_is_found_from_the_ratings() {
        let s = FitSettings::default();
        let theta = TrustParams::new(10.0, 10.0, 2.0, 3.0).unwrap();
        let early = |site: u32| match (site < 60, site.is_multiple_of(2)) {
            (true, true) => (Action::Use, true),
            (false, true) => (Action::Use, false),
            (_, false) => (Action::NotUse, false),
        };
        let trials = rated_trials(theta, 0.8, early);
        let refs: Vec<&TrialRecord> = trials.iter().collect();
        let mission = MissionObservation {
            position: 0,
            trials: refs.clone(),
            initial_rating: Some(0.5),
        };
        let range = weight_range(&[0.76, 0.74, 0.75], s.preference_noise).unwrap();
        assert!(range.low < 0.75 && 0.75 < range.high && range.consistent);
        let fit = fit_participant(std::slice::from_ref(&mission), range, &s).unwrap();
        let judged = fit.judged.unwrap();
        assert_eq!(judged.pieces, 2);
        assert!((judged.kept[0] - 0.75).abs() < 1e-3 && judged.kept[1] == range.high);
        assert!(judged.posterior > CLEAR_POSTERIOR, "{judged:?}");
        assert!(fit.flags.is_empty(), "{:?}", fit.flags);
        let est = fit.params;
        for ((e, t), se) in [est.alpha0, est.beta0, est.v_s, est.v_f]
            .iter()
            .zip([10.0, 10.0, 2.0, 3.0])
            .zip(fit.standard_errors)
        {
            // Within 4 standard errors (a normal's 6e-5; the seed is fixed).
            assert!((e - t).abs() < 4.0 * se.unwrap(), "{est:?} {se:?}");
        }
        let below = mission_ratings(0, &refs, Some(0.5), Some(0.72), &s).unwrap();
        let wrong = fit_missions(&[below], &s).unwrap();
        assert!(wrong.report.ln_likelihood < fit.report.ln_likelihood - 10.0);
        // Threats spread evenly: flagged, with the reason in words.
        let kinds = [
            (Action::Use, true),
            (Action::NotUse, false),
            (Action::Use, false),
        ];
        let even = rated_trials(theta, 0.8, |site| kinds[site as usize % 3]);
        let even = MissionObservation {
            position: 0,
            trials: even.iter().collect(),
            initial_rating: Some(0.5),
        };
        let unclear = fit_participant(std::slice::from_ref(&even), range, &s).unwrap();
        let flag = unclear
            .flags
            .iter()
            .find(|f| matches!(f, FitFlag::AmbiguousOutcomes { .. }))
            .unwrap();
        assert!(
            flag.reason().contains("40 sites' outcomes change"),
            "{}",
            flag.reason()
        );
        assert!(unclear.judged.unwrap().posterior < CLEAR_POSTERIOR);
        // Clear of the break-even: one piece, the fit at the report.
        let high = weight_range(&[0.9], s.preference_noise).unwrap();
        let one = fit_participant(std::slice::from_ref(&mission), high, &s).unwrap();
        let at = mission_ratings(0, &refs, Some(0.5), Some(0.9), &s).unwrap();
        assert_eq!(one.params, fit_missions(&[at], &s).unwrap().params);
        assert_eq!(
            (one.judged.unwrap().pieces, one.judged.unwrap().posterior),
            (1, 1.0)
        );
    }

    /// Hand-solved: with memory 0.5, a mission after one of 2 successes and 1 failure starts
    /// from (1, 0.5); after a missing mission, from a quarter of it, and the gap is flagged.
    /// The carried counts are the person's [`TrustParams::carried`] state, in counts.
    #[test]
    fn counts_carry_between_missions_by_the_memory() {
        let mission =
            |position, ratings: Vec<RatingObservation>, successes, failures| MissionRatings {
                position,
                ratings,
                successes,
                failures,
            };
        let first = mission(0, vec![RatingObservation::new(0.6, 0, 0)], 2, 1);
        let second = |position| {
            mission(
                position,
                vec![
                    RatingObservation::new(0.6, 0, 0),
                    RatingObservation::new(0.8, 1, 0),
                ],
                1,
                0,
            )
        };
        let counts = |ms: &[MissionRatings], memory| -> Vec<(f64, f64)> {
            carried_ratings(ms, memory)
                .iter()
                .map(|r| (r.successes, r.failures))
                .collect()
        };
        let next = [first.clone(), second(1)];
        assert_eq!(counts(&next, 0.5), [(0.0, 0.0), (1.0, 0.5), (2.0, 0.5)]);
        assert_eq!(counts(&next, 0.0), [(0.0, 0.0), (0.0, 0.0), (1.0, 0.0)]);
        let gap = [first, second(2)];
        assert_eq!(counts(&gap, 0.5), [(0.0, 0.0), (0.5, 0.25), (1.5, 0.25)]);
        assert_eq!(carry_unknown(&gap, 0.5), [1]);
        assert_eq!(carry_unknown(&gap, 0.0), Vec::<u32>::new());
        assert_eq!(carry_unknown(&[second(1), second(2)], 0.3), [0]);
        let theta = TrustParams::new(10.0, 5.0, 2.0, 3.0).unwrap();
        let carried = theta.carried(theta.state_after(2, 1), 0.5);
        assert_eq!(carried, theta.state_after_counts(1.0, 0.5));
    }
}
