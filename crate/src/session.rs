//! One session's records in, its missions out: which attempt counts, which missions are valid,
//! and the measures of those kept ([`crate::analysis`]). The collector's `missions` table and
//! `trustaware analyze` both call [`missions`], so they keep the same missions and exclude the
//! others for the same [`Exclusion`], in the same words.
//!
//! The rules, in the order they are applied:
//!
//! 1. **Attempts.** A `restarted_without_local_state` event ([`analysis::RESTART_EVENT`]) opens
//!    a new attempt: the participant restarted the study from another browser or device in the
//!    same session. Only the last attempt's trials and summaries are read; the earlier,
//!    unfinished one would count its missions twice.
//! 2. **Per mission** (its trials, and its last `mission_summary`), the first that applies:
//!    a summary without trials ([`Exclusion::NoTrials`]); trials of more than one strategy
//!    ([`Exclusion::MixedStrategies`]); a site played twice ([`Exclusion::RepeatedSite`]); a
//!    summary whose strategy, sites or agreements contradict the trials
//!    ([`Exclusion::SummaryContradicts`]).
//! 3. **Across missions.** Every mission of a strategy that more than one mission has
//!    ([`Exclusion::RepeatedStrategy`]): which of them is the participant's is unknown.
//! 4. **Measures** of the rest ([`analysis::mission_measures`]); a mission they cannot be
//!    computed for (a first trial starting at 0 health) is [`Exclusion::Unmeasurable`].
//!
//! Beside the missions, the attempt's attention checks are counted ([`AttentionTally`]): a
//! questionnaire item with `attention` failed or passed. They exclude nothing here; whether a
//! failed check drops a participant is the study's preregistered rule, so it is reported.
//!
//! Only the page's *counts* are compared with the trials: its trust, health and time
//! percentages are its own arithmetic (the export shows its performance beside ours), while a
//! different strategy, number of sites or of agreements means trials are missing, repeated or
//! from elsewhere.
//!
//! ```
//! use trustaware::record::{Record, RecordKind, EventRecord};
//! use trustaware::session::{missions, SessionData};
//! let restart = Record {
//!     seq: 0,
//!     kind: RecordKind::Event,
//!     data: SessionData::Event(EventRecord { name: "restarted_without_local_state".into() }),
//! };
//! let s = missions(&[restart]);
//! assert_eq!(s.attempt, 1);
//! assert!(s.missions.is_empty());
//! ```

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

use crate::analysis::{self, MissionLimits, MissionMeasures};
use crate::error::{FieldError, deserialize_at};
use crate::record::{
    EventRecord, MissionSummary, QuestionnaireRecord, Record, RecordKind, SessionMeta, TrialRecord,
};
use crate::strategy::Strategy;

/// A record's `data`, typed by its kind: what [`missions`] reads.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionData {
    /// Kind `session_meta`.
    SessionMeta(SessionMeta),
    /// Kind `trial`.
    Trial(TrialRecord),
    /// Kind `questionnaire`: only its attention checks are read here (its answers are in the
    /// export's own table).
    Questionnaire(QuestionnaireRecord),
    /// Kind `mission_summary`.
    MissionSummary(MissionSummary),
    /// Kind `event`.
    Event(EventRecord),
}

impl SessionData {
    /// The record kind this data is.
    pub fn kind(&self) -> RecordKind {
        match self {
            SessionData::SessionMeta(_) => RecordKind::SessionMeta,
            SessionData::Trial(_) => RecordKind::Trial,
            SessionData::Questionnaire(_) => RecordKind::Questionnaire,
            SessionData::MissionSummary(_) => RecordKind::MissionSummary,
            SessionData::Event(_) => RecordKind::Event,
        }
    }

    /// Deserializes a record's `data` as the type `kind` names and validates it as the
    /// collector does; the error names the field under `prefix` (`sessions[0].records[3].data`).
    pub fn deserialize<'de, D>(kind: RecordKind, data: D, prefix: &str) -> Result<Self, FieldError>
    where
        D: serde::Deserializer<'de>,
        D::Error: fmt::Display,
    {
        let within = |e: FieldError| e.within(prefix);
        Ok(match kind {
            RecordKind::SessionMeta => {
                let m: SessionMeta = deserialize_at(data, prefix)?;
                m.validate().map_err(within)?;
                SessionData::SessionMeta(m)
            }
            RecordKind::Trial => {
                let t: TrialRecord = deserialize_at(data, prefix)?;
                t.validate().map_err(within)?;
                SessionData::Trial(t)
            }
            RecordKind::Questionnaire => {
                let q: QuestionnaireRecord = deserialize_at(data, prefix)?;
                q.validate().map_err(within)?;
                SessionData::Questionnaire(q)
            }
            RecordKind::MissionSummary => {
                let m: MissionSummary = deserialize_at(data, prefix)?;
                m.validate().map_err(within)?;
                SessionData::MissionSummary(m)
            }
            RecordKind::Event => {
                let e: EventRecord = deserialize_at(data, prefix)?;
                e.validate().map_err(within)?;
                SessionData::Event(e)
            }
        })
    }
}

/// Why a mission is left out of the measures. `Display` is the reason in words, the same in
/// the export's `exclusion_reason` column and in `trustaware analyze`'s report.
#[derive(Clone, Debug, PartialEq)]
pub enum Exclusion {
    /// A `mission_summary` arrived but none of the mission's trials.
    NoTrials,
    /// The mission's trials name more than one strategy (listed in the order first seen).
    MixedStrategies {
        /// The strategies, each once.
        strategies: Vec<Strategy>,
    },
    /// A site has more than one trial.
    RepeatedSite {
        /// The site index.
        site: u32,
        /// The `seq` of its first two trials.
        seqs: [i64; 2],
    },
    /// The mission's last summary disagrees with its trials on what it counts.
    SummaryContradicts {
        /// `strategy`, `sites` or `agreements`.
        field: &'static str,
        /// What the summary says.
        summary: String,
        /// What the trials say.
        trials: String,
    },
    /// Other missions of the session have the same strategy.
    RepeatedStrategy {
        /// The strategy.
        strategy: Strategy,
        /// Every mission with it, ascending.
        missions: Vec<u32>,
    },
    /// The measures cannot be computed from the trials.
    Unmeasurable(FieldError),
}

impl Exclusion {
    /// A short stable code (`repeated_site`, ...), for filtering a table.
    pub fn code(&self) -> &'static str {
        match self {
            Exclusion::NoTrials => "no_trials",
            Exclusion::MixedStrategies { .. } => "mixed_strategies",
            Exclusion::RepeatedSite { .. } => "repeated_site",
            Exclusion::SummaryContradicts { .. } => "summary_contradicts_trials",
            Exclusion::RepeatedStrategy { .. } => "repeated_strategy",
            Exclusion::Unmeasurable(_) => "unmeasurable",
        }
    }
}

impl fmt::Display for Exclusion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Exclusion::NoTrials => write!(f, "a mission_summary but no trials"),
            Exclusion::MixedStrategies { strategies } => {
                let names: Vec<&str> = strategies.iter().map(|s| s.name()).collect();
                write!(f, "trials of several strategies ({})", names.join(", "))
            }
            Exclusion::RepeatedSite { site, seqs } => write!(
                f,
                "site {site} played twice (records seq {} and {})",
                seqs[0], seqs[1]
            ),
            Exclusion::SummaryContradicts {
                field,
                summary,
                trials,
            } => write!(
                f,
                "the mission_summary's {field} is {summary} but the trials' is {trials}"
            ),
            Exclusion::RepeatedStrategy { strategy, missions } => {
                let list: Vec<String> = missions.iter().map(u32::to_string).collect();
                write!(
                    f,
                    "strategy {} in more than one mission (missions {})",
                    strategy.name(),
                    list.join(", ")
                )
            }
            Exclusion::Unmeasurable(e) => write!(f, "measures undefined: {}", e.message()),
        }
    }
}

/// One mission of the attempt analyzed, kept or excluded.
#[derive(Clone, Debug, PartialEq)]
pub struct MissionOutcome {
    /// Position of the mission in the session (0-based).
    pub mission: u32,
    /// The trials' strategy (the summary's when there are no trials); `None` when the trials
    /// mix strategies.
    pub strategy: Option<Strategy>,
    /// Trial records of the mission.
    pub sites: usize,
    /// The mission's last `mission_summary`, if the page sent one.
    pub summary: Option<MissionSummary>,
    /// The limits taken from that summary.
    pub limits: MissionLimits,
    /// The measures, or why the mission is excluded.
    pub measures: Result<MissionMeasures, Exclusion>,
}

impl MissionOutcome {
    /// The preference slider's `w^hat_h` for the mission, from its summary.
    pub fn reported_health_weight(&self) -> Option<f64> {
        self.summary.as_ref().map(|m| m.reported_health_weight)
    }
}

/// What [`missions`] decided for one session.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionMissions {
    /// The attempt analyzed, the last: 0 unless the participant restarted the study.
    pub attempt: u32,
    /// The last `session_meta`'s `simulated` (of any attempt); `None` without one.
    pub simulated: Option<bool>,
    /// Every mission of that attempt with trials or a summary, by ascending index.
    pub missions: Vec<MissionOutcome>,
    /// That attempt's attention checks.
    pub attention: AttentionTally,
}

/// The attention checks (questionnaire items with `attention`) of one attempt.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AttentionTally {
    /// Items that were attention checks.
    pub checks: u32,
    /// Of those, the ones not answered as expected (a skipped check fails).
    pub failed: u32,
}

impl SessionMissions {
    /// The missions kept, with their measures.
    pub fn kept(&self) -> impl Iterator<Item = (&MissionOutcome, &MissionMeasures)> {
        self.missions
            .iter()
            .filter_map(|m| m.measures.as_ref().ok().map(|x| (m, x)))
    }

    /// The missions excluded, with the reason.
    pub fn excluded(&self) -> impl Iterator<Item = (&MissionOutcome, &Exclusion)> {
        self.missions
            .iter()
            .filter_map(|m| m.measures.as_ref().err().map(|x| (m, x)))
    }
}

/// The attempt of each record (see [`analysis::attempts`]).
pub fn record_attempts(records: &[Record<SessionData>]) -> Vec<u32> {
    analysis::attempts(records.iter().map(|r| {
        let name = match &r.data {
            SessionData::Event(e) => Some(e.name.as_str()),
            _ => None,
        };
        (r.data.kind().name(), name)
    }))
}

/// The per-session pipeline: `records` in `seq` order (as the collector stores and exports
/// them) to the last attempt's missions, each kept with its measures or excluded with its
/// reason (the rules are in the [module docs](self)).
pub fn missions(records: &[Record<SessionData>]) -> SessionMissions {
    let attempt_of = record_attempts(records);
    let attempt = attempt_of.last().copied().unwrap_or(0);
    let mut simulated = None;
    let mut trials: BTreeMap<u32, Vec<(i64, &TrialRecord)>> = BTreeMap::new();
    let mut summaries: BTreeMap<u32, &MissionSummary> = BTreeMap::new();
    let mut attention = AttentionTally::default();
    for (r, a) in records.iter().zip(&attempt_of) {
        if let SessionData::SessionMeta(m) = &r.data {
            simulated = Some(m.simulated);
        }
        if *a != attempt {
            continue;
        }
        match &r.data {
            SessionData::Trial(t) => trials.entry(t.mission).or_default().push((r.seq, t)),
            SessionData::MissionSummary(m) => {
                // The last summary of a mission decides.
                summaries.insert(m.mission, m);
            }
            SessionData::Questionnaire(q) => {
                for check in q.items.iter().filter_map(|i| i.attention.as_ref()) {
                    attention.checks += 1;
                    attention.failed += u32::from(!check.passed);
                }
            }
            _ => {}
        }
    }
    let ids: BTreeSet<u32> = trials.keys().chain(summaries.keys()).copied().collect();

    // Per mission.
    let mut checked: Vec<(MissionOutcome, Vec<&TrialRecord>, Option<Exclusion>)> = Vec::new();
    for id in ids {
        let ts = trials.get(&id).map(Vec::as_slice).unwrap_or(&[]);
        let summary = summaries.get(&id).copied();
        let mut strategies: Vec<Strategy> = Vec::new();
        for (_, t) in ts {
            if !strategies.contains(&t.strategy) {
                strategies.push(t.strategy);
            }
        }
        let strategy = match strategies.as_slice() {
            [] => summary.map(|m| m.strategy),
            [s] => Some(*s),
            _ => None,
        };
        let exclusion = check_mission(ts, summary, &strategies);
        checked.push((
            MissionOutcome {
                mission: id,
                strategy,
                sites: ts.len(),
                summary: summary.cloned(),
                limits: MissionLimits::from_summary(summary),
                measures: Err(Exclusion::NoTrials), // decided below
            },
            ts.iter().map(|(_, t)| *t).collect(),
            exclusion,
        ));
    }

    // Across missions: a strategy in more than one mission (with trials of that one strategy).
    let mut by_strategy: BTreeMap<&'static str, (Strategy, Vec<u32>)> = BTreeMap::new();
    for (m, ts, _) in &checked {
        if let (Some(s), false) = (m.strategy, ts.is_empty()) {
            by_strategy
                .entry(s.name())
                .or_insert((s, Vec::new()))
                .1
                .push(m.mission);
        }
    }
    for (m, ts, exclusion) in &mut checked {
        if exclusion.is_some() || ts.is_empty() {
            continue;
        }
        if let Some(s) = m.strategy
            && let Some((_, ms)) = by_strategy.get(s.name())
            && ms.len() > 1
        {
            *exclusion = Some(Exclusion::RepeatedStrategy {
                strategy: s,
                missions: ms.clone(),
            });
        }
    }

    let missions = checked
        .into_iter()
        .map(|(mut m, ts, exclusion)| {
            m.measures = match exclusion {
                Some(e) => Err(e),
                None => analysis::mission_measures(&ts, m.limits, m.reported_health_weight())
                    .map_err(Exclusion::Unmeasurable),
            };
            m
        })
        .collect();
    SessionMissions {
        attempt,
        simulated,
        missions,
        attention,
    }
}

/// Rule 2 of the module docs for one mission.
fn check_mission(
    trials: &[(i64, &TrialRecord)],
    summary: Option<&MissionSummary>,
    strategies: &[Strategy],
) -> Option<Exclusion> {
    if trials.is_empty() {
        return Some(Exclusion::NoTrials);
    }
    if strategies.len() > 1 {
        return Some(Exclusion::MixedStrategies {
            strategies: strategies.to_vec(),
        });
    }
    let mut seen: BTreeMap<u32, i64> = BTreeMap::new();
    for (seq, t) in trials {
        if let Some(first) = seen.insert(t.site, *seq) {
            return Some(Exclusion::RepeatedSite {
                site: t.site,
                seqs: [first, *seq],
            });
        }
    }
    let summary = summary?;
    let agreements = trials.iter().filter(|(_, t)| t.followed).count();
    let contradiction = if summary.strategy != strategies[0] {
        Some((
            "strategy",
            summary.strategy.name().to_string(),
            strategies[0].name().to_string(),
        ))
    } else if summary.sites as usize != trials.len() {
        Some(("sites", summary.sites.to_string(), trials.len().to_string()))
    } else if summary.agreements as usize != agreements {
        Some((
            "agreements",
            summary.agreements.to_string(),
            agreements.to_string(),
        ))
    } else {
        None
    };
    contradiction.map(|(field, summary, trials)| Exclusion::SummaryContradicts {
        field,
        summary,
        trials,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::AgentBeliefsRecord;
    use crate::reward::Action;
    use crate::trust::TrustParams;

    fn trial(mission: u32, strategy: Strategy, site: u32, followed: bool) -> SessionData {
        let recommendation = Action::Use;
        SessionData::Trial(TrialRecord {
            mission,
            strategy,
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
            health_before: 100.0,
            health_after: 100.0,
            time_before_s: 30.0 * f64::from(site),
            time_after_s: 30.0 * f64::from(site + 1),
            response_time_ms: None,
            trust_rating: Some(0.5),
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
        })
    }

    fn summary(mission: u32, strategy: Strategy, sites: u32, agreements: u32) -> SessionData {
        SessionData::MissionSummary(MissionSummary {
            mission,
            strategy,
            reported_health_weight: 0.5,
            average_trust: Some(0.5),
            end_trust: Some(0.5),
            agreements,
            sites,
            health_left_pct: 100.0,
            time_spent_pct: 4.0,
            performance: 98.0,
            initial_health: None,
            time_limit_s: None,
            initial_trust_rating: None,
            elapsed_s: None,
            ended_by: None,
            num_sites: None,
            health_loss: None,
            health_scored_pct: None,
            decision_costs: None,
            drone_concentration: None,
            threat_belief: None,
        })
    }

    fn event(name: &str) -> SessionData {
        SessionData::Event(EventRecord { name: name.into() })
    }

    fn records(data: Vec<SessionData>) -> Vec<Record<SessionData>> {
        data.into_iter()
            .enumerate()
            .map(|(i, d)| Record {
                seq: i as i64,
                kind: d.kind(),
                data: d,
            })
            .collect()
    }

    const NL: Strategy = Strategy::NonLearner;
    const NA: Strategy = Strategy::NonAdaptive;
    const AD: Strategy = Strategy::Adaptive;

    fn reasons(s: &SessionMissions) -> Vec<(u32, String)> {
        s.excluded()
            .map(|(m, e)| (m.mission, e.to_string()))
            .collect()
    }

    #[test]
    fn a_clean_session_keeps_every_mission() {
        let s = missions(&records(vec![
            trial(0, NL, 0, true),
            trial(0, NL, 1, false),
            summary(0, NL, 2, 1),
            trial(1, AD, 0, true),
        ]));
        assert_eq!(s.attempt, 0);
        assert_eq!(reasons(&s), vec![]);
        let kept: Vec<(u32, usize)> = s.kept().map(|(m, x)| (m.mission, x.agreements)).collect();
        assert_eq!(kept, vec![(0, 1), (1, 1)]);
        // w = 0.5, health 100%, 60 s of 1500 = 4%: 0.5 * 100 + 0.5 * 96 = 98.
        assert_eq!(
            s.missions[0].measures.as_ref().unwrap().performance,
            Some(98.0)
        );
        assert_eq!(s.missions[1].measures.as_ref().unwrap().performance, None);
    }

    #[test]
    fn each_rule_excludes_with_its_reason() {
        let s = missions(&records(vec![
            trial(0, NL, 0, true),
            trial(0, AD, 1, true),
            trial(1, NA, 0, true),
            trial(1, NA, 0, true),
            trial(2, AD, 0, true),
            summary(2, AD, 2, 1),
            summary(3, NL, 0, 0),
        ]));
        assert_eq!(
            reasons(&s),
            vec![
                (
                    0,
                    "trials of several strategies (non-learner, adaptive)".to_string()
                ),
                (1, "site 0 played twice (records seq 2 and 3)".to_string()),
                (
                    2,
                    "the mission_summary's sites is 2 but the trials' is 1".to_string()
                ),
                (3, "a mission_summary but no trials".to_string()),
            ]
        );
        assert_eq!(s.missions[0].strategy, None);
        assert_eq!(s.missions[3].strategy, Some(NL));
        let codes: Vec<&str> = s.excluded().map(|(_, e)| e.code()).collect();
        assert_eq!(
            codes,
            [
                "mixed_strategies",
                "repeated_site",
                "summary_contradicts_trials",
                "no_trials"
            ]
        );
    }

    #[test]
    fn a_summary_contradicting_strategy_or_agreements() {
        let s = missions(&records(vec![
            trial(0, NL, 0, true),
            summary(0, AD, 1, 1),
            trial(1, NA, 0, false),
            summary(1, NA, 1, 1),
        ]));
        assert_eq!(
            reasons(&s),
            vec![
                (
                    0,
                    "the mission_summary's strategy is adaptive but the trials' is non-learner"
                        .to_string()
                ),
                (
                    1,
                    "the mission_summary's agreements is 1 but the trials' is 0".to_string()
                ),
            ]
        );
    }

    #[test]
    fn a_repeated_strategy_excludes_every_mission_with_it() {
        let s = missions(&records(vec![
            trial(0, AD, 0, true),
            trial(1, NL, 0, true),
            trial(2, AD, 0, true),
        ]));
        let why = "strategy adaptive in more than one mission (missions 0, 2)".to_string();
        assert_eq!(reasons(&s), vec![(0, why.clone()), (2, why)]);
        assert_eq!(s.kept().count(), 1);
    }

    #[test]
    fn a_restart_counts_the_last_attempt_only() {
        // Attempt 0 played site 0 of mission 0; the restart played it again: no repeated site.
        let s = missions(&records(vec![
            trial(0, NL, 0, false),
            summary(1, AD, 5, 5),
            event(analysis::RESTART_EVENT),
            trial(0, NL, 0, true),
        ]));
        assert_eq!(s.attempt, 1);
        assert_eq!(reasons(&s), vec![]);
        assert_eq!(
            s.missions.len(),
            1,
            "the earlier attempt's summary is not read"
        );
        assert_eq!(s.missions[0].measures.as_ref().unwrap().agreements, 1);
    }

    #[test]
    fn unmeasurable_missions_are_excluded_not_dropped() {
        let mut t = trial(0, NL, 0, true);
        if let SessionData::Trial(t) = &mut t {
            t.health_before = 0.0;
            t.health_after = 0.0;
        }
        let s = missions(&records(vec![t]));
        let (_, e) = s.excluded().next().unwrap();
        assert_eq!(e.code(), "unmeasurable");
        assert!(
            e.to_string()
                .starts_with("measures undefined: invalid `initial_health`")
        );
    }

    fn questionnaire(answers: &[(f64, f64)]) -> SessionData {
        let items = answers
            .iter()
            .enumerate()
            .map(|(i, (value, expected))| {
                serde_json::json!({"id": format!("attn_{i}"), "value": value,
                    "attention": {"expected": expected, "passed": value == expected}})
            })
            .collect::<Vec<_>>();
        let q = serde_json::json!({"instrument": "custom", "items": items});
        SessionData::deserialize(RecordKind::Questionnaire, &q, "data").unwrap()
    }

    #[test]
    fn attention_checks_of_the_last_attempt_are_counted() {
        let s = missions(&records(vec![
            questionnaire(&[(1.0, 2.0)]),
            event(analysis::RESTART_EVENT),
            questionnaire(&[(2.0, 2.0), (3.0, 4.0)]),
            questionnaire(&[(5.0, 1.0)]),
        ]));
        assert_eq!(
            s.attention,
            AttentionTally {
                checks: 3,
                failed: 2
            },
            "the first attempt's failed check is not counted"
        );
        assert_eq!(missions(&[]).attention, AttentionTally::default());
    }

    #[test]
    fn a_questionnaire_is_validated_when_read() {
        let text = r#"{"instrument": "custom", "items": [{"id": "a", "value": 2,
            "attention": {"expected": 4, "passed": true}}]}"#;
        let de = &mut serde_json::Deserializer::from_str(text);
        let e =
            SessionData::deserialize(RecordKind::Questionnaire, de, "records[1].data").unwrap_err();
        assert_eq!(e.field, "records[1].data.items[0].attention.passed");
    }

    #[test]
    fn deserialize_names_the_field_under_the_prefix() {
        let text = r#"{"name": ""}"#;
        let de = &mut serde_json::Deserializer::from_str(text);
        let e = SessionData::deserialize(RecordKind::Event, de, "records[2].data").unwrap_err();
        assert_eq!(e.field, "records[2].data.name");
        let de = &mut serde_json::Deserializer::from_str(r#"{"mission": 0}"#);
        let e = SessionData::deserialize(RecordKind::Trial, de, "data").unwrap_err();
        assert_eq!(e.field, "data.strategy");
    }
}
