//! The HTTP handlers of `/api/v1` and `/healthz` (DESIGN.md section 7; `docs/api.md`).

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
use axum::extract::{Path, Query, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde_json::{Map, Value};

use super::clock::Clock;
use super::db::{self, Db, NewRecord, NewSession};
use super::error::ApiError;
use super::export;
use super::json::{from_body, from_value};
use super::study::Studies;

/// The most records one batch may hold.
pub const MAX_BATCH: usize = 1000;
/// The most bytes the free-form parts of a session request (`participant`, `client`) may take.
const MAX_FREEFORM_BYTES: usize = 16 * 1024;

/// What every handler shares.
pub struct AppState {
    /// The writer thread and the path readers open.
    pub db: Db,
    /// The accepted studies.
    pub studies: Studies,
    /// The bearer token of the admin endpoints.
    pub admin_token: String,
    /// Sessions silent this long stop counting for assignment.
    pub abandon_after_ms: i64,
    /// The only source of time; read inside each database job, so timestamps follow the order
    /// in which writes are applied.
    pub clock: Arc<dyn Clock>,
}

/// The state as the router holds it.
pub type Shared = Arc<AppState>;

/// 415 unless the request says `Content-Type: application/json` (parameters allowed).
fn require_json(headers: &HeaderMap) -> Result<(), ApiError> {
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
fn body(body: Result<Bytes, BytesRejection>) -> Result<Bytes, ApiError> {
    body.map_err(|e| {
        let status = e.status();
        if status == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(status, "request body is over the size limit")
        } else {
            ApiError::new(status, e.body_text())
        }
    })
}

/// 401 without a bearer token, 403 with a wrong one.
fn require_admin(headers: &HeaderMap, token: &str) -> Result<(), ApiError> {
    let given = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
        .map(str::trim)
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::UNAUTHORIZED,
                "admin token required: Authorization: Bearer <token>",
            )
        })?;
    // Compare without an early exit, so timing does not tell how much of a guess was right.
    let (a, b) = (given.as_bytes(), token.as_bytes());
    let diff = a.iter().zip(b).fold(0u8, |d, (x, y)| d | (x ^ y));
    if a.len() == b.len() && diff == 0 {
        Ok(())
    } else {
        Err(ApiError::new(StatusCode::FORBIDDEN, "wrong admin token"))
    }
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
    if pid.is_empty() || pid.chars().count() > MAX_ID_LEN || pid.chars().any(char::is_control) {
        return Err(unprocessable(
            "participant.id",
            &format!("must be 1 to {MAX_ID_LEN} characters without control characters"),
        ));
    }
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
    let new = NewSession {
        study_id: req.study_id,
        platform: req.participant.platform,
        participant_id: req.participant.id,
        participant_json,
        config_hash: req.config_hash,
        client_json,
        allow_repeats: study.allow_repeats,
    };
    let id = super::random_hex(16).map_err(ApiError::internal)?;
    let abandon = state.abandon_after_ms;
    let clock = state.clock.clone();
    let assigned = state
        .db
        .write(move |conn| db::create_session(conn, new, id, clock.now_ms(), abandon))
        .await?;
    let status = if assigned.resumed {
        StatusCode::OK
    } else {
        StatusCode::CREATED
    };
    let mut value = serde_json::to_value(&assigned).map_err(ApiError::internal)?;
    if assigned.completed {
        value["completion_code"] = study
            .completion_code
            .map(Value::String)
            .unwrap_or(Value::Null);
    }
    Ok((status, Json(value)).into_response())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Batch {
    records: Vec<Value>,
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
    })
}

/// `POST /api/v1/sessions/{id}/records`.
pub async fn post_records(
    State(state): State<Shared>,
    Path(session_id): Path<String>,
    headers: HeaderMap,
    raw: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    require_json(&headers)?;
    let batch: Batch = from_body(&body(raw)?)?;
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
    let clock = state.clock.clone();
    let acked = state
        .db
        .write(move |conn| db::add_records(conn, &session_id, &records, clock.now_ms()))
        .await?;
    Ok(Json(serde_json::json!({ "acked_through": acked })))
}

/// `POST /api/v1/sessions/{id}/complete` (the body, if any, must be JSON and is ignored).
pub async fn complete(
    State(state): State<Shared>,
    Path(session_id): Path<String>,
    headers: HeaderMap,
    raw: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    let raw = body(raw)?;
    if !raw.is_empty() {
        require_json(&headers)?;
        let _: Value = from_body(&raw)?;
    }
    let clock = state.clock.clone();
    let (study_id, acked) = state
        .db
        .write(move |conn| db::complete(conn, &session_id, clock.now_ms()))
        .await?;
    let code = state
        .studies
        .get(&study_id)
        .ok()
        .and_then(|s| s.completion_code);
    Ok(Json(serde_json::json!({
        "completed": true,
        "completion_code": code,
        "acked_through": acked,
    })))
}

/// `GET /api/v1/export?format=csv|json[&table=trials|questionnaires|missions]` (admin).
pub async fn export(
    State(state): State<Shared>,
    headers: HeaderMap,
    Query(query): Query<BTreeMap<String, String>>,
) -> Result<Response, ApiError> {
    require_admin(&headers, &state.admin_token)?;
    for key in query.keys() {
        if !matches!(key.as_str(), "format" | "table") {
            return Err(ApiError::field(
                StatusCode::BAD_REQUEST,
                key.clone(),
                format!("unknown query parameter `{key}`"),
            ));
        }
    }
    let format = query.get("format").map(String::as_str).unwrap_or("json");
    let table = query.get("table").map(String::as_str);
    let kind = match (format, table) {
        ("json", None) => export::Kind::Json,
        ("csv", None | Some("trials")) => export::Kind::Trials,
        ("csv", Some("questionnaires")) => export::Kind::Questionnaires,
        ("csv", Some("missions")) => export::Kind::Missions,
        ("csv" | "json", Some(_)) => {
            return Err(ApiError::field(
                StatusCode::BAD_REQUEST,
                "table",
                "table must be trials, questionnaires or missions (with format=csv)",
            ));
        }
        _ => {
            return Err(ApiError::field(
                StatusCode::BAD_REQUEST,
                "format",
                "format must be csv or json",
            ));
        }
    };
    let (body, content_type, filename) = state
        .db
        .read(move |conn| export::render(&db::load_all(conn)?, kind))
        .await?;
    let mut res = body.into_response();
    let h = res.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{filename}\"")) {
        h.insert(header::CONTENT_DISPOSITION, v);
    }
    Ok(res)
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
    let mut totals = [0i64; 3];
    let studies: Vec<Value> = studies
        .into_iter()
        .map(|(study_id, rows)| {
            for r in &rows {
                totals[0] += r.completed;
                totals[1] += r.active;
                totals[2] += r.abandoned;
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
        },
        "abandon_after_s": state.abandon_after_ms / 1000,
        "studies": studies,
    })))
}

/// `GET /healthz`: the process is up and the database answers.
pub async fn healthz(State(state): State<Shared>) -> Result<Json<Value>, ApiError> {
    state
        .db
        .read(|conn| Ok(conn.query_row("SELECT 1", [], |r| r.get::<_, i64>(0))?))
        .await?;
    Ok(Json(serde_json::json!({ "status": "ok" })))
}

/// Any other path under `/api`.
pub async fn api_not_found() -> ApiError {
    ApiError::new(StatusCode::NOT_FOUND, "no such API endpoint")
}
