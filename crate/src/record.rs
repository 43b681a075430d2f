//! The data schema: what each record a study session produces holds. The mission engine, the
//! wasm module, the page and the collector use these types, so there is one definition of each.
//!
//! A session posts a stream of [`Record`] envelopes `{seq, kind, data}`; `kind` picks the type of
//! `data`:
//!
//! | kind | data |
//! |---|---|
//! | `session_meta` | [`SessionMeta`]: platform ids, condition order, config hash, client |
//! | `trial` | [`TrialRecord`]: one site of one mission |
//! | `questionnaire` | [`QuestionnaireRecord`]: the answers to one instrument |
//! | `mission_summary` | [`MissionSummary`]: the page's per-mission measures |
//! | `event` | [`EventRecord`]: free-form paradata with a `name` |
//!
//! Every type but `event` rejects unknown fields, and each has a `validate()` whose error names
//! the offending field by its dotted path inside `data`.

use std::collections::BTreeMap;

use crate::error::{FieldError, check_range};
use crate::reward::Action;
use crate::strategy::{Beliefs, Recommendation, Strategy};
use crate::trust::TrustParams;
use serde::{Deserialize, Serialize};

/// What the agent believed when it recommended at a site.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct AgentBeliefsRecord {
    /// The agent's trust estimate (mean) at the site.
    pub trust_estimate: f64,
    /// `theta^hat` at the site.
    pub theta_hat: TrustParams,
    /// `w^hat_h` (posterior mean, or the robot's weight for the non-learner).
    pub health_weight_estimate: f64,
    /// The IRL posterior on the grid at the site.
    pub posterior: Vec<f64>,
    /// `w^r_h` it optimized.
    pub robot_health_weight: f64,
    /// `[Q(0), Q(1)]`.
    pub q: [f64; 2],
    /// How the trust fit behind `theta_hat` ended (absent before the first rating), so
    /// non-convergence in real data can be audited.
    #[serde(default)]
    pub fit: Option<FitDiagnostics>,
}

/// A recommendation with the beliefs behind it: what the wasm `Agent.recommend` returns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct RecommendationRecord {
    /// The recommendation.
    #[serde(flatten)]
    pub rec: Recommendation,
    /// What the agent believed when it made it.
    pub beliefs: AgentBeliefsRecord,
}

/// The end state of the last trust fit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct FitDiagnostics {
    /// Newton iterations.
    pub iterations: u32,
    /// Norm of the projected gradient at the end.
    pub gradient_norm: f64,
    /// Whether a stopping rule was met.
    pub converged: bool,
}

impl AgentBeliefsRecord {
    /// From a recommendation and the beliefs the agent held when it made it.
    pub fn new(rec: &Recommendation, beliefs: &Beliefs) -> Self {
        AgentBeliefsRecord {
            trust_estimate: rec.trust_estimate,
            theta_hat: beliefs.theta_hat,
            health_weight_estimate: rec.health_weight_estimate,
            posterior: beliefs.posterior.clone(),
            robot_health_weight: rec.robot_health_weight,
            q: rec.q,
            fit: beliefs.fit.map(|f| FitDiagnostics {
                iterations: f.iterations,
                gradient_norm: f.gradient_norm,
                converged: f.converged,
            }),
        }
    }
}

/// One site of one mission: kind `trial` in the collector.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct TrialRecord {
    /// Position of the mission in the session (0-based).
    pub mission: u32,
    /// The agent's strategy in this mission.
    pub strategy: Strategy,
    /// 0-based site index.
    pub site: u32,
    /// The drone's reading: the threat level it reported at the site, in `[0, 1]` (what the
    /// participant saw; [`crate::threat::Site::reading`]). Named `threat_level` before 0.2,
    /// which is still read, so older exports analyze unchanged; the simulations' threat level is
    /// the prior `d`.
    #[serde(alias = "threat_level")]
    pub reading: f64,
    /// Ground truth.
    pub threat: bool,
    /// `a^r`.
    pub recommendation: Action,
    /// `a^h`.
    pub action: Action,
    /// `a^h == a^r`.
    pub followed: bool,
    /// Health before the site.
    pub health_before: f64,
    /// Health after the site.
    pub health_after: f64,
    /// Mission seconds spent before the site.
    pub time_before_s: f64,
    /// Mission seconds spent after the site.
    pub time_after_s: f64,
    /// Milliseconds from the recommendation being shown to the choice (absent in simulation).
    #[serde(default)]
    pub response_time_ms: Option<f64>,
    /// The trust rating after the site, in `[0, 1]` (the 0-100 slider divided by 100).
    #[serde(default)]
    pub trust_rating: Option<f64>,
    /// What the agent believed.
    pub agent: AgentBeliefsRecord,
}

impl TrialRecord {
    /// Checks ranges and internal consistency; the error names the field.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("reading", self.reading, 0.0, 1.0)?;
        if self.followed != (self.action == self.recommendation) {
            return Err(FieldError::new(
                "followed",
                "must equal action == recommendation",
            ));
        }
        check_range("health_before", self.health_before, 0.0, 1e9)?;
        check_range("health_after", self.health_after, 0.0, self.health_before)?;
        check_range("time_before_s", self.time_before_s, 0.0, 1e9)?;
        check_range("time_after_s", self.time_after_s, self.time_before_s, 1e9)?;
        if let Some(rt) = self.response_time_ms {
            check_range("response_time_ms", rt, 0.0, 1e9)?;
        }
        if let Some(r) = self.trust_rating {
            check_range("trust_rating", r, 0.0, 1.0)?;
        }
        let a = &self.agent;
        check_range("agent.trust_estimate", a.trust_estimate, 0.0, 1.0)?;
        check_range(
            "agent.health_weight_estimate",
            a.health_weight_estimate,
            0.0,
            1.0,
        )?;
        check_range("agent.robot_health_weight", a.robot_health_weight, 0.0, 1.0)?;
        a.theta_hat
            .validate()
            .map_err(|e| FieldError::new(format!("agent.theta_hat.{}", e.field), e.to_string()))?;
        if a.posterior.is_empty() || a.posterior.len() > 10_001 {
            return Err(FieldError::new(
                "agent.posterior",
                "must have 1 to 10001 grid points",
            ));
        }
        for (i, p) in a.posterior.iter().enumerate() {
            check_range(&format!("agent.posterior[{i}]"), *p, 0.0, 1.0)?;
        }
        for (i, q) in a.q.iter().enumerate() {
            if !q.is_finite() {
                return Err(FieldError::new(format!("agent.q[{i}]"), "must be finite"));
            }
        }
        Ok(())
    }
}

/// The longest string accepted in an identifier-like field (ids, versions, hashes).
pub const MAX_ID_LEN: usize = 256;
/// The longest free-text string accepted (a questionnaire's text answer, a user agent).
pub const MAX_TEXT_LEN: usize = 4096;

fn check_str(field: &str, value: &str, min: usize, max: usize) -> Result<(), FieldError> {
    let n = value.chars().count();
    if n < min || n > max {
        return Err(FieldError::new(
            field,
            format!("must be {min} to {max} characters, got {n}"),
        ));
    }
    if value.chars().any(char::is_control) && max <= MAX_ID_LEN {
        return Err(FieldError::new(
            field,
            "must not contain control characters",
        ));
    }
    Ok(())
}

/// What a record's `data` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum RecordKind {
    /// [`SessionMeta`].
    SessionMeta,
    /// [`TrialRecord`].
    Trial,
    /// [`QuestionnaireRecord`].
    Questionnaire,
    /// [`MissionSummary`].
    MissionSummary,
    /// [`EventRecord`].
    Event,
}

impl RecordKind {
    /// All kinds.
    pub const ALL: [RecordKind; 5] = [
        RecordKind::SessionMeta,
        RecordKind::Trial,
        RecordKind::Questionnaire,
        RecordKind::MissionSummary,
        RecordKind::Event,
    ];

    /// The name on the wire (`session_meta`, `trial`, ...).
    pub fn name(self) -> &'static str {
        match self {
            RecordKind::SessionMeta => "session_meta",
            RecordKind::Trial => "trial",
            RecordKind::Questionnaire => "questionnaire",
            RecordKind::MissionSummary => "mission_summary",
            RecordKind::Event => "event",
        }
    }

    /// Parses [`RecordKind::name`].
    pub fn from_name(name: &str) -> Option<RecordKind> {
        RecordKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// The envelope of one record in a session's stream. `D` is the data: the typed record for the
/// page and the wasm module, a raw JSON value in the collector before it picks the type by
/// `kind`. Extra envelope fields (a client timestamp) are not part of this type; the collector
/// keeps them as sent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[cfg_attr(not(target_arch = "wasm32"), ts(rename = "RecordEnvelope"))]
pub struct Record<D> {
    /// Position in the session's stream, from 0; unique per session.
    #[cfg_attr(not(target_arch = "wasm32"), ts(type = "number"))]
    pub seq: i64,
    /// What `data` is.
    pub kind: RecordKind,
    /// The record itself.
    pub data: D,
}

impl<D> Record<D> {
    /// The largest `seq` accepted (2^53 - 1, exact in a JavaScript number).
    pub const MAX_SEQ: i64 = (1 << 53) - 1;

    /// Checks `seq` is in `[0, MAX_SEQ]`.
    pub fn validate_seq(&self) -> Result<(), FieldError> {
        if (0..=Self::MAX_SEQ).contains(&self.seq) {
            Ok(())
        } else {
            Err(FieldError::new(
                "seq",
                format!(
                    "must be an integer in [0, {}], got {}",
                    Self::MAX_SEQ,
                    self.seq
                ),
            ))
        }
    }
}

/// The browser window's inner size in CSS pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct WindowSize {
    /// `window.innerWidth`.
    pub width: u32,
    /// `window.innerHeight`.
    pub height: u32,
}

/// What the study page records in `session_meta.app_version` and shows in its footer: the
/// crate's version from `crate/Cargo.toml`, the one place it is set.
pub const WEB_APP_VERSION: &str = concat!("trustaware-web ", env!("CARGO_PKG_VERSION"));

/// Kind `session_meta`: who, in which order, with which build and config, on what client.
/// Sent once at the start of a session (again if something changes; the export uses the last).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct SessionMeta {
    /// The platform's URL parameters as they appeared (`PROLIFIC_PID`, `STUDY_ID`,
    /// `SESSION_ID`, `workerId`, `assignmentId`, `hitId`, `sona_id`, ...): name -> value.
    #[serde(default)]
    pub platform_ids: BTreeMap<String, String>,
    /// The three strategies in mission order (the collector's assignment).
    pub condition_order: [Strategy; 3],
    /// A hash of the study config the page ran with.
    #[serde(default)]
    pub config_hash: Option<String>,
    /// The page/wasm build version: [`WEB_APP_VERSION`] from the study page, the pilot's own
    /// name and version from `trustaware pilot`.
    pub app_version: String,
    /// `navigator.userAgent`.
    #[serde(default)]
    pub user_agent: Option<String>,
    /// The window size at the start.
    #[serde(default)]
    pub window: Option<WindowSize>,
    /// True when a simulated participant drove the page (`?simulate=1`).
    pub simulated: bool,
    /// The clock speed-up factor (`&speed=N`), 1 when absent.
    #[serde(default)]
    pub speed: Option<f64>,
    /// What the mission clock did while the page was hidden (the config's
    /// `mission.hidden_tab`); absent in sessions recorded before it was configurable.
    #[serde(default)]
    pub hidden_tab: Option<crate::study::HiddenTab>,
}

impl SessionMeta {
    /// Checks lengths, that the order is a permutation of the three strategies, and the speed.
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.platform_ids.len() > 32 {
            return Err(FieldError::new("platform_ids", "at most 32 entries"));
        }
        for (k, v) in &self.platform_ids {
            check_str(&format!("platform_ids.{k}"), k, 1, 64)?;
            check_str(&format!("platform_ids.{k}"), v, 0, MAX_ID_LEN)?;
        }
        for (i, s) in Strategy::ALL.iter().enumerate() {
            if !self.condition_order.contains(s) {
                return Err(FieldError::new(
                    format!("condition_order[{i}]"),
                    "must be a permutation of non-learner, non-adaptive, adaptive",
                ));
            }
        }
        if let Some(h) = &self.config_hash {
            check_str("config_hash", h, 1, MAX_ID_LEN)?;
        }
        check_str("app_version", &self.app_version, 1, MAX_ID_LEN)?;
        if let Some(ua) = &self.user_agent {
            check_str("user_agent", ua, 0, MAX_TEXT_LEN)?;
        }
        if let Some(speed) = self.speed {
            check_range("speed", speed, 1e-3, 1e6)?;
        }
        Ok(())
    }
}

/// The questionnaire (instrument) a [`QuestionnaireRecord`] answers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum Instrument {
    /// Demographics (age, gender, field of study, nationality, games, AI/ML familiarity).
    Demographics,
    /// Propensity to trust automation (pre-study).
    PropensityToTrust,
    /// Personality (pre-study).
    Personality,
    /// Decision-making style (pre-study).
    DecisionStyle,
    /// Muir's trust questionnaire after a mission (9 items, 0-100).
    MuirTrust,
    /// Reliance intentions after a mission (6 items, 7-point Likert).
    RelianceIntentions,
    /// NASA-TLX after a mission (5 dimensions).
    NasaTlx,
    /// Anything else a study config adds.
    Custom,
}

impl Instrument {
    /// The name on the wire.
    pub fn name(self) -> &'static str {
        match self {
            Instrument::Demographics => "demographics",
            Instrument::PropensityToTrust => "propensity_to_trust",
            Instrument::Personality => "personality",
            Instrument::DecisionStyle => "decision_style",
            Instrument::MuirTrust => "muir_trust",
            Instrument::RelianceIntentions => "reliance_intentions",
            Instrument::NasaTlx => "nasa_tlx",
            Instrument::Custom => "custom",
        }
    }

    /// Whether it is asked after each mission (and so needs `mission`).
    pub fn per_mission(self) -> bool {
        matches!(
            self,
            Instrument::MuirTrust | Instrument::RelianceIntentions | Instrument::NasaTlx
        )
    }
}

/// One answer: a number (slider, Likert point, age) or a string (a choice's value, free text).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(untagged)]
pub enum ItemValue {
    /// A numeric answer.
    Number(f64),
    /// A text or categorical answer.
    Text(String),
}

/// One item of a questionnaire.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct QuestionnaireItem {
    /// The item's id in the study config (`muir_1`, `age`), unique in the record.
    pub id: String,
    /// The answer; `null` when the participant skipped an optional item.
    pub value: Option<ItemValue>,
    /// The scale's lowest value, for numeric items.
    #[serde(default)]
    pub min: Option<f64>,
    /// The scale's highest value, for numeric items.
    #[serde(default)]
    pub max: Option<f64>,
    /// Milliseconds from the item being shown to the last change (paradata).
    #[serde(default)]
    pub response_time_ms: Option<f64>,
    /// Whether the item is reverse-keyed (score it as `min + max - value`), from the config.
    #[serde(default)]
    pub reverse: Option<bool>,
    /// The subscale the item belongs to (`extraversion`, `rational`), from the config.
    #[serde(default)]
    pub subscale: Option<String>,
    /// What the participant typed for a choice's "other" option (the config's `other: true`),
    /// when that option is the answer.
    #[serde(default)]
    pub other_text: Option<String>,
    /// The item is an attention check: the answer its config declares correct, and whether
    /// `value` is that answer.
    #[serde(default)]
    pub attention: Option<AttentionCheck>,
}

/// An attention check's result: the item's declared answer and whether it was given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct AttentionCheck {
    /// The answer the study config declares correct (a Likert point, a choice's value).
    pub expected: ItemValue,
    /// Whether the item's `value` is `expected` (a skipped check fails).
    pub passed: bool,
}

/// Kind `questionnaire`: the answers to one instrument.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct QuestionnaireRecord {
    /// Which instrument.
    pub instrument: Instrument,
    /// The mission (0-based position) it follows; required for per-mission instruments.
    #[serde(default)]
    pub mission: Option<u32>,
    /// The answers, in the order shown.
    pub items: Vec<QuestionnaireItem>,
    /// Milliseconds the page was shown.
    #[serde(default)]
    pub duration_ms: Option<f64>,
}

impl QuestionnaireRecord {
    /// Checks ids (unique, short), values (finite, within `min..=max`, text length), that a
    /// reverse-keyed item has `min`, `max` and a numeric answer, and that per-mission
    /// instruments name their mission.
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.instrument.per_mission() && self.mission.is_none() {
            return Err(FieldError::new(
                "mission",
                format!("is required for instrument {}", self.instrument.name()),
            ));
        }
        if let Some(m) = self.mission {
            check_range("mission", f64::from(m), 0.0, 99.0)?;
        }
        if self.items.is_empty() || self.items.len() > 500 {
            return Err(FieldError::new("items", "must have 1 to 500 items"));
        }
        let mut seen = std::collections::BTreeSet::new();
        for (i, item) in self.items.iter().enumerate() {
            let at = |f: &str| format!("items[{i}].{f}");
            check_str(&at("id"), &item.id, 1, 64)?;
            if !seen.insert(item.id.as_str()) {
                return Err(FieldError::new(
                    at("id"),
                    format!("duplicate id {:?}", item.id),
                ));
            }
            for (name, bound) in [("min", item.min), ("max", item.max)] {
                if let Some(b) = bound {
                    check_range(&at(name), b, -1e9, 1e9)?;
                }
            }
            match &item.value {
                Some(ItemValue::Number(v)) => {
                    let lo = item.min.unwrap_or(-1e9);
                    let hi = item.max.unwrap_or(1e9);
                    check_range(&at("value"), *v, lo, hi)?;
                }
                Some(ItemValue::Text(t)) => check_str(&at("value"), t, 0, MAX_TEXT_LEN)?,
                None => {}
            }
            if let Some(rt) = item.response_time_ms {
                check_range(&at("response_time_ms"), rt, 0.0, 1e9)?;
            }
            if let Some(sub) = &item.subscale {
                check_str(&at("subscale"), sub, 1, 64)?;
            }
            if item.reverse == Some(true) && (item.min.is_none() || item.max.is_none()) {
                return Err(FieldError::new(
                    at("reverse"),
                    "a reverse-keyed item needs min and max (it is scored as min + max - value)",
                ));
            }
            if item.reverse == Some(true) && matches!(item.value, Some(ItemValue::Text(_))) {
                return Err(FieldError::new(
                    at("value"),
                    "a reverse-keyed item's answer must be a number",
                ));
            }
            if let Some(other) = &item.other_text {
                check_str(&at("other_text"), other, 1, MAX_TEXT_LEN)?;
            }
            if let Some(check) = &item.attention {
                if let ItemValue::Text(t) = &check.expected {
                    check_str(&at("attention.expected"), t, 1, MAX_ID_LEN)?;
                }
                // `passed` is derived: one that contradicts the answer is a page's bug, and
                // would otherwise be exported as if it were a finding.
                let matches = item.value.as_ref() == Some(&check.expected);
                if check.passed != matches {
                    return Err(FieldError::new(
                        at("attention.passed"),
                        format!(
                            "must be {matches}: the answer {} the expected one",
                            if matches { "is" } else { "is not" }
                        ),
                    ));
                }
            }
        }
        if let Some(d) = self.duration_ms {
            check_range("duration_ms", d, 0.0, 1e10)?;
        }
        Ok(())
    }
}

/// Kind `mission_summary`: the measures of one mission as the page computed them
/// (docs/study.md). The export recomputes them from the trials
/// ([`crate::analysis`]); this record carries the reported preference and lets the two be
/// compared. Trust values are on the `[0, 1]` scale of [`TrialRecord::trust_rating`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct MissionSummary {
    /// Position of the mission in the session (0-based).
    pub mission: u32,
    /// The agent's strategy in it.
    pub strategy: Strategy,
    /// `w^pref_h`, the health weight the participant reported on the preference slider before
    /// the mission, in `[0, 1]` (not the agent's IRL estimate `w^hat_h`).
    pub reported_health_weight: f64,
    /// Mean of the post-site trust ratings.
    #[serde(default)]
    pub average_trust: Option<f64>,
    /// The last trust rating of the mission.
    #[serde(default)]
    pub end_trust: Option<f64>,
    /// Sites where the action followed the recommendation.
    pub agreements: u32,
    /// Sites played.
    pub sites: u32,
    /// Health left at the end, percent of the starting health.
    pub health_left_pct: f64,
    /// Mission time spent, percent of the time limit.
    pub time_spent_pct: f64,
    /// `w^pref_h * health_left_pct + (1 - w^pref_h) * (100 - time_spent_pct)`.
    pub performance: f64,
    /// Health at the start (defaults to the first trial's `health_before`).
    #[serde(default)]
    pub initial_health: Option<f64>,
    /// The mission clock's limit in seconds (the study config's, 1500 by default).
    #[serde(default)]
    pub time_limit_s: Option<f64>,
    /// The trust rating given before the first site (the agent's pre-mission rating), in
    /// `[0, 1]`.
    #[serde(default)]
    pub initial_trust_rating: Option<f64>,
    /// Mission seconds on the clock when the mission ended (past the last trial's
    /// `time_after_s` when the clock ran out while the participant was deciding).
    #[serde(default)]
    pub elapsed_s: Option<f64>,
    /// Why the mission ended.
    #[serde(default)]
    pub ended_by: Option<MissionEnd>,
    /// Sites in the mission (played or not); absent in summaries recorded before the score
    /// counted unsearched sites.
    #[serde(default)]
    #[cfg_attr(trustaware_size_probe, serde(skip))]
    pub num_sites: Option<u32>,
    /// Health lost to a threat met without the robot, which the score also charges for each
    /// site the clock left unsearched ([`crate::analysis::health_scored_pct`]).
    #[serde(default)]
    #[cfg_attr(trustaware_size_probe, serde(skip))]
    pub health_loss: Option<f64>,
    /// The health the score counts, percent of the starting health: `health_left_pct` less
    /// `health_loss` for every unsearched site, at least 0 (absent: as `health_left_pct`).
    #[serde(default)]
    #[cfg_attr(trustaware_size_probe, serde(skip))]
    pub health_scored_pct: Option<f64>,
    /// The decision costs the agent planned, learned and judged with (the study's one scale,
    /// [`crate::study::StudyMissions::decision_costs`]).
    #[serde(default)]
    #[cfg_attr(trustaware_size_probe, serde(skip))]
    pub decision_costs: Option<crate::reward::Costs>,
    /// The concentration `a + b` of the drone's reading distributions the mission's sites were
    /// drawn from (`crate::threat::SensorParams::from_concentration`; 32: the paper's).
    #[serde(default)]
    #[cfg_attr(trustaware_size_probe, serde(skip))]
    pub drone_concentration: Option<f64>,
    /// What the agent took a reading to mean.
    #[serde(default)]
    #[cfg_attr(trustaware_size_probe, serde(skip))]
    pub threat_belief: Option<crate::threat::ThreatBelief>,
}

/// Why a mission ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum MissionEnd {
    /// Every site was searched.
    Sites,
    /// The mission clock ran out.
    Clock,
}

impl MissionEnd {
    /// The name on the wire and in the export.
    pub fn name(self) -> &'static str {
        match self {
            MissionEnd::Sites => "sites",
            MissionEnd::Clock => "clock",
        }
    }
}

impl MissionSummary {
    /// Checks ranges; `agreements <= sites`.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("mission", f64::from(self.mission), 0.0, 99.0)?;
        if let Some(r) = self.initial_trust_rating {
            check_range("initial_trust_rating", r, 0.0, 1.0)?;
        }
        if let Some(e) = self.elapsed_s {
            check_range("elapsed_s", e, 0.0, 1e9)?;
        }
        check_range(
            "reported_health_weight",
            self.reported_health_weight,
            0.0,
            1.0,
        )?;
        if let Some(t) = self.average_trust {
            check_range("average_trust", t, 0.0, 1.0)?;
        }
        if let Some(t) = self.end_trust {
            check_range("end_trust", t, 0.0, 1.0)?;
        }
        check_range("sites", f64::from(self.sites), 0.0, 10_000.0)?;
        check_range(
            "agreements",
            f64::from(self.agreements),
            0.0,
            f64::from(self.sites),
        )?;
        check_range("health_left_pct", self.health_left_pct, 0.0, 100.0)?;
        check_range("time_spent_pct", self.time_spent_pct, 0.0, 1e4)?;
        check_range("performance", self.performance, -1e4, 100.0)?;
        if let Some(h) = self.initial_health {
            check_range("initial_health", h, 1e-9, 1e9)?;
        }
        if let Some(t) = self.time_limit_s {
            check_range("time_limit_s", t, 1e-9, 1e9)?;
        }
        if let Some(n) = self.num_sites {
            check_range("num_sites", f64::from(n), f64::from(self.sites), 10_000.0)?;
        }
        if let Some(h) = self.health_loss {
            check_range("health_loss", h, 0.0, 1e9)?;
        }
        if let Some(h) = self.health_scored_pct {
            check_range("health_scored_pct", h, 0.0, self.health_left_pct)?;
        }
        if let Some(c) = self.decision_costs {
            check_range("decision_costs.health", c.health, 0.0, 1e9)?;
            check_range("decision_costs.time", c.time, 0.0, 1e9)?;
        }
        if let Some(k) = self.drone_concentration {
            check_range(
                "drone_concentration",
                k,
                crate::threat::MIN_CONCENTRATION,
                crate::threat::MAX_CONCENTRATION,
            )?;
        }
        Ok(())
    }
}

/// Kind `event`: free-form paradata (a visibility change, a resize, a practice attempt).
/// Only `name` is required; every other field is kept as sent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(ts_rs::TS))]
pub struct EventRecord {
    /// What happened (`visibility_hidden`, `resize`, `practice_done`), 1 to 128 characters.
    pub name: String,
}

impl EventRecord {
    /// Checks the name.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_str("name", &self.name, 1, 128)
    }
}
