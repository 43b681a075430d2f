//! `trustaware analyze`'s report, built from the collector's export (docs/analysis.md): which
//! sessions are analyzed, each participant's measures per strategy (the four of the missions,
//! the post-mission questionnaires' scores, [`crate::scoring`]), and per measure the
//! descriptives and tests ([`crate::stats`]); the pre-study scores as descriptives. The CLI
//! only parses its flags into [`Options`] and renders the [`Report`]; the JSON output is the
//! report serialized.
//!
//! | module | concern |
//! |---|---|
//! | [`input`] | the export's model; each session's records typed, validated and through [`crate::session::missions`], the pipeline the export's `missions` table runs too |
//! | this one | the filters, the measures, the tests, the report's shape |
//!
//! Native, and in the browser's separate analysis module (the `analysis` feature), as
//! [`crate::stats`] is.

pub mod format;
pub mod html;
pub mod input;

use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use crate::analysis::MissionMeasures;
use crate::scoring::{self, MissingRule};
use crate::stats::{self, Pairwise, RmAnova};
use crate::strategy::Strategy;

#[cfg(doc)]
use crate::session::Exclusion;

pub use input::{Session, SiteObservation, parse};

/// Why no report could be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReportError {
    /// The input or the options are wrong (the CLI exits 2).
    #[error("{0}")]
    Input(String),
    /// A test failed on data that passed every check (the CLI exits 1).
    #[error("{measure}: {error}")]
    Stats {
        /// The measure.
        measure: String,
        /// What the statistics refused.
        error: stats::StatsError,
    },
}

/// Which sessions are analyzed, and how questionnaires are scored.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    /// Keep sessions a simulated participant drove.
    pub include_simulated: bool,
    /// Keep sessions not marked completed.
    pub include_incomplete: bool,
    /// Analyze only this `study_id` (required when the export holds more than one).
    pub study: Option<String>,
    /// Refuse an analyzed session with an excluded mission instead of reporting it.
    pub strict: bool,
    /// The questionnaires' missing-item rule.
    pub missing: MissingRule,
}

// ---- measures ----------------------------------------------------------------------------

/// The four measures of a mission's trials.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Mean of the post-site trust ratings.
    AverageTrust,
    /// The mission's last rating.
    EndTrust,
    /// Sites where the recommendation was followed.
    Agreements,
    /// `w * health left % + (1 - w) * (100 - time spent %)`.
    Performance,
}

impl Measure {
    /// The four, in the report's order.
    pub const ALL: [Measure; 4] = [
        Measure::AverageTrust,
        Measure::EndTrust,
        Measure::Agreements,
        Measure::Performance,
    ];

    /// The name in JSON and CSV.
    pub fn name(self) -> &'static str {
        match self {
            Measure::AverageTrust => "average_trust",
            Measure::EndTrust => "end_trust",
            Measure::Agreements => "agreements",
            Measure::Performance => "performance",
        }
    }

    /// The name in the text.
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

    /// Its value in a mission.
    pub fn of(self, m: &MissionMeasures) -> Option<f64> {
        match self {
            Measure::AverageTrust => m.average_trust,
            Measure::EndTrust => m.end_trust,
            Measure::Agreements => Some(m.agreements as f64),
            Measure::Performance => m.performance,
        }
    }
}

/// The measures the paper's table has beyond the missions' four, in its order, then each
/// NASA-TLX dimension (`tlx_*`) as its items come, then any other post-mission score (a
/// custom instrument's) as first met.
const QUESTIONNAIRE_MEASURES: [&str; 3] = ["muir_trust", "reliance_intentions", "workload"];

/// A questionnaire measure's name in the text.
fn questionnaire_label(name: &str) -> String {
    match name {
        "muir_trust" => "Muir trust".into(),
        "reliance_intentions" => "Reliance intentions".into(),
        "workload" => "Workload (raw TLX)".into(),
        _ => match name.strip_prefix("tlx_") {
            Some(dim) => format!("TLX {dim}"),
            None => name.into(),
        },
    }
}

// ---- output ------------------------------------------------------------------------------

/// Sessions not analyzed, by why.
#[derive(Serialize)]
pub struct Skipped {
    /// Of another `study_id`.
    pub other_study: usize,
    /// Driven by a simulated participant.
    pub simulated: usize,
    /// Not marked completed.
    pub incomplete: usize,
    /// Excluded by the researcher (listed in [`Report::excluded_sessions`]).
    pub excluded: usize,
}

/// A session the researcher excluded in the collector's console.
#[derive(Serialize)]
pub struct ExcludedSession {
    /// The session.
    pub session_id: String,
    /// `participant.id`.
    pub participant_id: Option<String>,
    /// The reason the researcher gave.
    pub reason: String,
}

/// A measure's mean and SD under one strategy.
#[derive(Serialize)]
pub struct Descriptive {
    /// The strategy.
    pub strategy: &'static str,
    /// Mean over the measure's participants.
    pub mean: f64,
    /// SD (`n - 1`).
    pub sd: f64,
    /// Standard error of the mean, `sd / sqrt(n)`.
    pub se: f64,
    /// The mean's 95% interval (t with `n - 1` df), low end: the bar chart's error bar.
    pub ci_low: f64,
    /// High end.
    pub ci_high: f64,
}

/// The test to report.
#[derive(Serialize)]
pub struct Reported {
    /// `greenhouse-geisser` or `none`.
    pub correction: &'static str,
    /// Its numerator df.
    pub df_condition: f64,
    /// Its denominator df.
    pub df_error: f64,
    /// Its p.
    pub p: f64,
}

/// One pairwise comparison, `a - b`.
#[derive(Serialize)]
pub struct PairOut {
    /// The first strategy.
    pub a: &'static str,
    /// The second.
    pub b: &'static str,
    /// Pairs.
    pub n: usize,
    /// `mean(a - b)`.
    pub mean_difference: f64,
    /// `sd(a - b)`.
    pub sd_difference: f64,
    /// Standard error of the mean difference.
    pub se: f64,
    /// Bonferroni-adjusted 95% interval of the mean difference, low end.
    pub ci_low: f64,
    /// High end.
    pub ci_high: f64,
    /// The paired t.
    pub t: f64,
    /// Its df.
    pub df: f64,
    /// Two-sided, uncorrected.
    pub p: f64,
    /// Bonferroni-corrected.
    pub p_bonferroni: f64,
    /// Cohen's `d_z`.
    pub d_z: f64,
}

impl PairOut {
    fn new(p: &Pairwise) -> Self {
        PairOut {
            a: Strategy::ALL[p.a].name(),
            b: Strategy::ALL[p.b].name(),
            n: p.test.n,
            mean_difference: p.test.mean_difference,
            sd_difference: p.test.sd_difference,
            se: p.test.se,
            ci_low: p.ci_low,
            ci_high: p.ci_high,
            t: p.test.t,
            df: p.test.df,
            p: p.test.p,
            p_bonferroni: p.p_bonferroni,
            d_z: p.test.d_z,
        }
    }
}

/// One measure's descriptives and tests.
#[derive(Serialize)]
pub struct MeasureResult {
    /// The name (`average_trust`, `muir_trust`, `tlx_mental`).
    pub measure: String,
    /// The name in words.
    pub label: String,
    /// Decimals of its values in the text.
    #[serde(skip)]
    pub decimals: usize,
    /// Participants in this measure's analysis.
    pub n: usize,
    /// Participants with all three strategies but no value of this measure in one of them
    /// (no trust ratings; no reported preference for performance; a questionnaire not
    /// answered, or too few of its items).
    pub excluded_missing_value: usize,
    /// Per strategy.
    pub descriptives: Vec<Descriptive>,
    /// `None` with fewer than two participants.
    pub anova: Option<RmAnova>,
    /// The test to report.
    pub reported: Option<Reported>,
    /// Bonferroni-corrected pairwise comparisons.
    pub pairwise: Vec<PairOut>,
}

/// One pre-study score over the participants analyzed.
#[derive(Serialize)]
pub struct PreStudyScore {
    /// `<instrument>` or `<instrument>_<subscale>` ([`crate::scoring`]).
    pub measure: String,
    /// Participants with the score.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Their SD (`n - 1`).
    pub sd: f64,
}

/// One analyzed session's measures.
#[derive(Serialize)]
pub struct ParticipantOut {
    /// The session.
    pub session_id: String,
    /// The platform's participant id.
    pub participant_id: Option<String>,
    /// `None` for an excluded participant's missing strategy.
    pub average_trust: [Option<f64>; 3],
    /// As `average_trust`.
    pub end_trust: [Option<f64>; 3],
    /// As `average_trust`.
    pub agreements: [Option<f64>; 3],
    /// As `average_trust`.
    pub performance: [Option<f64>; 3],
    /// Each post-mission questionnaire score per strategy.
    pub questionnaires: BTreeMap<String, [Option<f64>; 3]>,
    /// Each pre-study score (`None` when too few items were answered).
    pub pre_study: BTreeMap<String, Option<f64>>,
    /// The trust rating after each site (index: 0-based site) per strategy; `None` for a
    /// site without a rating or a trial.
    pub trust_by_site: [Vec<Option<f64>>; 3],
    /// Has a mission of every strategy.
    pub included: bool,
}

/// One site under one strategy, over the participants in the tests.
#[derive(Serialize)]
pub struct SitePoint {
    /// 0-based site index.
    pub site: u32,
    /// Participants with a trial at this site.
    pub n: usize,
    /// The share of them who followed the recommendation.
    pub agreement_rate: f64,
    /// Participants who rated trust after this site.
    pub n_rated: usize,
    /// The mean of their ratings (0-1).
    pub trust_mean: f64,
    /// Their SD (`n - 1`): the figure's band is mean ± SD.
    pub trust_sd: f64,
}

/// One strategy's sites.
#[derive(Serialize)]
pub struct StrategySites {
    /// The strategy.
    pub strategy: &'static str,
    /// Its sites, by index.
    pub sites: Vec<SitePoint>,
}

/// A mission of an analyzed session that the pipeline excluded.
#[derive(Serialize)]
pub struct ExcludedMission {
    /// The session.
    pub session_id: String,
    /// Its position.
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
    /// The session.
    pub session_id: String,
    /// Attention-check items answered in the session's last attempt.
    pub checks: u32,
    /// Of those, the ones not answered as expected.
    pub failed: u32,
}

/// The whole report (docs/analysis.md, "Output").
#[derive(Serialize)]
pub struct Report {
    /// The study analyzed.
    pub study_id: Option<String>,
    /// Sessions in the export.
    pub sessions_in_export: usize,
    /// Sessions skipped, by why.
    pub skipped_sessions: Skipped,
    /// Sessions of the study the researcher excluded, with the reason (skipped whatever else
    /// holds for them).
    pub excluded_sessions: Vec<ExcludedSession>,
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
    /// The questionnaires' missing-item rule.
    pub missing_item_rule: MissingRule,
    /// The strategies, the order of every per-strategy array.
    pub strategies: [&'static str; 3],
    /// The missions' four measures, then the post-mission questionnaires' scores.
    pub measures: Vec<MeasureResult>,
    /// The pre-study scores of the participants in the tests (those with every strategy).
    pub pre_study: Vec<PreStudyScore>,
    /// Trust and agreement per site, per strategy, over the participants in the tests.
    pub per_site: Vec<StrategySites>,
    /// Each analyzed session's measures.
    pub per_participant: Vec<ParticipantOut>,
}

// ---- building ----------------------------------------------------------------------------

/// A session's kept measures per strategy, in [`Strategy::ALL`] order. The pipeline excludes
/// every mission of a strategy played twice, so there is at most one each.
fn by_strategy(s: &Session) -> [Option<&MissionMeasures>; 3] {
    Strategy::ALL.map(|k| s.missions.kept().map(|(_, m)| m).find(|m| m.strategy == k))
}

/// A session's kept missions' trials per strategy, as [`by_strategy`].
fn observations(s: &Session) -> [&[SiteObservation]; 3] {
    by_strategy(s).map(|m| {
        m.and_then(|m| s.sites.get(&m.mission))
            .map_or(&[][..], Vec::as_slice)
    })
}

/// Each site's count, agreements and ratings under strategy `k`.
#[derive(Default)]
struct SiteTally {
    n: usize,
    followed: usize,
    ratings: Vec<f64>,
}

fn per_site(included: &[&Session]) -> Vec<StrategySites> {
    (0..3)
        .map(|k| {
            let mut at: BTreeMap<u32, SiteTally> = BTreeMap::new();
            for o in included.iter().flat_map(|s| observations(s)[k]) {
                let t = at.entry(o.site).or_default();
                t.n += 1;
                t.followed += usize::from(o.followed);
                t.ratings.extend(o.trust_rating);
            }
            let sites = at
                .into_iter()
                .map(|(site, t)| {
                    let (trust_mean, trust_sd) = stats::mean_sd(&t.ratings);
                    SitePoint {
                        site,
                        n: t.n,
                        agreement_rate: t.followed as f64 / t.n as f64,
                        n_rated: t.ratings.len(),
                        trust_mean,
                        trust_sd,
                    }
                })
                .collect();
            StrategySites {
                strategy: Strategy::ALL[k].name(),
                sites,
            }
        })
        .collect()
}

/// A session's rating after each site per strategy, indexed by site.
fn trust_by_site(s: &Session) -> [Vec<Option<f64>>; 3] {
    observations(s).map(|obs| {
        let len = obs.last().map_or(0, |o| o.site as usize + 1);
        let mut out = vec![None; len];
        for o in obs {
            out[o.site as usize] = o.trust_rating;
        }
        out
    })
}

fn has_all(s: &Session) -> bool {
    by_strategy(s).iter().all(Option::is_some)
}

/// One session's questionnaire scores: per-mission ones by strategy (of the kept mission at
/// the record's position), pre-study ones alone. A score met again (an instrument answered
/// twice) takes its last value.
struct Scores {
    per_strategy: BTreeMap<String, [Option<f64>; 3]>,
    pre_study: BTreeMap<String, Option<f64>>,
    /// Per-mission score names in the order met.
    order: Vec<String>,
}

fn session_scores(s: &Session, rule: MissingRule) -> Scores {
    let missions = by_strategy(s);
    let mut out = Scores {
        per_strategy: BTreeMap::new(),
        pre_study: BTreeMap::new(),
        order: Vec::new(),
    };
    for q in &s.questionnaires {
        let scores = scoring::score(q, rule);
        let Some(mission) = q.mission else {
            for sc in scores {
                out.pre_study.insert(sc.name, sc.value);
            }
            continue;
        };
        let Some(k) = missions
            .iter()
            .position(|m| m.is_some_and(|m| m.mission == mission))
        else {
            continue; // a mission excluded or never played: its participant is excluded
        };
        for sc in scores {
            if !out.order.contains(&sc.name) {
                out.order.push(sc.name.clone());
            }
            out.per_strategy.entry(sc.name).or_insert([None; 3])[k] = sc.value;
        }
    }
    out
}

/// The post-mission measures met, in the report's order ([`QUESTIONNAIRE_MEASURES`], then
/// `tlx_*`, then the rest).
fn questionnaire_measures(scores: &[Scores]) -> Vec<String> {
    let mut met: Vec<String> = Vec::new();
    for name in scores.iter().flat_map(|s| &s.order) {
        if !met.contains(name) {
            met.push(name.clone());
        }
    }
    let rank = |n: &String| {
        QUESTIONNAIRE_MEASURES
            .iter()
            .position(|m| m == n)
            .unwrap_or(if n.starts_with("tlx_") { 3 } else { 4 })
    };
    met.sort_by_key(rank); // stable: first met within a rank
    met
}

/// One measure's descriptives and tests from each participant's values per strategy
/// (listwise: a participant missing one is left out).
pub fn analyze_measure(
    name: String,
    label: String,
    decimals: usize,
    values: &[[Option<f64>; 3]],
) -> Result<MeasureResult, ReportError> {
    let rows: Vec<Vec<f64>> = values
        .iter()
        .filter_map(|v| v.iter().copied().collect::<Option<Vec<f64>>>())
        .collect();
    let n = rows.len();
    let descriptives = (0..3)
        .map(|k| {
            let col: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            let (mean, sd) = stats::mean_sd(&col);
            let (se, ci_low, ci_high) = stats::mean_interval(&col);
            Descriptive {
                strategy: Strategy::ALL[k].name(),
                mean,
                sd,
                se,
                ci_low,
                ci_high,
            }
        })
        .collect();
    let refused = |error| ReportError::Stats {
        measure: name.clone(),
        error,
    };
    let (anova, pairwise) = if n >= 2 {
        let a = stats::rm_anova(&rows).map_err(refused)?;
        let p = stats::pairwise_paired_t(&rows).map_err(refused)?;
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
        measure: name,
        label,
        decimals,
        n,
        excluded_missing_value: values.len() - n,
        descriptives,
        anova,
        reported,
        pairwise,
    })
}

/// The study to analyze: `--study`'s, else the export's only one.
fn choose_study(
    sessions: &[Session],
    study: Option<&String>,
) -> Result<Option<String>, ReportError> {
    let studies: BTreeSet<&str> = sessions.iter().map(|s| s.study_id.as_str()).collect();
    let list = || studies.iter().copied().collect::<Vec<_>>().join(", ");
    match study {
        Some(id) if !studies.contains(id.as_str()) => Err(ReportError::Input(format!(
            "invalid --study: `{id}` is not in the export (it holds: {})",
            list()
        ))),
        Some(id) => Ok(Some(id.clone())),
        None if studies.len() > 1 => Err(ReportError::Input(format!(
            "the export holds several studies ({}); choose one with --study",
            list()
        ))),
        None => Ok(studies.iter().next().map(|s| s.to_string())),
    }
}

fn pre_study_scores(included: &[&Scores]) -> Vec<PreStudyScore> {
    let names: BTreeSet<&String> = included.iter().flat_map(|s| s.pre_study.keys()).collect();
    names
        .into_iter()
        .map(|name| {
            let values: Vec<f64> = included
                .iter()
                .filter_map(|s| s.pre_study.get(name).copied().flatten())
                .collect();
            let (mean, sd) = stats::mean_sd(&values);
            PreStudyScore {
                measure: name.clone(),
                n: values.len(),
                mean,
                sd,
            }
        })
        .collect()
}

/// Parses the export `text` and builds its report: what the CLI and the browser's analysis
/// module (`crate/src/wasm_analysis/`) both run.
pub fn analyze(text: &str, options: &Options) -> Result<Report, ReportError> {
    let sessions = parse(text).map_err(|e| ReportError::Input(e.message()))?;
    build(&sessions, options)
}

/// The report of `sessions` under `options`.
pub fn build(sessions: &[Session], options: &Options) -> Result<Report, ReportError> {
    let study_id = choose_study(sessions, options.study.as_ref())?;
    let mut skipped = Skipped {
        other_study: 0,
        simulated: 0,
        incomplete: 0,
        excluded: 0,
    };
    let mut kept: Vec<&Session> = Vec::new();
    let mut excluded_sessions = Vec::new();
    for s in sessions {
        if Some(&s.study_id) != study_id.as_ref() {
            skipped.other_study += 1;
        } else if let Some(reason) = &s.excluded {
            skipped.excluded += 1;
            excluded_sessions.push(ExcludedSession {
                session_id: s.session_id.clone(),
                participant_id: s.participant_id.clone(),
                reason: reason.clone(),
            });
        } else if s.simulated && !options.include_simulated {
            skipped.simulated += 1;
        } else if !s.completed && !options.include_incomplete {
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
    if options.strict
        && let Some(x) = excluded_missions.first()
    {
        return Err(ReportError::Input(format!(
            "--strict: session {} mission {}: {} ({} excluded in all)",
            x.session_id,
            x.mission,
            x.reason,
            excluded_missions.len()
        )));
    }
    let scores: Vec<Scores> = kept
        .iter()
        .map(|s| session_scores(s, options.missing))
        .collect();
    let included: Vec<usize> = (0..kept.len()).filter(|&i| has_all(kept[i])).collect();
    let mut measures = Vec::new();
    for m in Measure::ALL {
        let values: Vec<[Option<f64>; 3]> = included
            .iter()
            .map(|&i| by_strategy(kept[i]).map(|x| x.and_then(|x| m.of(x))))
            .collect();
        measures.push(analyze_measure(
            m.name().into(),
            m.label().into(),
            m.decimals(),
            &values,
        )?);
    }
    for name in questionnaire_measures(&scores) {
        let values: Vec<[Option<f64>; 3]> = included
            .iter()
            .map(|&i| {
                scores[i]
                    .per_strategy
                    .get(&name)
                    .copied()
                    .unwrap_or([None; 3])
            })
            .collect();
        let label = questionnaire_label(&name);
        measures.push(analyze_measure(name, label, 2, &values)?);
    }
    let included_scores: Vec<&Scores> = included.iter().map(|&i| &scores[i]).collect();
    let pre_study = pre_study_scores(&included_scores);
    let included_sessions: Vec<&Session> = included.iter().map(|&i| kept[i]).collect();
    let per_participant = kept
        .iter()
        .zip(scores)
        .map(|(s, sc)| {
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
                questionnaires: sc.per_strategy,
                pre_study: sc.pre_study,
                trust_by_site: trust_by_site(s),
                included: has_all(s),
            }
        })
        .collect();
    Ok(Report {
        study_id,
        failed_attention_checks: failed_attention(&kept),
        repeated_participants: repeated_participants(&kept),
        restarted_sessions: kept
            .iter()
            .filter(|s| s.missions.attempt > 0)
            .map(|s| s.session_id.clone())
            .collect(),
        sessions_in_export: sessions.len(),
        skipped_sessions: skipped,
        excluded_sessions,
        participants: kept.len(),
        excluded_missing_strategy: kept.len() - included.len(),
        excluded_missions,
        missing_item_rule: options.missing,
        strategies: Strategy::ALL.map(Strategy::name),
        measures,
        pre_study,
        per_site: per_site(&included_sessions),
        per_participant,
    })
}

fn repeated_participants(kept: &[&Session]) -> Vec<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for s in kept {
        if let Some(id) = &s.participant_id {
            let key = format!("{}:{id}", s.platform.as_deref().unwrap_or(""));
            *seen.entry(key).or_default() += 1;
        }
    }
    seen.into_iter()
        .filter(|(_, n)| *n > 1)
        .map(|(k, _)| k)
        .collect()
}

fn failed_attention(kept: &[&Session]) -> Vec<FailedAttention> {
    kept.iter()
        .filter(|s| s.missions.attention.failed > 0)
        .map(|s| FailedAttention {
            session_id: s.session_id.clone(),
            checks: s.missions.attention.checks,
            failed: s.missions.attention.failed,
        })
        .collect()
}
