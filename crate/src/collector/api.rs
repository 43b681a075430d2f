//! The HTTP handlers of `/api/v1` and `/healthz` (`docs/api.md`).

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

use crate::error::FieldError;
use crate::record::{
    EventRecord, MAX_ID_LEN, MissionSummary, QuestionnaireRecord, Record, RecordKind, SessionMeta,
    TrialRecord,
};
use axum::Json;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Extension, Path, Query, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use rusqlite::OptionalExtension;
use serde::Deserialize;
use serde_json::{Map, Value};

use super::clock::Clock;
use super::db::{self, Db, NewRecord, NewSession};
use super::error::ApiError;
use super::json::{from_body, from_value};
use super::limits::{ClientKey, RateLimiter, SessionRoom};
use super::study::Studies;
use super::{admin, columns, export};

/// The most records one batch may hold.
pub const MAX_BATCH: usize = 1000;
/// The most bytes the free-form parts of a session request (`participant`, `client`) may take.
const MAX_FREEFORM_BYTES: usize = 16 * 1024;

/// What every handler shares.
pub struct AppState {
    /// The writer thread and the path readers open.
    pub db: Db,
    /// The accepted studies.
    pub studies: Arc<Studies>,
    /// The bearer token of the admin endpoints.
    pub admin_token: String,
    /// Sessions silent this long stop counting for assignment.
    pub abandon_after_ms: i64,
    /// The only source of time; read inside each database job, so timestamps follow the order
    /// in which writes are applied.
    pub clock: Arc<dyn Clock>,
    /// How much one session may store, and what each stores.
    pub session_room: SessionRoom,
    /// Records per minute per client address ([`super::Limits::record_rate_per_min`]).
    pub record_rate: Arc<RateLimiter>,
}

/// The state as the router holds it.
pub type Shared = Arc<AppState>;

/// 415 unless the request says `Content-Type: application/json` (parameters allowed).
pub(super) fn require_json(headers: &HeaderMap) -> Result<(), ApiError> {
    let ok = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .map(|v| v.trim().eq_ignore_ascii_case("application/json"))
        .unwrap_or(false);
    if ok {
        Ok(())
    } else {
        Err(ApiError::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "Content-Type must be application/json",
        ))
    }
}

/// The body, or the rejection (413 over the limit) as a JSON error.
pub(super) fn body(body: Result<Bytes, BytesRejection>) -> Result<Bytes, ApiError> {
    body.map_err(|e| {
        let status = e.status();
        if status == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(status, "request body is over the size limit")
        } else {
            ApiError::new(status, e.body_text())
        }
    })
}

/// 401 without a bearer token, 403 with a wrong one. The scheme is case-insensitive
/// (RFC 9110, section 11.1).
pub(super) fn require_admin(headers: &HeaderMap, token: &str) -> Result<(), ApiError> {
    let given = bearer_token(headers).ok_or_else(|| {
        ApiError::new(
            StatusCode::UNAUTHORIZED,
            "admin token required: Authorization: Bearer <token>",
        )
    })?;
    if same_secret(given, token) {
        Ok(())
    } else {
        Err(ApiError::new(StatusCode::FORBIDDEN, "wrong admin token"))
    }
}

/// The token of an `Authorization: Bearer <token>` header, the scheme in any case (RFC 9110,
/// section 11.1): the one reading of it, for the admin's requests and the session's writes.
fn bearer_token(headers: &HeaderMap) -> Option<&str> {
    headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.trim_start().split_once(' '))
        .filter(|(scheme, _)| scheme.eq_ignore_ascii_case("bearer"))
        .map(|(_, t)| t.trim())
}

/// `given == secret`, compared without an early exit, so timing does not tell how much of a
/// guess was right (only, at most, the length, which is public: 64 hex digits for a session).
pub fn same_secret(given: &str, secret: &str) -> bool {
    let (a, b) = (given.as_bytes(), secret.as_bytes());
    let diff = a.iter().zip(b).fold(0u8, |d, (x, y)| d | (x ^ y));
    a.len() == b.len() && diff == 0
}

/// The session token of a write: `Authorization: Bearer <token>`, else the body's
/// `session_token` (a beacon cannot set headers). 401 without either.
fn session_token(headers: &HeaderMap, in_body: Option<String>) -> Result<String, ApiError> {
    let header = bearer_token(headers).map(str::to_string);
    header.or(in_body).filter(|t| !t.is_empty()).ok_or_else(|| {
        ApiError::new(
            StatusCode::UNAUTHORIZED,
            "session token required: Authorization: Bearer <session_token>, or `session_token` \
             in the body",
        )
    })
}

fn check_name(field: &str, value: &str, max: usize) -> Result<(), ApiError> {
    let ok = !value.is_empty()
        && value.len() <= max
        && value
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if ok {
        Ok(())
    } else {
        Err(unprocessable(
            field,
            &format!("must be 1 to {max} characters of A-Z a-z 0-9 . _ -"),
        ))
    }
}

/// A study id: 1 to 128 characters of `A-Za-z0-9._-`.
pub fn check_study_id(id: &str) -> Result<(), ApiError> {
    check_name("study_id", id, 128)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CreateSession {
    study_id: String,
    participant: Participant,
    #[serde(default)]
    config_hash: Option<String>,
    #[serde(default)]
    client: Option<Map<String, Value>>,
    /// The session this browser opened before, and its token: resumes it.
    #[serde(default)]
    resume: Option<Resume>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Resume {
    session_id: String,
    session_token: String,
}

#[derive(Deserialize)]
struct Participant {
    platform: String,
    id: String,
    #[serde(flatten)]
    rest: Map<String, Value>,
}

fn unprocessable(field: &str, reason: &str) -> ApiError {
    ApiError::unprocessable(FieldError::new(field, reason))
}

/// A participant id as sent: 1 to [`MAX_ID_LEN`] characters, none a control character (422
/// naming `participant.id`).
fn check_participant_id(id: &str) -> Result<(), ApiError> {
    if id.is_empty() || id.chars().count() > MAX_ID_LEN || id.chars().any(char::is_control) {
        return Err(unprocessable(
            "participant.id",
            &format!("must be 1 to {MAX_ID_LEN} characters without control characters"),
        ));
    }
    Ok(())
}

/// `POST /api/v1/sessions`.
pub async fn create_session(
    State(state): State<Shared>,
    headers: HeaderMap,
    raw: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    require_json(&headers)?;
    let req: CreateSession = from_body(&body(raw)?)?;
    check_study_id(&req.study_id)?;
    check_name("participant.platform", &req.participant.platform, 64)?;
    let pid = &req.participant.id;
    check_participant_id(pid)?;
    if let Some(h) = &req.config_hash
        && (h.is_empty() || h.len() > MAX_ID_LEN)
    {
        return Err(unprocessable("config_hash", "must be 1 to 256 characters"));
    }
    let mut participant = req.participant.rest.clone();
    participant.insert(
        "platform".into(),
        Value::String(req.participant.platform.clone()),
    );
    participant.insert("id".into(), Value::String(pid.clone()));
    let participant_json = Value::Object(participant).to_string();
    if participant_json.len() > MAX_FREEFORM_BYTES {
        return Err(unprocessable("participant", "is over 16 KiB"));
    }
    let client_json = req.client.map(|c| Value::Object(c).to_string());
    if client_json
        .as_ref()
        .is_some_and(|c| c.len() > MAX_FREEFORM_BYTES)
    {
        return Err(unprocessable("client", "is over 16 KiB"));
    }
    let study = state.studies.get(&req.study_id)?;
    let key = db::participant_key(&req.participant.platform, pid);
    if key.is_empty() {
        return Err(unprocessable("participant.id", "has no visible characters"));
    }
    let pilot = req.participant.rest.get("simulated") == Some(&Value::Bool(true));
    if pilot && !study.allow_simulation {
        return Err(unprocessable(
            "participant.simulated",
            "simulated participants are off for this study (allow_simulation in its study file)",
        ));
    }
    // The seeds of the session's missions: the collector's, never the page's, so the missions
    // `/complete` replays are the ones it dealt (the study's own where its config fixes them).
    let mission_seeds = match &study.missions {
        None => None,
        Some(m) => {
            let mut seeds = [0u64; 3];
            for (i, s) in seeds.iter_mut().enumerate() {
                let fresh = super::random_seed().map_err(ApiError::internal)?;
                *s = m.seed(crate::study::MissionSlot::Position(i as u32), fresh);
            }
            Some(seeds)
        }
    };
    let new = NewSession {
        mission_seeds,
        study_id: req.study_id,
        platform: db::platform_name(&req.participant.platform),
        participant_id: req.participant.id,
        participant_key: key,
        participant_json,
        config_hash: req.config_hash,
        client_json,
        allow_repeats: study.allow_repeats,
        pilot,
        resume: req.resume.map(|r| (r.session_id, r.session_token)),
    };
    let id = super::random_hex(16).map_err(ApiError::internal)?;
    let token = super::random_hex(32).map_err(ApiError::internal)?;
    let abandon = state.abandon_after_ms;
    let clock = state.clock.clone();
    let opened = state
        .db
        .write(move |conn| db::create_session(conn, new, id, token, clock.now_ms(), abandon))
        .await?;
    let assigned = match opened {
        db::Opened::Completed => {
            // No session, no token and no code: the code is only ever given by /complete.
            let body = serde_json::json!({"completed": true, "session_id": null});
            return Ok((StatusCode::OK, Json(body)).into_response());
        }
        db::Opened::Session(s) => s,
    };
    let status = if assigned.resumed {
        StatusCode::OK
    } else {
        StatusCode::CREATED
    };
    Ok((status, Json(assigned)).into_response())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParticipantQuery {
    study_id: String,
    participant: ParticipantId,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParticipantId {
    platform: String,
    id: String,
}

/// `POST /api/v1/participants/status`: whether this participant (normalized as the repeat
/// check does) has completed the study, so the page can say so before consent, without
/// opening a session. `{"completed": bool}` and nothing else: no session, no code, no order.
/// Counted with `--session-rate` (it is a guess at an id, like a session creation). Always
/// `false` for a study that allows repeats.
pub async fn participant_status(
    State(state): State<Shared>,
    headers: HeaderMap,
    raw: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    require_json(&headers)?;
    let q: ParticipantQuery = from_body(&body(raw)?)?;
    check_study_id(&q.study_id)?;
    check_name("participant.platform", &q.participant.platform, 64)?;
    let id = &q.participant.id;
    check_participant_id(id)?;
    let study = state.studies.get(&q.study_id)?;
    let key = db::participant_key(&q.participant.platform, id);
    if study.allow_repeats || key.is_empty() {
        return Ok(Json(serde_json::json!({ "completed": false })));
    }
    let (study_id, platform) = (q.study_id, db::platform_name(&q.participant.platform));
    let completed = state
        .db
        .read(move |conn| Ok(db::has_completed(conn, &study_id, &platform, &key)?))
        .await?;
    Ok(Json(serde_json::json!({ "completed": completed })))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Batch {
    records: Vec<Value>,
    /// For a beacon, which cannot send `Authorization`.
    #[serde(default)]
    session_token: Option<String>,
}

/// Validates one envelope and its data against the record type its kind names.
fn validate_record(i: usize, value: &Value) -> Result<NewRecord, ApiError> {
    let at = format!("records[{i}]");
    let Value::Object(map) = value else {
        return Err(unprocessable(&at, "must be an object {seq, kind, data}"));
    };
    let env: Record<Value> = from_value(value, &at)?;
    env.validate_seq().map_err(|e| ApiError::invalid(e, &at))?;
    let data_at = format!("{at}.data");
    let invalid = |e| ApiError::invalid(e, &data_at);
    match env.kind {
        RecordKind::SessionMeta => from_value::<SessionMeta>(&env.data, &data_at)?
            .validate()
            .map_err(invalid)?,
        RecordKind::Trial => from_value::<TrialRecord>(&env.data, &data_at)?
            .validate()
            .map_err(invalid)?,
        RecordKind::Questionnaire => from_value::<QuestionnaireRecord>(&env.data, &data_at)?
            .validate()
            .map_err(invalid)?,
        RecordKind::MissionSummary => from_value::<MissionSummary>(&env.data, &data_at)?
            .validate()
            .map_err(invalid)?,
        RecordKind::Event => {
            if !env.data.is_object() {
                return Err(unprocessable(&data_at, "must be an object with a `name`"));
            }
            from_value::<EventRecord>(&env.data, &data_at)?
                .validate()
                .map_err(invalid)?
        }
    }
    // A simulated participant, or a page sped up (`?speed=` under the config's `allow_speed`, a
    // researcher trying the study): a pilot, whose clock is not a participant's real time.
    let simulated = env.kind == RecordKind::SessionMeta
        && (env.data.get("simulated") == Some(&Value::Bool(true))
            || env
                .data
                .get("speed")
                .and_then(Value::as_f64)
                .is_some_and(|s| s > 1.0));
    let extra: Map<String, Value> = map
        .iter()
        .filter(|(k, _)| !matches!(k.as_str(), "seq" | "kind" | "data"))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    Ok(NewRecord {
        seq: env.seq,
        kind: env.kind.name(),
        data: env.data.to_string(),
        extra: (!extra.is_empty()).then(|| Value::Object(extra).to_string()),
        simulated,
    })
}

/// `POST /api/v1/sessions/{id}/records`.
pub async fn post_records(
    State(state): State<Shared>,
    Path(session_id): Path<String>,
    client: Option<Extension<ClientKey>>,
    headers: HeaderMap,
    raw: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    require_json(&headers)?;
    let batch: Batch = from_body(&body(raw)?)?;
    let token = session_token(&headers, batch.session_token)?;
    if batch.records.len() > MAX_BATCH {
        return Err(unprocessable(
            "records",
            &format!("at most {MAX_BATCH} records per batch"),
        ));
    }
    let mut seen = BTreeSet::new();
    let mut records = Vec::with_capacity(batch.records.len());
    for (i, v) in batch.records.iter().enumerate() {
        let r = validate_record(i, v)?;
        if !seen.insert(r.seq) {
            return Err(unprocessable(
                &format!("records[{i}].seq"),
                &format!("seq {} appears twice in the batch", r.seq),
            ));
        }
        records.push(r);
    }
    // Counted in records, not requests: a batch of 50 costs the writer about 50 times one.
    if let Some(Extension(client)) = client {
        let n = u32::try_from(records.len()).unwrap_or(u32::MAX);
        if let Err(wait) = state.record_rate.take_n(client, n, state.clock.now_ms()) {
            return Err(ApiError::too_many("records", wait));
        }
    }
    let shared = state.clone();
    let acked = state
        .db
        .write(move |conn| {
            let totals = shared.session_room.check(conn, &session_id, &records)?;
            let acked =
                db::add_records(conn, &session_id, &token, &records, shared.clock.now_ms())?;
            shared.session_room.stored(&session_id, totals);
            Ok(acked)
        })
        .await?;
    Ok(Json(serde_json::json!({ "acked_through": acked })))
}

/// `POST /api/v1/sessions/{id}/complete` (the body, if any, must be JSON; only its
/// `session_token` is read). The code only when the session's records meet the study's
/// completion rule, and never to a pilot (simulated) session.
pub async fn complete(
    State(state): State<Shared>,
    Path(session_id): Path<String>,
    headers: HeaderMap,
    raw: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let raw = body(raw)?;
    let mut in_body = None;
    if !raw.is_empty() {
        require_json(&headers)?;
        let v: Value = from_body(&raw)?;
        in_body = v
            .get("session_token")
            .and_then(Value::as_str)
            .map(str::to_string);
    }
    let token = session_token(&headers, in_body)?;
    let clock = state.clock.clone();
    let studies = state.studies.clone();
    // The replay, on a reader (its CPU never holds the writer), for a study whose missions the
    // collector knows; its verdict is recorded by the write below.
    let verdict = {
        let (studies, session_id, token) = (studies.clone(), session_id.clone(), token.clone());
        state
            .db
            .read(move |conn| {
                let study_id: Option<String> = conn
                    .query_row(
                        "SELECT study_id FROM sessions WHERE id = ?1",
                        [&session_id],
                        |r| r.get(0),
                    )
                    .optional()?;
                let Some(study) = study_id.and_then(|id| studies.get(&id).ok()) else {
                    return Ok(None);
                };
                let Some(missions) = study.missions else {
                    return Ok(None);
                };
                let s = db::read_for_replay(conn, &session_id, &token, study.fixed_order)?;
                if s.done || s.rejected {
                    return Ok(None);
                }
                let timing = (!s.facts.pilot).then(super::replay::Timing::default);
                let outcome = super::replay::verify(&missions, &s.facts, &s.records, timing);
                Ok(Some(db::Verdict {
                    records: s.records.len(),
                    outcome,
                }))
            })
            .await?
    };
    let done = state
        .db
        .write(move |conn| {
            let study_id: String = conn
                .query_row(
                    "SELECT study_id FROM sessions WHERE id = ?1",
                    [&session_id],
                    |r| r.get(0),
                )
                .map_err(|e| match e {
                    rusqlite::Error::QueryReturnedNoRows => ApiError::not_found("session"),
                    e => ApiError::internal(e),
                })?;
            let study = studies.get(&study_id).ok();
            let rule = studies.rule(&study_id);
            let repeats = study.as_ref().is_some_and(|s| s.allow_repeats);
            db::complete(
                conn,
                &session_id,
                &token,
                &rule,
                repeats,
                clock.now_ms(),
                verdict,
            )
        })
        .await?;
    let study = state.studies.get(&done.study_id).ok();
    let code = study.and_then(|s| {
        if done.pilot {
            s.pilot_completion_code
        } else {
            s.completion_code
        }
    });
    Ok(Json(serde_json::json!({
        "completed": true,
        "completion_code": code,
        "pilot": done.pilot,
        "acked_through": done.acked_through,
    })))
}

/// `GET /api/v1/export?format=csv|json[&table=NAME][&study=ID][&raw=true]` (admin); the
/// tables are [`export::Kind::TABLES`].
pub async fn export(
    State(state): State<Shared>,
    headers: HeaderMap,
    Query(query): Query<BTreeMap<String, String>>,
) -> Result<Response, ApiError> {
    require_admin(&headers, &state.admin_token)?;
    let study = admin::params(&query, &["format", "table", "raw", "study"])?;
    let format = query.get("format").map(String::as_str).unwrap_or("json");
    let table = query.get("table").map(String::as_str);
    let kind = match (format, table) {
        ("json", None) => export::Kind::Json,
        ("csv", None) => export::Kind::Trials,
        ("csv" | "json", Some(name)) => match (format, export::Kind::table(name)) {
            ("csv", Some(kind)) => kind,
            _ => {
                let names: Vec<&str> = export::Kind::TABLES
                    .iter()
                    .filter_map(|k| k.columns().map(|t| t.name))
                    .collect();
                return Err(ApiError::field(
                    StatusCode::BAD_REQUEST,
                    "table",
                    format!(
                        "table must be one of {} (with format=csv)",
                        names.join(", ")
                    ),
                ));
            }
        },
        _ => {
            return Err(ApiError::field(
                StatusCode::BAD_REQUEST,
                "format",
                "format must be csv or json",
            ));
        }
    };
    let raw = match query.get("raw").map(String::as_str) {
        None | Some("false") => false,
        Some("true") => true,
        Some(_) => {
            return Err(ApiError::field(
                StatusCode::BAD_REQUEST,
                "raw",
                "raw must be true or false",
            ));
        }
    };
    if let Some(id) = study.clone() {
        // A study with neither a file nor a session is a typo: a 404 naming it, not an empty file.
        let studies = state.studies.clone();
        state
            .db
            .read(move |conn| admin::studies_of(conn, &studies, Some(&id)))
            .await?;
    }
    export::stream(state.db.path(), kind, study, raw).await
}

/// `GET /api/v1/codebook?format=md|csv` (admin): every column of every export table.
pub async fn codebook(
    State(state): State<Shared>,
    headers: HeaderMap,
    Query(query): Query<BTreeMap<String, String>>,
) -> Result<Response, ApiError> {
    require_admin(&headers, &state.admin_token)?;
    admin::params(&query, &["format"])?;
    let (body, content_type, name) = match query.get("format").map(String::as_str) {
        None | Some("md") => (
            columns::codebook_markdown(),
            "text/markdown; charset=utf-8",
            "codebook.md",
        ),
        Some("csv") => (
            columns::codebook_csv(),
            "text/csv; charset=utf-8",
            "codebook.csv",
        ),
        Some(_) => {
            return Err(ApiError::field(
                StatusCode::BAD_REQUEST,
                "format",
                "format must be md or csv",
            ));
        }
    };
    Ok((
        [
            (header::CONTENT_TYPE, content_type.to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{name}\""),
            ),
        ],
        body,
    )
        .into_response())
}

/// `GET /api/v1/status` (admin): per study and condition order, completed/active/abandoned.
pub async fn status(
    State(state): State<Shared>,
    headers: HeaderMap,
) -> Result<Json<Value>, ApiError> {
    require_admin(&headers, &state.admin_token)?;
    let abandon = state.abandon_after_ms;
    let clock = state.clock.clone();
    let studies = state
        .db
        .read(move |conn| db::status(conn, clock.now_ms(), abandon))
        .await?;
    let mut totals = [0i64; 4];
    let studies: Vec<Value> = studies
        .into_iter()
        .map(|(study_id, rows)| {
            for r in &rows {
                totals[0] += r.completed;
                totals[1] += r.active;
                totals[2] += r.abandoned;
                totals[3] += r.pilot;
            }
            serde_json::json!({ "study_id": study_id, "condition_orders": rows })
        })
        .collect();
    Ok(Json(serde_json::json!({
        "sessions": {
            "total": totals.iter().sum::<i64>(),
            "completed": totals[0],
            "active": totals[1],
            "abandoned": totals[2],
            "pilot": totals[3],
        },
        "abandon_after_s": state.abandon_after_ms / 1000,
        "studies": studies,
    })))
}

/// Any other path under `/api`.
pub async fn api_not_found() -> ApiError {
    ApiError::new(StatusCode::NOT_FOUND, "no such API endpoint")
}

#[cfg(test)]
mod tests {
    use super::super::limits::SessionCaps;
    use super::*;
    use crate::collector::clock::ManualClock;
    use axum::http::HeaderValue;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    const TOKEN: &str = "unit-test-admin-token-0123";

    /// A session's write and the admin read the same header the same way: the scheme in any
    /// case (as docs/api.md says), the token trimmed; another scheme or none is no token.
    #[test]
    fn a_bearer_token_is_read_in_any_case_of_the_scheme() {
        let with = |value: &str| {
            let mut h = HeaderMap::new();
            h.insert(header::AUTHORIZATION, HeaderValue::from_str(value).unwrap());
            h
        };
        for value in ["Bearer abc", "bearer abc", "BEARER  abc ", "  bEaReR abc"] {
            assert_eq!(bearer_token(&with(value)), Some("abc"), "{value}");
            assert_eq!(session_token(&with(value), None).unwrap(), "abc", "{value}");
            assert!(require_admin(&with(&value.replace("abc", TOKEN)), TOKEN).is_ok());
        }
        for value in ["Basic abc", "Bearerabc", "abc"] {
            assert_eq!(bearer_token(&with(value)), None, "{value}");
            assert_eq!(
                session_token(&with(value), None).unwrap_err().status,
                StatusCode::UNAUTHORIZED,
                "{value}"
            );
        }
        // Without the header, the body's token (a beacon's) is taken.
        assert_eq!(
            session_token(&HeaderMap::new(), Some("xyz".into())).unwrap(),
            "xyz"
        );
    }

    /// A fresh database file (the readers need one) and the state over it, on a manual clock.
    struct Fixture {
        state: Shared,
        clock: Arc<ManualClock>,
        dir: std::path::PathBuf,
    }

    impl Drop for Fixture {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }

    fn fixture(abandon_after_ms: i64) -> Fixture {
        static N: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "trustaware-api-unit-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("t.sqlite");
        let conn = db::open(&path).unwrap();
        let clock = Arc::new(ManualClock::new(1_000_000));
        let state = Arc::new(AppState {
            db: Db::start(conn, path),
            studies: Arc::new(Studies::default()),
            admin_token: TOKEN.to_string(),
            abandon_after_ms,
            clock: clock.clone(),
            session_room: SessionRoom::new(SessionCaps {
                records: 50,
                bytes: 1 << 20,
            }),
            record_rate: Arc::new(RateLimiter::new(0)),
        });
        Fixture { state, clock, dir }
    }

    fn json_headers() -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json; charset=utf-8"),
        );
        h
    }

    fn admin_headers(token: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(
            header::AUTHORIZATION,
            HeaderValue::from_str(&format!("Bearer {token}")).unwrap(),
        );
        h
    }

    /// The status and JSON body a response goes out with.
    async fn sent(res: Response) -> (StatusCode, Value) {
        let status = res.status();
        let bytes = axum::body::to_bytes(res.into_body(), 1 << 20)
            .await
            .unwrap();
        (status, serde_json::from_slice(&bytes).unwrap())
    }

    async fn create(f: &Fixture, participant: &str) -> (StatusCode, Value) {
        create_with(f, participant, None).await
    }

    /// Opens a session, resuming `(session_id, session_token)` if given.
    async fn create_with(
        f: &Fixture,
        participant: &str,
        resume: Option<(&str, &str)>,
    ) -> (StatusCode, Value) {
        let mut body = serde_json::json!({
            "study_id": "s",
            "participant": {"platform": "prolific", "id": participant}
        });
        if let Some((id, token)) = resume {
            body["resume"] = serde_json::json!({"session_id": id, "session_token": token});
        }
        match create_session(
            State(f.state.clone()),
            json_headers(),
            Ok(Bytes::from(body.to_string())),
        )
        .await
        {
            Ok(res) => sent(res).await,
            Err(e) => sent(e.into_response()).await,
        }
    }

    fn bearer(token: &str) -> HeaderMap {
        let mut h = json_headers();
        h.insert(
            header::AUTHORIZATION,
            HeaderValue::from_str(&format!("Bearer {token}")).unwrap(),
        );
        h
    }

    /// The id and token of a session's creation answer.
    fn ids(s: &Value) -> (String, String) {
        (
            s["session_id"].as_str().unwrap().to_string(),
            s["session_token"].as_str().unwrap().to_string(),
        )
    }

    async fn post(f: &Fixture, session: &str, token: &str, body: Value) -> Result<Value, ApiError> {
        post_records(
            State(f.state.clone()),
            Path(session.to_string()),
            None,
            bearer(token),
            Ok(Bytes::from(body.to_string())),
        )
        .await
        .map(|Json(v)| v)
    }

    fn event(seq: i64, name: &str) -> Value {
        serde_json::json!({"seq": seq, "kind": "event", "data": {"name": name}})
    }

    #[test]
    fn admin_endpoints_need_the_exact_token() {
        let e = require_admin(&HeaderMap::new(), TOKEN).unwrap_err();
        assert_eq!(e.status, StatusCode::UNAUTHORIZED);
        assert_eq!(
            e.error,
            "admin token required: Authorization: Bearer <token>"
        );
        let res = e.into_response();
        assert_eq!(res.headers()[header::WWW_AUTHENTICATE], "Bearer");
        let mut basic = HeaderMap::new();
        basic.insert(header::AUTHORIZATION, HeaderValue::from_static("Basic xyz"));
        assert_eq!(
            require_admin(&basic, TOKEN).unwrap_err().status,
            StatusCode::UNAUTHORIZED
        );
        for wrong in [
            "unit-test-admin-token-012",
            "unit-test-admin-token-0124",
            "x",
        ] {
            let e = require_admin(&admin_headers(wrong), TOKEN).unwrap_err();
            assert_eq!(e.status, StatusCode::FORBIDDEN, "{wrong}");
            assert_eq!(e.error, "wrong admin token");
        }
        assert!(require_admin(&admin_headers(TOKEN), TOKEN).is_ok());
    }

    #[tokio::test]
    async fn status_and_export_refuse_a_missing_token_before_reading() {
        let f = fixture(60_000);
        let e = status(State(f.state.clone()), HeaderMap::new())
            .await
            .unwrap_err();
        assert_eq!(e.status, StatusCode::UNAUTHORIZED);
        let e = export(
            State(f.state.clone()),
            admin_headers("not-the-token-at-all"),
            Query(BTreeMap::new()),
        )
        .await
        .unwrap_err();
        assert_eq!(e.status, StatusCode::FORBIDDEN);
        let ok = export(
            State(f.state.clone()),
            admin_headers(TOKEN),
            Query(BTreeMap::new()),
        )
        .await
        .unwrap();
        assert_eq!(ok.headers()[header::CONTENT_TYPE], "application/json");
        assert_eq!(sent(ok).await.1, serde_json::json!({"sessions": []}));
    }

    #[test]
    fn bodies_must_say_they_are_json() {
        let e = require_json(&HeaderMap::new()).unwrap_err();
        assert_eq!(e.status, StatusCode::UNSUPPORTED_MEDIA_TYPE);
        let mut text = HeaderMap::new();
        text.insert(header::CONTENT_TYPE, HeaderValue::from_static("text/plain"));
        assert!(require_json(&text).is_err());
        assert!(require_json(&json_headers()).is_ok());
    }

    #[test]
    fn a_bad_record_is_named_by_its_path() {
        let bad_site = serde_json::json!({"seq": 0, "kind": "trial", "data": {"site": "x"}});
        let e = validate_record(3, &bad_site).unwrap_err();
        assert_eq!(e.status, StatusCode::UNPROCESSABLE_ENTITY);
        let field = e.field.clone().unwrap();
        assert!(field.starts_with("records[3].data."), "{field}");
        assert!(
            e.error.starts_with(&format!("invalid `{field}`: ")),
            "{}",
            e.error
        );
        let e = validate_record(
            0,
            &serde_json::json!({"seq": -1, "kind": "event", "data": {}}),
        )
        .unwrap_err();
        assert_eq!(e.field.as_deref(), Some("records[0].seq"), "{e:?}");
        let e = validate_record(
            1,
            &serde_json::json!({"seq": 0, "kind": "nope", "data": {}}),
        )
        .unwrap_err();
        assert_eq!(e.field.as_deref(), Some("records[1].kind"), "{e:?}");
        let e = validate_record(2, &serde_json::json!([1, 2])).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("records[2]"));
        let ok = validate_record(0, &event(7, "hidden")).unwrap();
        assert_eq!((ok.seq, ok.kind), (7, "event"));
    }

    #[tokio::test]
    async fn a_session_is_created_then_resumed_with_its_token_and_next_seq() {
        let f = fixture(60_000);
        let (status, first) = create(&f, "p").await;
        assert_eq!(status, StatusCode::CREATED, "{first}");
        assert_eq!(first["order_row"], 0);
        assert_eq!(first["next_seq"], 0);
        assert_eq!(first["attempt"], 0);
        let (sid, token) = ids(&first);
        assert_eq!(sid.len(), 32, "16 random bytes, hex");
        assert_eq!(token.len(), 64, "32 random bytes, hex");
        let acked = post(
            &f,
            &sid,
            &token,
            serde_json::json!({"records": [event(0, "a"), event(2, "c")]}),
        )
        .await
        .unwrap();
        assert_eq!(acked, serde_json::json!({"acked_through": 0}));
        let (status, again) = create_with(&f, "p", Some((&sid, &token))).await;
        assert_eq!(status, StatusCode::OK);
        assert_eq!(again["session_id"], sid.as_str());
        assert_eq!(again["resumed"], true);
        assert_eq!(again["next_seq"], 3);
        assert!(again.get("session_token").is_none(), "given once: {again}");
        // Without the token: a new attempt of the same participant, in the same row.
        let (status, other) = create(&f, "P").await;
        assert_eq!(status, StatusCode::CREATED);
        assert_ne!(other["session_id"], sid.as_str());
        assert_eq!(
            (other["attempt"].clone(), other["order_row"].clone()),
            (1.into(), 0.into())
        );
        let (_, q) = create(&f, "q").await;
        assert_eq!(q["order_row"], 1);
    }

    #[tokio::test]
    async fn a_batch_repeated_is_acknowledged_and_a_changed_seq_is_a_conflict() {
        let f = fixture(60_000);
        let (_, s) = create(&f, "p").await;
        let (sid, token) = ids(&s);
        let (sid, t) = (sid.as_str(), token.as_str());
        let batch = serde_json::json!({"records": [event(0, "a"), event(1, "b")]});
        assert_eq!(
            post(&f, sid, t, batch.clone()).await.unwrap()["acked_through"],
            1
        );
        assert_eq!(post(&f, sid, t, batch).await.unwrap()["acked_through"], 1);
        let e = post(
            &f,
            sid,
            t,
            serde_json::json!({"records": [event(1, "changed")]}),
        )
        .await
        .unwrap_err();
        assert_eq!(e.status, StatusCode::CONFLICT);
        assert_eq!(e.field.as_deref(), Some("records[0].seq"));
        let e = post(
            &f,
            sid,
            t,
            serde_json::json!({"records": [event(4, "x"), event(4, "x")]}),
        )
        .await
        .unwrap_err();
        assert_eq!(e.status, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(e.field.as_deref(), Some("records[1].seq"));
        assert_eq!(
            e.error,
            "invalid `records[1].seq`: seq 4 appears twice in the batch"
        );
        let e = post(&f, "no-such-session", t, serde_json::json!({"records": []}))
            .await
            .unwrap_err();
        assert_eq!(e.status, StatusCode::NOT_FOUND);
    }

    #[tokio::test]
    async fn writes_need_the_session_token_in_the_header_or_the_body() {
        let f = fixture(60_000);
        let (_, s) = create(&f, "p").await;
        let (sid, token) = ids(&s);
        let batch = serde_json::json!({"records": [event(0, "a")]});
        let e = post_records(
            State(f.state.clone()),
            Path(sid.clone()),
            None,
            json_headers(),
            Ok(Bytes::from(batch.to_string())),
        )
        .await
        .unwrap_err();
        assert_eq!(e.status, StatusCode::UNAUTHORIZED);
        let e = post(&f, &sid, &"0".repeat(64), batch.clone())
            .await
            .unwrap_err();
        assert_eq!(e.status, StatusCode::FORBIDDEN);
        // A beacon carries it in the body.
        let mut beacon = batch.clone();
        beacon["session_token"] = token.clone().into();
        let Json(ok) = post_records(
            State(f.state.clone()),
            Path(sid.clone()),
            None,
            json_headers(),
            Ok(Bytes::from(beacon.to_string())),
        )
        .await
        .unwrap();
        assert_eq!(ok["acked_through"], 0);
        let e = complete(
            State(f.state.clone()),
            Path(sid),
            HeaderMap::new(),
            Ok(Bytes::new()),
        )
        .await
        .unwrap_err();
        assert_eq!(e.status, StatusCode::UNAUTHORIZED);
    }

    #[tokio::test]
    async fn the_status_view_reads_the_injected_clock() {
        let f = fixture(60_000);
        create(&f, "a").await;
        let read = |f: &Fixture| {
            let state = f.state.clone();
            async move {
                let Json(v) = status(State(state), admin_headers(TOKEN)).await.unwrap();
                (
                    v["sessions"]["active"].clone(),
                    v["sessions"]["abandoned"].clone(),
                )
            }
        };
        f.clock.advance(Duration::from_secs(60));
        assert_eq!(
            read(&f).await,
            (1.into(), 0.into()),
            "60 s silent: the limit, still active"
        );
        f.clock.advance(Duration::from_millis(1));
        assert_eq!(read(&f).await, (0.into(), 1.into()));
        // Its row is free again.
        let (_, b) = create(&f, "b").await;
        assert_eq!(b["order_row"], 0);
    }

    #[tokio::test]
    async fn complete_needs_the_three_summaries_and_gives_no_code_without_a_study_file() {
        let f = fixture(60_000);
        let (_, s) = create(&f, "p").await;
        let (sid, token) = ids(&s);
        let done = |body: &'static [u8]| {
            let (state, sid, headers) = (f.state.clone(), sid.clone(), bearer(&token));
            async move {
                complete(
                    State(state),
                    Path(sid),
                    headers,
                    Ok(Bytes::from_static(body)),
                )
                .await
            }
        };
        let e = done(b"").await.unwrap_err();
        assert_eq!(e.status, StatusCode::CONFLICT, "nothing stored yet");
        assert_eq!(e.field.as_deref(), Some("records"));
        let summary = |seq: i64, mission: u32| {
            serde_json::json!({"seq": seq, "kind": "mission_summary", "data": {
                "mission": mission, "strategy": "adaptive", "reported_health_weight": 0.5,
                "agreements": 1, "sites": 1, "health_left_pct": 100.0, "time_spent_pct": 2.0,
                "performance": 99.0}})
        };
        post(
            &f,
            &sid,
            &token,
            serde_json::json!({"records": [summary(0, 0), summary(1, 1), summary(2, 2)]}),
        )
        .await
        .unwrap();
        let Json(ok) = done(b"").await.unwrap();
        assert_eq!(
            ok,
            serde_json::json!({"completed": true, "completion_code": null, "pilot": false,
                               "acked_through": 2})
        );
        // A body that is not JSON is refused.
        let e = done(b"{oops").await.unwrap_err();
        assert_eq!(e.status, StatusCode::BAD_REQUEST);
        // Completed: the participant is told so, with no session and no code.
        let (status, again) = create(&f, "p").await;
        assert_eq!(status, StatusCode::OK);
        assert_eq!(
            again,
            serde_json::json!({"completed": true, "session_id": null})
        );
    }
}
