//! Per-mission measures from trial records (docs/study.md): average trust,
//! end-of-mission trust, agreements, and
//! `Performance = w^pref_h * (%health scored) + (1 - w^pref_h) * (100 - %time spent)`, where the
//! health scored is the health left less the health loss of a threat for each site the clock
//! left unsearched ([`health_scored_pct`]), with the participant's reported preference `w^pref_h` (the preference slider; not the agent's
//! IRL estimate `w^hat_h`). The collector's export uses these, so the numbers a
//! researcher downloads are computed in one place.
//!
//! ```
//! use trustaware::analysis::mission_performance;
//! // 80% health left, 40% of the time spent, w = 0.5: 0.5 * 80 + 0.5 * 60 = 70.
//! assert_eq!(mission_performance(0.5, 80.0, 40.0), 70.0);
//! ```

use std::collections::BTreeMap;

use crate::error::{FieldError, check_range};
use crate::record::{MissionSummary, TrialRecord};
use crate::strategy::Strategy;

/// The default mission clock (25 minutes, docs/study.md), in seconds.
pub const DEFAULT_TIME_LIMIT_S: f64 = 1500.0;

/// `w * health_left_pct + (1 - w) * (100 - time_spent_pct)`.
pub fn mission_performance(health_weight: f64, health_left_pct: f64, time_spent_pct: f64) -> f64 {
    health_weight * health_left_pct + (1.0 - health_weight) * (100.0 - time_spent_pct)
}

/// Health left, percent of the starting health.
pub fn health_left_pct(health: f64, initial_health: f64) -> f64 {
    100.0 * health / initial_health
}

/// The health the score counts, percent of the starting health: the health left less
/// `health_loss` for each of the `unsearched` sites the clock left (each counts as a threat met
/// without the robot), at least 0. So a mission the clock ends never scores above the same play
/// carried on to the last site: those sites could have cost at most `health_loss` each, and its
/// time term is already 0 (the clock is used up either way).
///
/// ```
/// use trustaware::analysis::health_scored_pct;
/// assert_eq!(health_scored_pct(100.0, 100.0, 20, 5.0), 0.0);
/// assert_eq!(health_scored_pct(90.0, 100.0, 2, 5.0), 80.0);
/// assert_eq!(health_scored_pct(90.0, 100.0, 0, 5.0), 90.0);
/// ```
pub fn health_scored_pct(
    health: f64,
    initial_health: f64,
    unsearched: u32,
    health_loss: f64,
) -> f64 {
    health_left_pct(
        (health - f64::from(unsearched) * health_loss).max(0.0),
        initial_health,
    )
}

/// Mission time spent, percent of the limit. The clock stops at its limit (a search begun just
/// before it may run past), so this is at most 100 and performance stays within `[0, 100]`.
pub fn time_spent_pct(elapsed_s: f64, time_limit_s: f64) -> f64 {
    (100.0 * elapsed_s / time_limit_s).min(100.0)
}

/// What a mission started with, to turn its end state into percentages.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MissionLimits {
    /// Health at the start; `None` takes the first trial's `health_before`.
    pub initial_health: Option<f64>,
    /// The mission clock's limit in seconds.
    pub time_limit_s: f64,
    /// Mission seconds when it ended; `None` takes the last trial's `time_after_s`.
    pub elapsed_s: Option<f64>,
    /// Sites in the mission and the health an unsearched one costs the score
    /// ([`health_scored_pct`]); `None` (a summary recorded before the rule): no charge.
    pub unsearched_charge: Option<(u32, f64)>,
}

impl MissionLimits {
    /// The limits a page's `mission_summary` states (defaults where it is absent).
    pub fn from_summary(summary: Option<&MissionSummary>) -> Self {
        MissionLimits {
            initial_health: summary.and_then(|m| m.initial_health),
            time_limit_s: summary
                .and_then(|m| m.time_limit_s)
                .unwrap_or(DEFAULT_TIME_LIMIT_S),
            elapsed_s: summary.and_then(|m| m.elapsed_s),
            unsearched_charge: summary.and_then(|m| m.num_sites.zip(m.health_loss)),
        }
    }
}

impl Default for MissionLimits {
    fn default() -> Self {
        MissionLimits {
            initial_health: None,
            time_limit_s: DEFAULT_TIME_LIMIT_S,
            elapsed_s: None,
            unsearched_charge: None,
        }
    }
}

/// The measures of one mission.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionMeasures {
    /// Position of the mission in the session (0-based).
    pub mission: u32,
    /// The agent's strategy.
    pub strategy: Strategy,
    /// Sites played (trial records).
    pub sites: usize,
    /// Mean of the post-site trust ratings given (`None` if there were none).
    pub average_trust: Option<f64>,
    /// The trust rating after the last site that has one.
    pub end_trust: Option<f64>,
    /// Sites where the action followed the recommendation.
    pub agreements: usize,
    /// Health left after the last site, percent of the starting health.
    pub health_left_pct: f64,
    /// Sites in the mission the clock left unsearched (0 without the mission's size).
    pub unsearched_sites: u32,
    /// The health the score counts ([`health_scored_pct`]), percent of the starting health.
    pub health_scored_pct: f64,
    /// Mission time spent (the clock's elapsed time when the summary gives it, else the last
    /// trial's `time_after_s`), percent of the time limit, at most 100.
    pub time_spent_pct: f64,
    /// The performance with the reported preference (`None` without one).
    pub performance: Option<f64>,
}

/// Measures one mission from its trials (in any order; sorted by site here).
///
/// `reported_health_weight` is the preference slider's `w^pref_h` for this mission.
/// Errors (naming the field) if there are no trials, they mix missions or strategies, the
/// limits are not positive, or the weight is outside `[0, 1]`.
pub fn mission_measures(
    trials: &[&TrialRecord],
    limits: MissionLimits,
    reported_health_weight: Option<f64>,
) -> Result<MissionMeasures, FieldError> {
    let first = trials
        .first()
        .ok_or_else(|| FieldError::new("trials", "a mission needs at least one trial"))?;
    if let Some(t) = trials
        .iter()
        .find(|t| t.mission != first.mission || t.strategy != first.strategy)
    {
        return Err(FieldError::new(
            "mission",
            format!(
                "trials mix missions or strategies ({} {} and {} {})",
                first.mission,
                first.strategy.name(),
                t.mission,
                t.strategy.name()
            ),
        ));
    }
    check_range("time_limit_s", limits.time_limit_s, 1e-9, 1e12)?;
    if let Some(w) = reported_health_weight {
        check_range("reported_health_weight", w, 0.0, 1.0)?;
    }
    let mut sorted: Vec<&TrialRecord> = trials.to_vec();
    sorted.sort_by_key(|t| t.site);
    let start = sorted[0];
    let end = sorted[sorted.len() - 1];
    let initial_health = limits.initial_health.unwrap_or(start.health_before);
    check_range("initial_health", initial_health, 1e-9, 1e12)?;

    let ratings: Vec<f64> = sorted.iter().filter_map(|t| t.trust_rating).collect();
    let average_trust = if ratings.is_empty() {
        None
    } else {
        Some(ratings.iter().sum::<f64>() / ratings.len() as f64)
    };
    let health_left_pct = health_left_pct(end.health_after, initial_health);
    let (unsearched_sites, health_scored_pct) = match limits.unsearched_charge {
        Some((num_sites, loss)) => {
            let unsearched = num_sites.saturating_sub(sorted.len() as u32);
            let scored = health_scored_pct(end.health_after, initial_health, unsearched, loss);
            (unsearched, scored)
        }
        None => (0, health_left_pct),
    };
    let elapsed = limits.elapsed_s.unwrap_or(end.time_after_s);
    let time_spent_pct = time_spent_pct(elapsed, limits.time_limit_s);
    Ok(MissionMeasures {
        mission: first.mission,
        strategy: first.strategy,
        sites: sorted.len(),
        average_trust,
        end_trust: ratings.last().copied(),
        agreements: sorted.iter().filter(|t| t.followed).count(),
        health_left_pct,
        unsearched_sites,
        health_scored_pct,
        time_spent_pct,
        performance: reported_health_weight
            .map(|w| mission_performance(w, health_scored_pct, time_spent_pct)),
    })
}

/// Groups a session's trials by mission index (ascending).
pub fn by_mission<'a>(
    trials: impl IntoIterator<Item = &'a TrialRecord>,
) -> BTreeMap<u32, Vec<&'a TrialRecord>> {
    let mut out: BTreeMap<u32, Vec<&TrialRecord>> = BTreeMap::new();
    for t in trials {
        out.entry(t.mission).or_default().push(t);
    }
    out
}

/// The `event` a page records when it resumes a session without its local state (another
/// browser or device, cleared storage) and so restarts the study from the beginning in the
/// same session.
pub const RESTART_EVENT: &str = "restarted_without_local_state";

/// The attempt each record belongs to: 0 before the first [`RESTART_EVENT`], then 1, 2, ...
/// (the restart event itself opens its attempt). `records` are `(kind, event name)` in seq
/// order; the event name is `None` for other kinds.
///
/// ```
/// use trustaware::analysis::{attempts, RESTART_EVENT};
/// let recs = [("trial", None), ("event", Some(RESTART_EVENT)), ("trial", None)];
/// assert_eq!(attempts(recs.iter().copied()), vec![0, 1, 1]);
/// ```
pub fn attempts<'a>(records: impl Iterator<Item = (&'a str, Option<&'a str>)>) -> Vec<u32> {
    let mut attempt = 0;
    records
        .map(|(kind, name)| {
            if kind == "event" && name == Some(RESTART_EVENT) {
                attempt += 1;
            }
            attempt
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::AgentBeliefsRecord;
    use crate::reward::Action;
    use crate::trust::TrustParams;

    fn trial(
        site: u32,
        followed: bool,
        health: (f64, f64),
        time: (f64, f64),
        rating: Option<f64>,
    ) -> TrialRecord {
        let recommendation = Action::Use;
        TrialRecord {
            mission: 1,
            strategy: Strategy::Adaptive,
            site,
            reading: 0.5,
            threat: false,
            recommendation,
            action: if followed {
                recommendation
            } else {
                recommendation.other()
            },
            followed,
            health_before: health.0,
            health_after: health.1,
            time_before_s: time.0,
            time_after_s: time.1,
            response_time_ms: None,
            trust_rating: rating,
            agent: AgentBeliefsRecord {
                trust_estimate: 0.5,
                theta_hat: TrustParams {
                    alpha0: 10.0,
                    beta0: 5.0,
                    v_s: 20.0,
                    v_f: 30.0,
                },
                health_weight_estimate: 0.5,
                posterior: vec![1.0],
                robot_health_weight: 0.5,
                q: [0.0, 0.0],
                fit: None,
            },
        }
    }

    /// Hand-computed: three sites, ratings 0.6, (none), 0.9 -> average 0.75, end 0.9;
    /// two agreements; health 100 -> 90 is 90%; 300 s of 1500 is 20%;
    /// w = 0.7: 0.7 * 90 + 0.3 * 80 = 63 + 24 = 87.
    #[test]
    fn hand_computed_mission() {
        let ts = [
            trial(2, true, (95.0, 90.0), (200.0, 300.0), Some(0.9)),
            trial(0, true, (100.0, 100.0), (0.0, 100.0), Some(0.6)),
            trial(1, false, (100.0, 95.0), (100.0, 200.0), None),
        ];
        let refs: Vec<&TrialRecord> = ts.iter().collect();
        let m = mission_measures(&refs, MissionLimits::default(), Some(0.7)).unwrap();
        assert_eq!(m.sites, 3);
        assert_eq!(m.agreements, 2);
        assert!((m.average_trust.unwrap() - 0.75).abs() < 1e-12);
        assert_eq!(m.end_trust, Some(0.9));
        assert!((m.health_left_pct - 90.0).abs() < 1e-12);
        assert!((m.time_spent_pct - 20.0).abs() < 1e-12);
        assert!((m.performance.unwrap() - 87.0).abs() < 1e-9);
    }

    #[test]
    fn explicit_limits_and_no_weight() {
        let ts = [trial(0, false, (80.0, 75.0), (0.0, 60.0), None)];
        let refs: Vec<&TrialRecord> = ts.iter().collect();
        let limits = MissionLimits {
            initial_health: Some(100.0),
            time_limit_s: 600.0,
            elapsed_s: None,
            unsearched_charge: None,
        };
        let m = mission_measures(&refs, limits, None).unwrap();
        assert!((m.health_left_pct - 75.0).abs() < 1e-12);
        assert!((m.time_spent_pct - 10.0).abs() < 1e-12);
        assert_eq!(m.performance, None);
        assert_eq!(m.average_trust, None);
        assert_eq!(m.agreements, 0);
    }

    #[test]
    fn the_clock_that_ran_out_counts_whole_and_never_more() {
        // The clock ran out at 590 s while the participant decided after a trial that ended at
        // 560 s: 590 / 600 of the time was spent, not 560 / 600. A search run past the limit
        // counts as the whole mission: time spent is at most 100%, so performance is >= 0.
        let ts = [trial(0, true, (80.0, 80.0), (500.0, 560.0), None)];
        let refs: Vec<&TrialRecord> = ts.iter().collect();
        let at = |elapsed_s| MissionLimits {
            initial_health: Some(100.0),
            time_limit_s: 600.0,
            elapsed_s,
            unsearched_charge: None,
        };
        let m = mission_measures(&refs, at(Some(590.0)), Some(0.5)).unwrap();
        assert!((m.time_spent_pct - 100.0 * 590.0 / 600.0).abs() < 1e-12);
        let late = [trial(0, true, (80.0, 80.0), (590.0, 615.0), None)];
        let refs: Vec<&TrialRecord> = late.iter().collect();
        let m = mission_measures(&refs, at(None), Some(0.0)).unwrap();
        assert_eq!(m.time_spent_pct, 100.0);
        assert_eq!(m.performance, Some(0.0));
    }

    #[test]
    fn rejects_bad_input() {
        assert_eq!(
            mission_measures(&[], MissionLimits::default(), None)
                .unwrap_err()
                .field,
            "trials"
        );
        let mut other = trial(1, true, (100.0, 100.0), (0.0, 1.0), None);
        other.mission = 2;
        let a = trial(0, true, (100.0, 100.0), (0.0, 1.0), None);
        assert_eq!(
            mission_measures(&[&a, &other], MissionLimits::default(), None)
                .unwrap_err()
                .field,
            "mission"
        );
        assert_eq!(
            mission_measures(&[&a], MissionLimits::default(), Some(1.5))
                .unwrap_err()
                .field,
            "reported_health_weight"
        );
    }

    #[test]
    fn performance_extremes() {
        assert_eq!(mission_performance(1.0, 40.0, 99.0), 40.0);
        assert_eq!(mission_performance(0.0, 40.0, 30.0), 70.0);
    }

    #[test]
    fn groups_by_mission() {
        let mut b = trial(0, true, (100.0, 100.0), (0.0, 1.0), None);
        b.mission = 0;
        let a = trial(0, true, (100.0, 100.0), (0.0, 1.0), None);
        let g = by_mission([&a, &b]);
        assert_eq!(g.keys().copied().collect::<Vec<_>>(), vec![0, 1]);
    }
}
