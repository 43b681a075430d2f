//! The researcher's console API, `/api/v1/admin/*` (contract: `docs/api.md` "The console's
//! endpoints"; the page: `docs/collector.md` "The console"). Every handler needs the admin
//! token, as the export does.
//!
//! What it reads is derived here, once, from the database: each session's summary
//! ([`SessionSummary`]: its state, current mission and site, records, completion code,
//! exclusion), the problems across sessions ([`Problem`]) and, per study, the overview (counts,
//! the Latin-square rows' holders as assignment counts them, [`db::row_holders`], and the
//! medians of the missions' durations). The page only renders these.

use std::collections::BTreeMap;

use axum::Json;
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, Query, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use rusqlite::{Connection, params};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::api::{Shared, body, check_study_id, require_admin, require_json};
use super::db::{self, condition_order};
use super::error::ApiError;
use super::export;
use super::json::from_body;
use super::study::Studies;

/// The `event` names the console reports as problems (the study page's, docs/study.md).
pub const PROBLEM_EVENTS: [&str; 4] = [
    "seq_conflict",
    "storage_unavailable",
    "restarted_without_local_state",
    "speed_ignored",
];

/// The longest exclusion reason, in characters.
const MAX_REASON: usize = 500;

/// One session as the console lists it.
#[derive(Serialize, Debug, Clone)]
pub struct SessionSummary {
    pub session_id: String,
    pub study_id: String,
    pub platform: String,
    pub participant_id: String,
    pub attempt: i64,
    pub order_row: usize,
    pub condition_order: Vec<&'static str>,
    pub created_at_ms: i64,
    pub last_seen_at_ms: i64,
    pub completed_at_ms: Option<i64>,
    /// `completed`, `rejected` (its `/complete` failed the replay: no code; the reason in
    /// `exclusion_reason`), `active` (seen within the abandonment window) or `abandoned`.
    pub state: &'static str,
    /// A pilot (simulated) session.
    pub simulated: bool,
    /// The code the study file gives this session once completed (the pilot code for a pilot).
    pub completion_code: Option<String>,
    pub records: i64,
    /// The mission and site of the last trial stored.
    pub mission: Option<u64>,
    pub site: Option<u64>,
    /// How many [`Problem`]s name this session.
    pub problems: usize,
    pub excluded: bool,
    pub exclusion_reason: Option<String>,
    pub config_hash: Option<String>,
    /// `1`: completed with the completion rule met; `0`: completed before the rule existed and
    /// lacking what it asks for.
    #[serde(skip)]
    rule_met: Option<bool>,
}

/// A problem in one session.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct Problem {
    /// One of [`PROBLEM_EVENTS`], `config_hash_mismatch` or `completed_missing_data`.
    pub kind: String,
    pub session_id: String,
    pub participant_id: String,
    /// The event record's seq (none for the two the collector derives).
    pub seq: Option<i64>,
    /// When it was received (an event), the session opened (a hash), or completed.
    pub at_ms: i64,
    /// The event's other fields; the two hashes; what is missing.
    pub detail: Value,
}

/// The `study` query parameter (the only one): absent for every study; 400 naming it when it
/// is malformed or another parameter is given.
fn study_param(query: &BTreeMap<String, String>) -> Result<Option<String>, ApiError> {
    params(query, &["study"])
}

/// The query's `study` (absent for every study; 400 naming it when malformed), after a 400
/// naming the first parameter not in `allowed`.
pub fn params(
    query: &BTreeMap<String, String>,
    allowed: &[&str],
) -> Result<Option<String>, ApiError> {
    if let Some(key) = query.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(ApiError::field(
            StatusCode::BAD_REQUEST,
            key.clone(),
            format!(
                "unknown query parameter `{}`",
                export::text_cell(key, false)
            ),
        ));
    }
    match query.get("study") {
        None => Ok(None),
        Some(s) => {
            check_study_id(s).map_err(|e| {
                ApiError::field(
                    StatusCode::BAD_REQUEST,
                    "study",
                    e.error.replace("study_id", "study"),
                )
            })?;
            Ok(Some(s.clone()))
        }
    }
}

/// The studies to report: `study` if it has sessions or a study file (else 404 naming it), or
/// every study that has either.
pub fn studies_of(
    conn: &Connection,
    studies: &Studies,
    study: Option<&str>,
) -> Result<Vec<String>, ApiError> {
    let mut ids: Vec<String> = conn
        .prepare("SELECT DISTINCT study_id FROM sessions ORDER BY study_id")?
        .query_map([], |r| r.get(0))?
        .collect::<rusqlite::Result<_>>()?;
    for id in studies.ids() {
        if !ids.contains(&id) {
            ids.push(id);
        }
    }
    ids.sort();
    match study {
        None => Ok(ids),
        Some(s) if ids.iter().any(|i| i == s) => Ok(vec![s.to_string()]),
        Some(s) => Err(ApiError::field(
            StatusCode::NOT_FOUND,
            "study",
            format!("unknown study {s:?}: no study file and no session has it"),
        )),
    }
}

/// Every session of `study_id`, in creation order.
pub fn summaries(
    conn: &Connection,
    studies: &Studies,
    study_id: &str,
    active_since_ms: i64,
) -> Result<Vec<SessionSummary>, ApiError> {
    let study = studies.get(study_id).ok();
    let mut stmt = conn.prepare(
        "SELECT s.id, s.platform, s.participant_id, s.attempt, s.order_row, s.created_ms,
                s.last_seen_ms, s.completed_ms, s.pilot,
                COALESCE(s.rejected_reason, s.excluded_reason), s.config_hash,
                s.rule_met, s.record_count, s.last_mission, s.last_site,
                s.rejected_reason IS NOT NULL
         FROM sessions s WHERE s.study_id = ?1 ORDER BY s.created_ms, s.id",
    )?;
    let rows = stmt.query_map(params![study_id], |r| {
        let completed_at_ms: Option<i64> = r.get(7)?;
        let last_seen_at_ms: i64 = r.get(6)?;
        let simulated: bool = r.get(8)?;
        let excluded: Option<String> = r.get(9)?;
        let rejected: bool = r.get(15)?;
        let order_row = r.get::<_, i64>(4)? as usize;
        let code = study.as_ref().and_then(|s| {
            if simulated {
                s.pilot_completion_code.clone()
            } else {
                s.completion_code.clone()
            }
        });
        Ok(SessionSummary {
            session_id: r.get(0)?,
            study_id: study_id.to_string(),
            platform: r.get(1)?,
            participant_id: r.get(2)?,
            attempt: r.get(3)?,
            order_row,
            condition_order: condition_order(order_row),
            created_at_ms: r.get(5)?,
            last_seen_at_ms,
            completed_at_ms,
            state: match completed_at_ms {
                None if rejected => "rejected",
                Some(_) => "completed",
                None if last_seen_at_ms >= active_since_ms => "active",
                None => "abandoned",
            },
            simulated,
            completion_code: completed_at_ms.and(code),
            records: r.get(12)?,
            mission: r.get(13)?,
            site: r.get(14)?,
            problems: 0,
            excluded: excluded.is_some(),
            exclusion_reason: excluded,
            config_hash: r.get(10)?,
            rule_met: r.get(11)?,
        })
    })?;
    Ok(rows.collect::<rusqlite::Result<_>>()?)
}

/// The problems of `study_id`'s sessions, in time order, and each session's count of them
/// written into `sessions`.
pub fn problems(
    conn: &Connection,
    studies: &Studies,
    study_id: &str,
    sessions: &mut [SessionSummary],
) -> Result<Vec<Problem>, ApiError> {
    let by_id: BTreeMap<String, usize> = sessions
        .iter()
        .enumerate()
        .map(|(i, s)| (s.session_id.clone(), i))
        .collect();
    let mut out = Vec::new();
    let mut stmt = conn.prepare(
        // The index of the events by name (migration 5): only the problem events are read,
        // not every event record of the study (SQLite refuses the query if it cannot use it).
        "SELECT r.session_id, r.seq, r.received_ms, r.data FROM records r
         INDEXED BY records_event_name JOIN sessions s ON s.id = r.session_id
         WHERE r.kind = 'event' AND s.study_id = ?1
           AND json_extract(r.data, '$.name') IN (?2, ?3, ?4, ?5)",
    )?;
    let [a, b, c, d] = PROBLEM_EVENTS;
    let rows = stmt.query_map(params![study_id, a, b, c, d], |r| {
        Ok((
            r.get::<_, String>(0)?,
            r.get(1)?,
            r.get(2)?,
            r.get::<_, String>(3)?,
        ))
    })?;
    for row in rows {
        let (session_id, seq, at_ms, data) = row?;
        let mut detail: Value = serde_json::from_str(&data).map_err(ApiError::internal)?;
        let kind = detail
            .as_object_mut()
            .and_then(|o| o.remove("name"))
            .and_then(|n| n.as_str().map(str::to_string))
            .unwrap_or_default();
        let participant_id = by_id
            .get(&session_id)
            .map(|&i| sessions[i].participant_id.clone())
            .unwrap_or_default();
        out.push(Problem {
            kind,
            session_id,
            participant_id,
            seq: Some(seq),
            at_ms,
            detail,
        });
    }
    let study = studies.get(study_id).ok();
    let expected = study.as_ref().and_then(|s| s.page_config_hash.clone());
    for s in sessions.iter() {
        if let (Some(want), Some(got)) = (&expected, &s.config_hash)
            && want != got
        {
            out.push(derived(
                s,
                "config_hash_mismatch",
                s.created_at_ms,
                json!({
                    "session": got, "study_file": want,
                }),
            ));
        }
        if let (Some(at), Some(false)) = (s.completed_at_ms, s.rule_met) {
            let lacking = db::missing(conn, &s.session_id, &studies.rule(study_id))?;
            out.push(derived(
                s,
                "completed_missing_data",
                at,
                json!({ "missing": lacking }),
            ));
        }
    }
    out.sort_by(|x, y| (x.at_ms, &x.session_id, x.seq).cmp(&(y.at_ms, &y.session_id, y.seq)));
    for p in &out {
        if let Some(&i) = by_id.get(&p.session_id) {
            sessions[i].problems += 1;
        }
    }
    Ok(out)
}

/// A problem the collector derives from a session (no event record).
fn derived(s: &SessionSummary, kind: &str, at_ms: i64, detail: Value) -> Problem {
    Problem {
        kind: kind.to_string(),
        session_id: s.session_id.clone(),
        participant_id: s.participant_id.clone(),
        seq: None,
        at_ms,
        detail,
    }
}

/// One Latin-square row in the overview.
#[derive(Serialize, Debug, PartialEq)]
pub struct RowOverview {
    pub order_row: usize,
    pub condition_order: Vec<&'static str>,
    /// Its holders as assignment counts them ([`db::row_holders`]).
    #[serde(flatten)]
    pub held: db::RowHolders,
    /// The even share: the participants holding any row over 3, rounded up.
    pub target: i64,
    /// More than one participant from the fullest or the emptiest row (the assignment keeps
    /// them within one while nothing is freed).
    pub uneven: bool,
}

/// The three rows with their target and `uneven` flags.
pub fn balance(held: [db::RowHolders; 3]) -> Vec<RowOverview> {
    let n: Vec<i64> = held.iter().map(|h| h.participants).collect();
    let (min, max) = (
        n.iter().copied().min().unwrap_or(0),
        n.iter().copied().max().unwrap_or(0),
    );
    let target = (n.iter().sum::<i64>() + 2) / 3;
    held.iter()
        .enumerate()
        .map(|(row, h)| RowOverview {
            order_row: row,
            condition_order: condition_order(row),
            held: *h,
            target,
            uneven: h.participants - min > 1 || max - h.participants > 1,
        })
        .collect()
}

/// The median of `values` (none when empty): the middle one, or the mean of the two middle
/// ones.
pub fn median(mut values: Vec<f64>) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(values[n / 2]),
        _ => Some((values[n / 2 - 1] + values[n / 2]) / 2.0),
    }
}

/// The medians of the mission summaries' `elapsed_s` and `elapsed_s / sites` over the
/// sessions that count (not simulated, not excluded), and how many summaries gave both.
fn durations(
    conn: &Connection,
    study_id: &str,
) -> Result<(Option<f64>, Option<f64>, usize), ApiError> {
    let mut stmt = conn.prepare(
        "SELECT m.elapsed_s, m.sites FROM mission_times m JOIN sessions s ON s.id = m.session_id
         WHERE s.study_id = ?1 AND s.pilot = 0 AND s.excluded_reason IS NULL
           AND s.rejected_reason IS NULL",
    )?;
    let rows: Vec<(Option<f64>, Option<f64>)> = stmt
        .query_map(params![study_id], |r| Ok((r.get(0)?, r.get(1)?)))?
        .collect::<rusqlite::Result<_>>()?;
    let missions: Vec<f64> = rows.iter().filter_map(|r| r.0).collect();
    let sites: Vec<f64> = rows
        .iter()
        .filter_map(|&(e, n)| Some(e? / n.filter(|&n| n > 0.0)?))
        .collect();
    let n = missions.len();
    Ok((median(missions), median(sites), n))
}

/// One study's overview.
fn study_overview(
    conn: &Connection,
    studies: &Studies,
    study_id: &str,
    active_since_ms: i64,
) -> Result<Value, ApiError> {
    let mut sessions = summaries(conn, studies, study_id, active_since_ms)?;
    let found = problems(conn, studies, study_id, &mut sessions)?;
    let live: Vec<&SessionSummary> = sessions.iter().filter(|s| !s.simulated).collect();
    let count = |state: &str| live.iter().filter(|s| s.state == state).count();
    let mut by_kind: BTreeMap<&str, usize> = PROBLEM_EVENTS
        .iter()
        .chain(&["config_hash_mismatch", "completed_missing_data"])
        .map(|k| (*k, 0))
        .collect();
    for p in &found {
        *by_kind.entry(p.kind.as_str()).or_default() += 1;
    }
    let (mission_s, site_s, measured) = durations(conn, study_id)?;
    Ok(json!({
        "study_id": study_id,
        "sessions": {
            "started": live.len(),
            "in_progress": count("active"),
            "completed": count("completed"),
            "abandoned": count("abandoned"),
            "rejected": count("rejected"),
            "excluded": live.iter().filter(|s| s.excluded).count(),
            "simulated": sessions.len() - live.len(),
        },
        "condition_orders": balance(db::row_holders(conn, study_id, active_since_ms)?),
        "median_mission_s": mission_s,
        "median_site_s": site_s,
        "missions_measured": measured,
        "problems": by_kind,
    }))
}

/// Runs `f` on a reader for each study the query names, with the abandonment cutoff.
async fn per_study<R: Send + 'static>(
    state: &Shared,
    headers: &HeaderMap,
    query: &BTreeMap<String, String>,
    f: impl Fn(&Connection, &Studies, &str, i64) -> Result<R, ApiError> + Send + 'static,
) -> Result<Vec<R>, ApiError> {
    require_admin(headers, &state.admin_token)?;
    let study = study_param(query)?;
    let studies = state.studies.clone();
    let since = state.clock.now_ms() - state.abandon_after_ms;
    state
        .db
        .read(move |conn| {
            let tx = conn.unchecked_transaction()?; // one snapshot
            studies_of(&tx, &studies, study.as_deref())?
                .iter()
                .map(|id| f(&tx, &studies, id, since))
                .collect()
        })
        .await
}

/// `GET /api/v1/admin/overview[?study=]`.
pub async fn overview(
    State(state): State<Shared>,
    headers: HeaderMap,
    Query(query): Query<BTreeMap<String, String>>,
) -> Result<Json<Value>, ApiError> {
    let studies = per_study(&state, &headers, &query, study_overview).await?;
    Ok(Json(json!({
        "now_ms": state.clock.now_ms(),
        "abandon_after_s": state.abandon_after_ms / 1000,
        "studies": studies,
    })))
}

/// `{key: [...]}`: what `f` lists for each study the query names, concatenated (serialized as
/// it is, without a `Value` tree in between: the sessions list is large).
async fn listed<T: Serialize + Send + 'static>(
    state: Shared,
    headers: HeaderMap,
    query: BTreeMap<String, String>,
    key: &'static str,
    f: impl Fn(&Connection, &Studies, &str, i64) -> Result<Vec<T>, ApiError> + Send + 'static,
) -> Result<Json<BTreeMap<&'static str, Vec<T>>>, ApiError> {
    let lists = per_study(&state, &headers, &query, f).await?;
    let all: Vec<T> = lists.into_iter().flatten().collect();
    Ok(Json(BTreeMap::from([(key, all)])))
}

/// One study's sessions, each with its count of problems.
fn listed_sessions(
    conn: &Connection,
    studies: &Studies,
    study_id: &str,
    since: i64,
) -> Result<Vec<SessionSummary>, ApiError> {
    let mut s = summaries(conn, studies, study_id, since)?;
    problems(conn, studies, study_id, &mut s)?;
    Ok(s)
}

/// One study's problems.
fn listed_problems(
    conn: &Connection,
    studies: &Studies,
    study_id: &str,
    since: i64,
) -> Result<Vec<Problem>, ApiError> {
    problems(
        conn,
        studies,
        study_id,
        &mut summaries(conn, studies, study_id, since)?,
    )
}

/// The query string, as the list endpoints take it.
type Params = Query<BTreeMap<String, String>>;
/// A list endpoint's answer.
type Listed<T> = Result<Json<BTreeMap<&'static str, Vec<T>>>, ApiError>;

/// `GET /api/v1/admin/sessions[?study=]`.
pub async fn sessions(
    State(s): State<Shared>,
    h: HeaderMap,
    Query(q): Params,
) -> Listed<SessionSummary> {
    listed(s, h, q, "sessions", listed_sessions).await
}

/// `GET /api/v1/admin/events[?study=]`: the problems across sessions.
pub async fn events(State(s): State<Shared>, h: HeaderMap, Query(q): Params) -> Listed<Problem> {
    listed(s, h, q, "events", listed_problems).await
}

/// `GET /api/v1/admin/approvals[?study=]`: CSV of the completed, not simulated sessions'
/// participants and codes, to paste into Prolific's or MTurk's bulk approval; and of those the
/// replay rejected (no code, `excluded` true, the reason `reject: ...`), to reject or review.
pub async fn approvals(
    State(state): State<Shared>,
    headers: HeaderMap,
    Query(query): Query<BTreeMap<String, String>>,
) -> Result<Response, ApiError> {
    let lists = per_study(&state, &headers, &query, |conn, studies, id, since| {
        summaries(conn, studies, id, since)
    })
    .await?;
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = [
        "participant_id",
        "platform",
        "study_id",
        "session_id",
        "completion_code",
        "completed_at_ms",
        "excluded",
        "exclusion_reason",
    ];
    w.write_record(header).map_err(ApiError::internal)?;
    for s in lists
        .concat()
        .iter()
        .filter(|s| matches!(s.state, "completed" | "rejected") && !s.simulated)
    {
        w.write_record([
            export::text_cell(&s.participant_id, false),
            export::text_cell(&s.platform, false),
            s.study_id.clone(),
            s.session_id.clone(),
            s.completion_code
                .as_deref()
                .map(|c| export::text_cell(c, false))
                .unwrap_or_default(),
            s.completed_at_ms.map(|t| t.to_string()).unwrap_or_default(),
            s.excluded.to_string(),
            s.exclusion_reason
                .as_deref()
                .map(|r| export::text_cell(r, false))
                .unwrap_or_default(),
        ])
        .map_err(ApiError::internal)?;
    }
    let bytes = w.into_inner().map_err(ApiError::internal)?;
    let mut res = bytes.into_response();
    let h = res.headers_mut();
    h.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/csv; charset=utf-8"),
    );
    h.insert(
        header::CONTENT_DISPOSITION,
        HeaderValue::from_static("attachment; filename=\"approvals.csv\""),
    );
    Ok(res)
}

/// A session id as the collector makes them (32 hex digits); 400 naming `id` otherwise.
fn session_id(id: &str) -> Result<(), ApiError> {
    if id.len() == 32 && id.bytes().all(|b| b.is_ascii_hexdigit()) {
        Ok(())
    } else {
        Err(ApiError::field(
            StatusCode::BAD_REQUEST,
            "id",
            "a session id is 32 hex digits",
        ))
    }
}

/// A request about one session: the admin token, then a well-formed session id.
fn session_request(state: &Shared, headers: &HeaderMap, id: &str) -> Result<(), ApiError> {
    require_admin(headers, &state.admin_token)?;
    session_id(id)
}

/// `GET /api/v1/admin/sessions/{id}/records`: the session as the JSON export has it.
pub async fn session_records(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    session_request(&state, &headers, &id)?;
    let found = state
        .db
        .read(move |conn| db::load_session(conn, &id))
        .await?;
    let (s, excluded) = found.ok_or_else(|| ApiError::not_found("session"))?;
    Ok(Json(export::session_json(&s, excluded.as_deref())?))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Exclusion {
    reason: String,
}

/// `POST /api/v1/admin/sessions/{id}/exclusion` `{"reason": "..."}`: leaves the session out
/// of the analysis and the balance, keeping its data.
pub async fn exclude(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<String>,
    raw: Result<Bytes, BytesRejection>,
) -> Result<Json<Value>, ApiError> {
    session_request(&state, &headers, &id)?;
    require_json(&headers)?;
    let req: Exclusion = from_body(&body(raw)?)?;
    let reason = req.reason.trim().to_string();
    if reason.is_empty()
        || reason.chars().count() > MAX_REASON
        || reason.chars().any(char::is_control)
    {
        return Err(ApiError::field(
            StatusCode::UNPROCESSABLE_ENTITY,
            "reason",
            format!("invalid `reason`: 1 to {MAX_REASON} characters, no control characters"),
        ));
    }
    set(&state, id, Some(reason)).await
}

/// `DELETE /api/v1/admin/sessions/{id}/exclusion`: lifts the exclusion.
pub async fn lift(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<String>,
) -> Result<Json<Value>, ApiError> {
    session_request(&state, &headers, &id)?;
    set(&state, id, None).await
}

async fn set(state: &Shared, id: String, reason: Option<String>) -> Result<Json<Value>, ApiError> {
    let clock = state.clock.clone();
    let (sid, why) = (id.clone(), reason.clone());
    state
        .db
        .write(move |conn| db::set_exclusion(conn, &sid, why.as_deref(), clock.now_ms()))
        .await?;
    Ok(Json(json!({
        "session_id": id,
        "excluded": reason.is_some(),
        "exclusion_reason": reason,
    })))
}

/// `DELETE /api/v1/admin/sessions/{id}`: a withdrawal, by session: deletes every session and
/// record of that session's participant in its study.
pub async fn withdraw_session(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<String>,
) -> Result<Json<db::Deleted>, ApiError> {
    session_request(&state, &headers, &id)?;
    withdraw(&state, move |conn, now| {
        db::withdraw(conn, db::Withdrawing::Session(&id), now)
    })
    .await
}

/// The query of a withdrawal by participant id (each part checked by name in the handler).
#[derive(Deserialize)]
pub struct WithdrawalQuery {
    study: Option<String>,
    platform: Option<String>,
    id: Option<String>,
    /// Anything else, refused by name.
    #[serde(flatten)]
    other: std::collections::BTreeMap<String, String>,
}

/// `DELETE /api/v1/admin/participants?study=&platform=&id=`: a withdrawal, by participant id
/// (compared normalized, as the repeat check does).
pub async fn withdraw_participant(
    State(state): State<Shared>,
    headers: HeaderMap,
    query: Result<Query<WithdrawalQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Json<db::Deleted>, ApiError> {
    require_admin(&headers, &state.admin_token)?;
    let Query(q) = query.map_err(|e| ApiError::new(StatusCode::BAD_REQUEST, e.body_text()))?;
    if let Some(name) = q.other.keys().next() {
        return Err(ApiError::field(
            StatusCode::BAD_REQUEST,
            name.clone(),
            format!("unknown query parameter `{name}`: a withdrawal takes study, platform and id"),
        ));
    }
    let part = |name: &str, v: Option<String>, max: usize| {
        v.filter(|v| !v.is_empty() && v.len() <= max)
            .ok_or_else(|| {
                ApiError::field(
                    StatusCode::BAD_REQUEST,
                    name,
                    format!("`{name}` is required, 1-{max} characters"),
                )
            })
    };
    let study = part("study", q.study, 64)?;
    let platform = part("platform", q.platform, 64)?;
    let id = part("id", q.id, 256)?;
    check_study_id(&study).map_err(|e| {
        ApiError::field(
            StatusCode::BAD_REQUEST,
            "study",
            e.error.replace("study_id", "study"),
        )
    })?;
    withdraw(&state, move |conn, now| {
        let key = db::participant_key(&platform, &id);
        let platform = db::platform_name(&platform);
        db::withdraw(
            conn,
            db::Withdrawing::Participant(&study, &platform, &key),
            now,
        )
    })
    .await
}

async fn withdraw(
    state: &Shared,
    f: impl FnOnce(&mut Connection, i64) -> Result<db::Deleted, ApiError> + Send + 'static,
) -> Result<Json<db::Deleted>, ApiError> {
    let clock = state.clock.clone();
    let done = state.db.write(move |conn| f(conn, clock.now_ms())).await?;
    Ok(Json(done))
}

/// `GET /api/v1/admin/audit`: the withdrawals, oldest first (counts only).
pub async fn audit(
    State(state): State<Shared>,
    headers: HeaderMap,
) -> Result<Json<Value>, ApiError> {
    require_admin(&headers, &state.admin_token)?;
    let entries = state
        .db
        .read(|conn| {
            let mut stmt = conn.prepare(
                "SELECT at_ms, action, study_id, sessions, records FROM audit ORDER BY rowid",
            )?;
            let rows = stmt.query_map([], |r| {
                Ok(
                    json!({"at_ms": r.get::<_, i64>(0)?, "action": r.get::<_, String>(1)?,
                          "study_id": r.get::<_, String>(2)?, "sessions": r.get::<_, i64>(3)?,
                          "records": r.get::<_, i64>(4)?}),
                )
            })?;
            Ok(rows.collect::<rusqlite::Result<Vec<Value>>>()?)
        })
        .await?;
    Ok(Json(json!({ "audit": entries })))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn held(n: [i64; 3]) -> [db::RowHolders; 3] {
        n.map(|participants| db::RowHolders {
            participants,
            ..Default::default()
        })
    }

    #[test]
    fn rows_more_than_one_apart_are_uneven() {
        let flags = |n| {
            balance(held(n))
                .iter()
                .map(|r| r.uneven)
                .collect::<Vec<_>>()
        };
        assert_eq!(flags([3, 2, 1]), [true, false, true]);
        assert_eq!(
            flags([2, 2, 1]),
            [false, false, false],
            "what assignment keeps"
        );
        assert_eq!(flags([5, 1, 1]), [true, true, true]);
        assert_eq!(flags([0, 0, 0]), [false, false, false]);
        // The even share: 7 participants over 3 rows, rounded up.
        assert_eq!(balance(held([3, 2, 2]))[0].target, 3);
        assert_eq!(balance(held([2, 2, 2]))[0].target, 2);
    }

    #[test]
    fn the_median_is_the_middle_value_or_the_mean_of_the_two() {
        assert_eq!(median(vec![]), None);
        assert_eq!(median(vec![5.0]), Some(5.0));
        assert_eq!(median(vec![9.0, 1.0, 4.0]), Some(4.0));
        assert_eq!(median(vec![9.0, 1.0, 4.0, 2.0]), Some(3.0));
    }
}
