//! The collector's JSON export as the report reads it: every record typed and validated
//! ([`SessionData::deserialize`]), then each session through the library's pipeline
//! ([`crate::session::missions`]), the same one the export's `missions` table runs.

use std::collections::BTreeMap;

use serde::Deserialize;
use serde::de::IgnoredAny;
use serde_json::Value;
use serde_json::value::RawValue;

use crate::error::{FieldError, deserialize_at};
use crate::record::{QuestionnaireRecord, Record, RecordKind};
use crate::session::{self, SessionData, SessionMissions};

/// `{"sessions": [...]}` (GET /api/v1/export?format=json); other fields are ignored.
#[derive(Deserialize)]
struct Export {
    sessions: Vec<ExportSession>,
}

#[derive(Deserialize)]
struct ExportSession {
    session_id: String,
    study_id: String,
    #[serde(default)]
    participant: Value,
    completed: bool,
    /// The researcher's exclusion (the console): its reason; absent in older exports.
    #[serde(default)]
    exclusion_reason: Option<String>,
    /// The hash of the study config the page ran (`sha256:<hex>`); absent when it sent none.
    #[serde(default)]
    config_hash: Option<String>,
    records: Vec<ExportRecord>,
}

#[derive(Deserialize)]
struct ExportRecord {
    seq: i64,
    kind: RecordKind,
    /// Kept as its JSON text and typed record by record: a whole export as a `Value` tree
    /// took some 13 times the file's size in memory.
    data: Box<RawValue>,
}

/// One session of the export, its records through the pipeline.
pub struct Session {
    /// The collector's session id.
    pub session_id: String,
    /// The study it belongs to.
    pub study_id: String,
    /// `participant.id`.
    pub participant_id: Option<String>,
    /// `participant.platform`.
    pub platform: Option<String>,
    /// The session was marked completed.
    pub completed: bool,
    /// Excluded by the researcher in the collector's console, with this reason.
    pub excluded: Option<String>,
    /// The last `session_meta` says so, or `participant.simulated` is `true`.
    pub simulated: bool,
    /// The hash of the study config the session ran, as the page sent it when it began.
    pub config_hash: Option<String>,
    /// The last attempt's missions, kept or excluded.
    pub missions: SessionMissions,
    /// The last attempt's questionnaire records, in `seq` order.
    pub questionnaires: Vec<QuestionnaireRecord>,
    /// The last attempt's trials per mission, by site: what the per-site figures show.
    pub sites: BTreeMap<u32, Vec<SiteObservation>>,
}

/// What one trial contributes to the per-site figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiteObservation {
    /// 0-based site index.
    pub site: u32,
    /// The trust rating after the site, on 0-1.
    pub trust_rating: Option<f64>,
    /// The recommendation was followed.
    pub followed: bool,
}

/// The trials of the analyzed attempt, per mission, sorted by site.
fn site_observations(
    records: &[Record<SessionData>],
    attempts: &[u32],
    attempt: u32,
) -> BTreeMap<u32, Vec<SiteObservation>> {
    let mut out: BTreeMap<u32, Vec<SiteObservation>> = BTreeMap::new();
    let trials = records
        .iter()
        .zip(attempts)
        .filter(|(_, a)| **a == attempt)
        .filter_map(|(r, _)| match &r.data {
            SessionData::Trial(t) => Some(t),
            _ => None,
        });
    for t in trials {
        out.entry(t.mission).or_default().push(SiteObservation {
            site: t.site,
            trust_rating: t.trust_rating,
            followed: t.followed,
        });
    }
    for obs in out.values_mut() {
        obs.sort_by_key(|o| o.site);
    }
    out
}

/// Parses the export; an error names the field by its path in it
/// (`sessions[3].records[10].data.site`).
pub fn parse(text: &str) -> Result<Vec<Session>, FieldError> {
    parse_each(text, |session, _| session)
}

/// As [`parse`], each session handed to `keep` with its typed records (`trustaware fit`
/// reads the trials), one session at a time.
pub fn parse_each<T>(
    text: &str,
    keep: impl Fn(Session, Vec<Record<SessionData>>) -> T,
) -> Result<Vec<T>, FieldError> {
    if text.trim().is_empty() {
        return Err(FieldError::new(
            "",
            "the input is empty, not a collector export ({\"sessions\": [...]})",
        ));
    }
    // Two passes that build nothing but the top-level keys: is it JSON, is it an export?
    serde_json::from_str::<IgnoredAny>(text)
        .map_err(|e| FieldError::new("", format!("invalid JSON input: {e}")))?;
    let top: Option<BTreeMap<String, IgnoredAny>> = serde_json::from_str(text).ok();
    if !top.is_some_and(|keys| keys.contains_key("sessions")) {
        return Err(FieldError::new(
            "sessions",
            "is missing: the input is JSON but not a collector export ({\"sessions\": [...]}, GET /api/v1/export?format=json)",
        ));
    }
    let export: Export = deserialize_at(&mut serde_json::Deserializer::from_str(text), "")?;
    export
        .sessions
        .iter()
        .enumerate()
        .map(|(i, s)| session(i, s).map(|(session, records)| keep(session, records)))
        .collect()
}

fn session(i: usize, s: &ExportSession) -> Result<(Session, Vec<Record<SessionData>>), FieldError> {
    let records = s
        .records
        .iter()
        .enumerate()
        .map(|(j, r)| {
            let at = format!("sessions[{i}].records[{j}].data");
            let mut data = serde_json::Deserializer::from_str(r.data.get());
            Ok(Record {
                seq: r.seq,
                kind: r.kind,
                data: SessionData::deserialize(r.kind, &mut data, &at)?,
            })
        })
        .collect::<Result<Vec<_>, FieldError>>()?;
    let missions = session::missions(&records);
    let attempts = session::record_attempts(&records);
    let questionnaires = records
        .iter()
        .zip(&attempts)
        .filter(|(_, a)| **a == missions.attempt)
        .filter_map(|(r, _)| match &r.data {
            SessionData::Questionnaire(q) => Some(q.clone()),
            _ => None,
        })
        .collect();
    let participant = |key: &str| {
        s.participant
            .get(key)
            .and_then(Value::as_str)
            .map(str::to_string)
    };
    let session = Session {
        session_id: s.session_id.clone(),
        study_id: s.study_id.clone(),
        participant_id: participant("id"),
        platform: participant("platform"),
        completed: s.completed,
        excluded: s.exclusion_reason.clone(),
        config_hash: s.config_hash.clone(),
        simulated: missions.simulated == Some(true)
            || s.participant.get("simulated") == Some(&Value::Bool(true)),
        sites: site_observations(&records, &attempts, missions.attempt),
        missions,
        questionnaires,
    };
    Ok((session, records))
}
