//! Which sessions are analyzed, and per measure the descriptives and tests.

use std::collections::BTreeMap;

use serde::Serialize;
use trustaware::analysis::MissionMeasures;
use trustaware::stats::{self, Pairwise, RmAnova};
use trustaware::strategy::Strategy;

#[cfg(doc)]
use trustaware::session::Exclusion;

use super::AnalyzeArgs;
use super::input::Session;
use crate::cli::CliError;

// ---- measures ----------------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    AverageTrust,
    EndTrust,
    Agreements,
    Performance,
}

impl Measure {
    pub const ALL: [Measure; 4] = [
        Measure::AverageTrust,
        Measure::EndTrust,
        Measure::Agreements,
        Measure::Performance,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Measure::AverageTrust => "average_trust",
            Measure::EndTrust => "end_trust",
            Measure::Agreements => "agreements",
            Measure::Performance => "performance",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Measure::AverageTrust => "Average trust",
            Measure::EndTrust => "End-of-mission trust",
            Measure::Agreements => "Agreements",
            Measure::Performance => "Performance",
        }
    }

    /// Decimals in the text table.
    pub fn decimals(self) -> usize {
        match self {
            Measure::AverageTrust | Measure::EndTrust => 2,
            Measure::Agreements | Measure::Performance => 1,
        }
    }

    pub fn of(self, m: &MissionMeasures) -> Option<f64> {
        match self {
            Measure::AverageTrust => m.average_trust,
            Measure::EndTrust => m.end_trust,
            Measure::Agreements => Some(m.agreements as f64),
            Measure::Performance => m.performance,
        }
    }
}

// ---- output ------------------------------------------------------------------------------

#[derive(Serialize)]
pub struct Skipped {
    pub other_study: usize,
    pub simulated: usize,
    pub incomplete: usize,
}

#[derive(Serialize)]
pub struct Descriptive {
    pub strategy: &'static str,
    pub mean: f64,
    pub sd: f64,
}

#[derive(Serialize)]
pub struct Reported {
    /// `greenhouse-geisser` or `none`.
    pub correction: &'static str,
    pub df_condition: f64,
    pub df_error: f64,
    pub p: f64,
}

#[derive(Serialize)]
pub struct PairOut {
    pub a: &'static str,
    pub b: &'static str,
    pub n: usize,
    pub mean_difference: f64,
    pub sd_difference: f64,
    pub t: f64,
    pub df: f64,
    pub p: f64,
    pub p_bonferroni: f64,
}

impl PairOut {
    fn new(p: &Pairwise) -> Self {
        PairOut {
            a: Strategy::ALL[p.a].name(),
            b: Strategy::ALL[p.b].name(),
            n: p.test.n,
            mean_difference: p.test.mean_difference,
            sd_difference: p.test.sd_difference,
            t: p.test.t,
            df: p.test.df,
            p: p.test.p,
            p_bonferroni: p.p_bonferroni,
        }
    }
}

#[derive(Serialize)]
pub struct MeasureResult {
    pub measure: &'static str,
    /// Participants in this measure's analysis.
    pub n: usize,
    /// Participants with all three strategies but no value of this measure in one of them
    /// (no trust ratings; no reported preference for performance).
    pub excluded_missing_value: usize,
    pub descriptives: Vec<Descriptive>,
    /// `None` with fewer than two participants.
    pub anova: Option<RmAnova>,
    pub reported: Option<Reported>,
    pub pairwise: Vec<PairOut>,
}

#[derive(Serialize)]
pub struct ParticipantOut {
    pub session_id: String,
    pub participant_id: Option<String>,
    /// `None` for an excluded participant's missing strategy.
    pub average_trust: [Option<f64>; 3],
    pub end_trust: [Option<f64>; 3],
    pub agreements: [Option<f64>; 3],
    pub performance: [Option<f64>; 3],
    /// Has a mission of every strategy.
    pub included: bool,
}

/// A mission of an analyzed session that the pipeline excluded.
#[derive(Serialize)]
pub struct ExcludedMission {
    pub session_id: String,
    pub mission: u32,
    /// `None` when its trials mix strategies.
    pub strategy: Option<&'static str>,
    /// [`Exclusion::code`].
    pub exclusion: &'static str,
    /// [`Exclusion`]'s `Display`: the words the export's `exclusion_reason` uses.
    pub reason: String,
}

/// A session's failed attention checks (questionnaire items with `attention`).
#[derive(Serialize)]
pub struct FailedAttention {
    pub session_id: String,
    /// Attention-check items answered in the session's last attempt.
    pub checks: u32,
    /// Of those, the ones not answered as expected.
    pub failed: u32,
}

#[derive(Serialize)]
pub struct Report {
    pub study_id: Option<String>,
    pub sessions_in_export: usize,
    pub skipped_sessions: Skipped,
    /// Sessions analyzed (after skipping), one participant each.
    pub participants: usize,
    /// Participants without a kept mission of each strategy, left out of every measure.
    pub excluded_missing_strategy: usize,
    /// Missions of analyzed sessions the pipeline excluded, with the reason.
    pub excluded_missions: Vec<ExcludedMission>,
    /// `platform:id` of participants with more than one analyzed session (each session is
    /// analyzed as its own participant; check these by hand).
    pub repeated_participants: Vec<String>,
    /// Sessions restarted without local state (another device): only their last attempt is
    /// analyzed.
    pub restarted_sessions: Vec<String>,
    /// Analyzed sessions that failed an attention check, with their counts (reported, not
    /// excluded: the study's own rule decides).
    pub failed_attention_checks: Vec<FailedAttention>,
    pub strategies: [&'static str; 3],
    pub measures: Vec<MeasureResult>,
    pub per_participant: Vec<ParticipantOut>,
}

/// A session's kept measures per strategy, in [`Strategy::ALL`] order. The pipeline excludes
/// every mission of a strategy played twice, so there is at most one each.
fn by_strategy(s: &Session) -> [Option<&MissionMeasures>; 3] {
    Strategy::ALL.map(|k| s.missions.kept().map(|(_, m)| m).find(|m| m.strategy == k))
}

fn has_all(s: &Session) -> bool {
    by_strategy(s).iter().all(Option::is_some)
}

fn analyze_measure(measure: Measure, included: &[&Session]) -> Result<MeasureResult, CliError> {
    let rows: Vec<Vec<f64>> = included
        .iter()
        .filter_map(|s| {
            by_strategy(s)
                .iter()
                .map(|m| m.and_then(|m| measure.of(m)))
                .collect::<Option<Vec<f64>>>()
        })
        .collect();
    let n = rows.len();
    let descriptives = (0..3)
        .map(|k| {
            let col: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            let (mean, sd) = stats::mean_sd(&col);
            Descriptive {
                strategy: Strategy::ALL[k].name(),
                mean,
                sd,
            }
        })
        .collect();
    let runtime = |e: stats::StatsError| CliError::Runtime(format!("{}: {e}", measure.name()));
    let (anova, pairwise) = if n >= 2 {
        let a = stats::rm_anova(&rows).map_err(runtime)?;
        let p = stats::pairwise_paired_t(&rows).map_err(runtime)?;
        (Some(a), p.iter().map(PairOut::new).collect())
    } else {
        (None, Vec::new())
    };
    let reported = anova.as_ref().map(|a| {
        let (df_condition, df_error, p) = a.reported();
        Reported {
            correction: if a.sphericity_violated {
                "greenhouse-geisser"
            } else {
                "none"
            },
            df_condition,
            df_error,
            p,
        }
    });
    Ok(MeasureResult {
        measure: measure.name(),
        n,
        excluded_missing_value: included.len() - n,
        descriptives,
        anova,
        reported,
        pairwise,
    })
}

/// The report of `sessions` under `args`' filters.
pub fn build(sessions: &[Session], args: &AnalyzeArgs) -> Result<Report, CliError> {
    let studies: std::collections::BTreeSet<&str> =
        sessions.iter().map(|s| s.study_id.as_str()).collect();
    let study_id = match &args.study {
        Some(id) => {
            if !studies.contains(id.as_str()) {
                return Err(CliError::Input(format!(
                    "invalid --study: `{id}` is not in the export (it holds: {})",
                    studies.iter().copied().collect::<Vec<_>>().join(", ")
                )));
            }
            Some(id.clone())
        }
        None if studies.len() > 1 => {
            return Err(CliError::Input(format!(
                "the export holds several studies ({}); choose one with --study",
                studies.iter().copied().collect::<Vec<_>>().join(", ")
            )));
        }
        None => studies.iter().next().map(|s| s.to_string()),
    };
    let mut skipped = Skipped {
        other_study: 0,
        simulated: 0,
        incomplete: 0,
    };
    let mut kept: Vec<&Session> = Vec::new();
    for s in sessions {
        if Some(&s.study_id) != study_id.as_ref() {
            skipped.other_study += 1;
        } else if s.simulated && !args.include_simulated {
            skipped.simulated += 1;
        } else if !s.completed && !args.include_incomplete {
            skipped.incomplete += 1;
        } else {
            kept.push(s);
        }
    }
    let excluded_missions: Vec<ExcludedMission> = kept
        .iter()
        .flat_map(|s| {
            s.missions.excluded().map(|(m, e)| ExcludedMission {
                session_id: s.session_id.clone(),
                mission: m.mission,
                strategy: m.strategy.map(Strategy::name),
                exclusion: e.code(),
                reason: e.to_string(),
            })
        })
        .collect();
    if args.strict
        && let Some(x) = excluded_missions.first()
    {
        return Err(CliError::Input(format!(
            "--strict: session {} mission {}: {} ({} excluded in all)",
            x.session_id,
            x.mission,
            x.reason,
            excluded_missions.len()
        )));
    }
    let included: Vec<&Session> = kept.iter().copied().filter(|s| has_all(s)).collect();
    let measures = Measure::ALL
        .iter()
        .map(|m| analyze_measure(*m, &included))
        .collect::<Result<_, _>>()?;
    let per_participant = kept
        .iter()
        .map(|s| {
            let values = |m: Measure| -> [Option<f64>; 3] {
                by_strategy(s).map(|x| x.and_then(|x| m.of(x)))
            };
            ParticipantOut {
                session_id: s.session_id.clone(),
                participant_id: s.participant_id.clone(),
                average_trust: values(Measure::AverageTrust),
                end_trust: values(Measure::EndTrust),
                agreements: values(Measure::Agreements),
                performance: values(Measure::Performance),
                included: has_all(s),
            }
        })
        .collect();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for s in &kept {
        if let Some(id) = &s.participant_id {
            let key = format!("{}:{id}", s.platform.as_deref().unwrap_or(""));
            *seen.entry(key).or_default() += 1;
        }
    }
    let repeated_participants = seen
        .into_iter()
        .filter(|(_, n)| *n > 1)
        .map(|(k, _)| k)
        .collect();
    let restarted_sessions = kept
        .iter()
        .filter(|s| s.missions.attempt > 0)
        .map(|s| s.session_id.clone())
        .collect();
    let failed_attention_checks = kept
        .iter()
        .filter(|s| s.missions.attention.failed > 0)
        .map(|s| FailedAttention {
            session_id: s.session_id.clone(),
            checks: s.missions.attention.checks,
            failed: s.missions.attention.failed,
        })
        .collect();
    Ok(Report {
        study_id,
        failed_attention_checks,
        repeated_participants,
        restarted_sessions,
        sessions_in_export: sessions.len(),
        skipped_sessions: skipped,
        participants: kept.len(),
        excluded_missing_strategy: kept.len() - included.len(),
        excluded_missions,
        strategies: Strategy::ALL.map(Strategy::name),
        measures,
        per_participant,
    })
}
