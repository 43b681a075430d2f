//! The export: JSON with everything nested, and long-format CSV tables (trials,
//! questionnaires, per-mission measures) that R's `read.csv` and pandas' `read_csv` read as is:
//! a header row, one observation per row, `true`/`false` for booleans, empty cells for missing
//! values.
//!
//! Streamed: a blocking task reads the sessions one at a time from one snapshot
//! ([`db::for_each_session`]) and writes each one's JSON object or CSV rows into 64 KiB chunks
//! that the response sends as they come (at most 8 chunks wait), so memory holds one session
//! and a few chunks whatever the database's size. An error after the first byte aborts the
//! response (the client sees a truncated transfer, never a short file that looks whole).
//!
//! CSV cells that hold text are made safe for spreadsheets unless `raw` is asked for
//! ([`text_cell`]): a leading `=`, `+`, `-` or `@` gets a `'` (OWASP's advice for CSV
//! injection), and control characters other than newline are written as `\u00XX`. Numeric
//! columns are never touched, so `-3.5` stays a number.

use std::io::{self, Write};
use std::path::Path;
use std::pin::Pin;
use std::task::{Context, Poll};

use crate::analysis::{self, MissionMeasures};
use crate::record::{ItemValue, QuestionnaireRecord, Record, RecordKind, SessionMeta, TrialRecord};
use crate::session::{self, MissionOutcome, SessionData};
use crate::strategy::Strategy;
use axum::body::Body;
use axum::http::{HeaderValue, header};
use axum::response::Response;
use bytes::Bytes;
use rusqlite::Connection;
use serde_json::{Value, json};
use tokio::sync::mpsc;

use super::db::{self, SessionRow, condition_order};
use super::error::ApiError;
use super::{admin, columns};

/// Which export.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Json,
    Trials,
    Questionnaires,
    Missions,
    Wide,
    Sessions,
    Events,
}

impl Kind {
    /// The CSV tables, by their `table=` name.
    pub const TABLES: [Kind; 6] = [
        Kind::Trials,
        Kind::Questionnaires,
        Kind::Missions,
        Kind::Wide,
        Kind::Sessions,
        Kind::Events,
    ];

    /// The CSV table named `name` (`trials`, ...).
    pub fn table(name: &str) -> Option<Kind> {
        Kind::TABLES
            .into_iter()
            .find(|k| k.columns().is_some_and(|t| t.name == name))
    }

    /// The table's columns (none for the JSON export).
    pub fn columns(self) -> Option<columns::Table> {
        Some(match self {
            Kind::Json => return None,
            Kind::Trials => columns::trials(),
            Kind::Questionnaires => columns::questionnaires(),
            Kind::Missions => columns::missions(),
            Kind::Wide => columns::wide(),
            Kind::Sessions => columns::sessions(),
            Kind::Events => columns::events(),
        })
    }

    /// Its content type and file name.
    fn file(self) -> (&'static str, String) {
        match self.columns() {
            None => ("application/json", "trustaware.json".to_string()),
            Some(t) => (CSV, format!("{}.csv", t.name)),
        }
    }
}

const CSV: &str = "text/csv; charset=utf-8";

/// Bytes per chunk sent, and chunks that may wait for the client.
const CHUNK: usize = 64 * 1024;
const CHUNKS_WAITING: usize = 8;

/// The export of the database at `path` (only `study`'s sessions, if given) as a streamed
/// response (a 500 if it cannot be opened).
pub async fn stream(
    path: &Path,
    kind: Kind,
    study: Option<String>,
    raw: bool,
) -> Result<Response, ApiError> {
    let path = path.to_path_buf();
    let (tx, rx) = mpsc::channel::<io::Result<Bytes>>(CHUNKS_WAITING);
    let (opened_tx, opened) = tokio::sync::oneshot::channel::<Result<(), ApiError>>();
    tokio::task::spawn_blocking(move || {
        let conn = match db::open_reader(&path) {
            Ok(c) => c,
            Err(e) => {
                let _ = opened_tx.send(Err(e.into()));
                return;
            }
        };
        let _ = opened_tx.send(Ok(()));
        let mut out = Chunks {
            buf: Vec::with_capacity(CHUNK),
            tx: tx.clone(),
        };
        let done = write(&conn, kind, study.as_deref(), raw, &mut out)
            .and_then(|()| out.send().map_err(ApiError::internal));
        if done.is_err() && !tx.is_closed() {
            let _ = tx.blocking_send(Err(io::Error::other("the export failed")));
        }
    });
    opened.await.map_err(ApiError::internal)??;
    let (content_type, filename) = kind.file();
    let mut res = Response::new(Body::new(ChannelBody(rx)));
    let h = res.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{filename}\"")) {
        h.insert(header::CONTENT_DISPOSITION, v);
    }
    Ok(res)
}

/// Writes the whole export of `kind` from `conn` (only `study`'s sessions, if given) to `out`,
/// session by session.
pub fn write(
    conn: &Connection,
    kind: Kind,
    study: Option<&str>,
    raw: bool,
    out: &mut impl Write,
) -> Result<(), ApiError> {
    let Some(table) = kind.columns() else {
        let mut json = JsonExport::start(out)?;
        db::for_each_session(conn, study, |s, excluded| {
            json.session(&s, excluded.as_deref())
        })?;
        return json.finish();
    };
    let mut w = csv::Writer::from_writer(out);
    w.write_record(table.header()).map_err(ApiError::internal)?;
    db::for_each_session(conn, study, |s, excluded| {
        let cells = session_cells(&s, excluded.as_deref(), raw)?;
        let rows = match kind {
            Kind::Trials => trial_rows(&s, &cells)?,
            Kind::Questionnaires => questionnaire_rows(&s, &cells, raw)?,
            Kind::Missions => mission_rows(&s, &cells, raw)?,
            Kind::Wide => vec![wide_row(&s, cells, raw)?],
            Kind::Sessions => vec![session_row(&s, cells, raw)?],
            _ => event_rows(&s, &cells, raw)?,
        };
        for row in rows {
            w.write_record(&row).map_err(ApiError::internal)?;
        }
        Ok(())
    })?;
    w.flush().map_err(ApiError::internal)
}

/// The JSON export written session by session: `{"sessions":[...]}`.
struct JsonExport<'a, W: Write> {
    out: &'a mut W,
    first: bool,
}

impl<'a, W: Write> JsonExport<'a, W> {
    fn start(out: &'a mut W) -> Result<Self, ApiError> {
        out.write_all(b"{\"sessions\":[")
            .map_err(ApiError::internal)?;
        Ok(JsonExport { out, first: true })
    }

    fn session(&mut self, s: &SessionRow, excluded: Option<&str>) -> Result<(), ApiError> {
        if !self.first {
            self.out.write_all(b",").map_err(ApiError::internal)?;
        }
        self.first = false;
        serde_json::to_writer(&mut *self.out, &session_json(s, excluded)?)
            .map_err(ApiError::internal)
    }

    fn finish(self) -> Result<(), ApiError> {
        self.out.write_all(b"]}").map_err(ApiError::internal)
    }
}

/// The JSON export of sessions that were never stored (an in-silico pilot's,
/// [`crate::sim::pilot`]), byte for byte in the format `GET /api/v1/export?format=json`
/// writes; the error says what failed.
pub fn write_json_sessions(sessions: &[SessionRow], out: &mut impl Write) -> Result<(), String> {
    let mut json = JsonExport::start(out).map_err(export_failed)?;
    for s in sessions {
        json.session(s, None).map_err(export_failed)?;
    }
    json.finish().map_err(export_failed)
}

fn export_failed(e: ApiError) -> String {
    e.cause.unwrap_or(e.error)
}

/// An `io::Write` that sends every [`CHUNK`] bytes to the response; `BrokenPipe` once the
/// client is gone, which stops the export.
struct Chunks {
    buf: Vec<u8>,
    tx: mpsc::Sender<io::Result<Bytes>>,
}

impl Chunks {
    fn send(&mut self) -> io::Result<()> {
        if self.buf.is_empty() {
            return Ok(());
        }
        let chunk = Bytes::from(std::mem::replace(&mut self.buf, Vec::with_capacity(CHUNK)));
        self.tx
            .blocking_send(Ok(chunk))
            .map_err(|_| io::Error::new(io::ErrorKind::BrokenPipe, "the client left"))
    }
}

impl Write for Chunks {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        self.buf.extend_from_slice(data);
        if self.buf.len() >= CHUNK {
            self.send()?;
        }
        Ok(data.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// The response body: the chunks as the export task sends them.
struct ChannelBody(mpsc::Receiver<io::Result<Bytes>>);

impl http_body::Body for ChannelBody {
    type Data = Bytes;
    type Error = io::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Bytes>, io::Error>>> {
        self.0
            .poll_recv(cx)
            .map(|chunk| chunk.map(|c| c.map(http_body::Frame::data)))
    }
}

/// A CSV cell holding text, safe to open in a spreadsheet (unless `raw`): control characters
/// other than `\n` become `\u00XX`, and a leading `=`, `+`, `-` or `@` gets a `'` so the
/// spreadsheet shows the text instead of running it as a formula. (A leading tab or carriage
/// return, the other triggers, is already escaped by then.)
pub fn text_cell(s: &str, raw: bool) -> String {
    if raw {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len() + 1);
    for c in s.chars() {
        if c.is_control() && c != '\n' {
            out.push_str(&format!("\\u{:04x}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    if out.starts_with(['=', '+', '-', '@']) {
        out.insert(0, '\'');
    }
    out
}

fn parse(text: &str) -> Result<Value, ApiError> {
    serde_json::from_str(text).map_err(ApiError::internal)
}

/// A session's object in the JSON export, with the researcher's exclusion reason if any.
pub fn session_json(s: &SessionRow, excluded: Option<&str>) -> Result<Value, ApiError> {
    let mut records = Vec::with_capacity(s.records.len());
    for r in &s.records {
        let mut rec = json!({
            "seq": r.seq,
            "kind": r.kind,
            "data": parse(&r.data)?,
            "received_at_ms": r.received_ms,
        });
        if let Some(extra) = &r.extra {
            rec["extra"] = parse(extra)?;
        }
        records.push(rec);
    }
    Ok(json!({
        "session_id": s.id,
        "study_id": s.study_id,
        "participant": parse(&s.participant)?,
        "participant_key": s.participant_key,
        "attempt": s.attempt,
        "attempt_of": s.attempt_of,
        "pilot": s.pilot,
        "config_hash": s.config_hash,
        "client": s.client.as_deref().map(parse).transpose()?,
        "order_row": s.order_row,
        "condition_order": condition_order(s.order_row),
        "created_at_ms": s.created_ms,
        "last_seen_at_ms": s.last_seen_ms,
        "completed": s.completed_ms.is_some(),
        "completed_at_ms": s.completed_ms,
        "acked_through": s.acked_through,
        "excluded": excluded.is_some(),
        "exclusion_reason": excluded,
        "records": records,
    }))
}

/// The cells of [`columns::session_columns`].
fn session_cells(
    s: &SessionRow,
    excluded: Option<&str>,
    raw: bool,
) -> Result<Vec<String>, ApiError> {
    // The last session_meta decides `simulated` (empty when the page sent none) and the
    // condition order the page actually ran, which differs from the collector's assignment
    // when the study counterbalances itself (`fixed`) or fell back to its own order.
    let mut simulated = String::new();
    for r in s.records.iter().filter(|r| r.kind == "session_meta") {
        let meta: SessionMeta = serde_json::from_str(&r.data).map_err(ApiError::internal)?;
        simulated = meta.simulated.to_string();
    }
    Ok(vec![
        text_cell(&s.id, raw),
        text_cell(&s.study_id, raw),
        text_cell(&s.platform, raw),
        text_cell(&s.participant_id, raw),
        used_order(s)?.join("|"),
        s.order_row.to_string(),
        condition_order(s.order_row).join("|"),
        s.completed_ms.is_some().to_string(),
        simulated,
        excluded.is_some().to_string(),
        excluded.map(|r| text_cell(r, raw)).unwrap_or_default(),
    ])
}

fn typed<T: serde::de::DeserializeOwned>(
    s: &SessionRow,
    kind: &str,
) -> Result<Vec<(i64, T)>, ApiError> {
    s.records
        .iter()
        .filter(|r| r.kind == kind)
        .map(|r| {
            Ok((
                r.seq,
                serde_json::from_str(&r.data).map_err(ApiError::internal)?,
            ))
        })
        .collect()
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// The condition order the page ran: its last `session_meta`'s, else the collector's row.
fn used_order(s: &SessionRow) -> Result<Vec<&'static str>, ApiError> {
    let mut order = condition_order(s.order_row);
    for r in s.records.iter().filter(|r| r.kind == "session_meta") {
        let meta: SessionMeta = serde_json::from_str(&r.data).map_err(ApiError::internal)?;
        order = meta.condition_order.iter().map(|x| x.name()).collect();
    }
    Ok(order)
}

/// The attempt of each record: the session's own attempt number (a session opened without
/// the earlier one's token), plus the restarts within it that older pages recorded (see
/// [`analysis::attempts`]).
fn attempts(s: &SessionRow) -> Vec<u32> {
    let base = u32::try_from(s.attempt).unwrap_or(0);
    let names: Vec<Option<String>> = s
        .records
        .iter()
        .map(|r| {
            (r.kind == "event")
                .then(|| serde_json::from_str::<Value>(&r.data).ok())
                .flatten()
                .and_then(|v| v.get("name").and_then(Value::as_str).map(str::to_string))
        })
        .collect();
    analysis::attempts(
        s.records
            .iter()
            .zip(&names)
            .map(|(r, n)| (r.kind.as_str(), n.as_deref())),
    )
    .into_iter()
    .map(|a| a + base)
    .collect()
}

/// 1-based position of a mission in the session: the order position of its strategy.
fn order_position(mission: u32) -> String {
    (u64::from(mission) + 1).to_string()
}

/// The trials table's rows of one session (every cell after the session's is a number, a
/// boolean or a strategy name).
fn trial_rows(s: &SessionRow, cells: &[String]) -> Result<Vec<Vec<String>>, ApiError> {
    let mut rows = Vec::new();
    {
        let attempt = attempts(s);
        for (r, attempt) in s
            .records
            .iter()
            .zip(&attempt)
            .filter(|(r, _)| r.kind == "trial")
        {
            let t: TrialRecord = serde_json::from_str(&r.data).map_err(ApiError::internal)?;
            let a = &t.agent;
            let mut row = cells.to_vec();
            row.extend([
                r.seq.to_string(),
                attempt.to_string(),
                t.mission.to_string(),
                t.strategy.name().to_string(),
                order_position(t.mission),
                t.site.to_string(),
                t.reading.to_string(),
                t.threat.to_string(),
                t.recommendation.index().to_string(),
                t.action.index().to_string(),
                t.followed.to_string(),
                t.health_before.to_string(),
                t.health_after.to_string(),
                t.time_before_s.to_string(),
                t.time_after_s.to_string(),
                opt(t.response_time_ms),
                opt(t.trust_rating),
                a.trust_estimate.to_string(),
                a.theta_hat.alpha0.to_string(),
                a.theta_hat.beta0.to_string(),
                a.theta_hat.v_s.to_string(),
                a.theta_hat.v_f.to_string(),
                a.health_weight_estimate.to_string(),
                a.robot_health_weight.to_string(),
                a.q[0].to_string(),
                a.q[1].to_string(),
                a.fit.map(|f| f.iterations.to_string()).unwrap_or_default(),
                opt(a.fit.map(|f| f.gradient_norm)),
                a.fit.map(|f| f.converged.to_string()).unwrap_or_default(),
                r.received_ms.to_string(),
            ]);
            rows.push(row);
        }
    }
    Ok(rows)
}

/// The questionnaires table's rows of one session: a text answer, the item's id, subscale and
/// other text are text cells, a numeric answer (or expected answer) stays a number.
fn questionnaire_rows(
    s: &SessionRow,
    cells: &[String],
    raw: bool,
) -> Result<Vec<Vec<String>>, ApiError> {
    let mut rows = Vec::new();
    {
        let order = used_order(s)?;
        for (seq, q) in typed::<QuestionnaireRecord>(s, "questionnaire")? {
            let strategy = q
                .mission
                .and_then(|m| order.get(m as usize).copied())
                .unwrap_or("");
            let cell = |v: Option<&ItemValue>| match v {
                Some(ItemValue::Number(x)) => x.to_string(),
                Some(ItemValue::Text(t)) => text_cell(t, raw),
                None => String::new(),
            };
            for (i, item) in q.items.iter().enumerate() {
                let value = cell(item.value.as_ref());
                let mut row = cells.to_vec();
                row.extend([
                    seq.to_string(),
                    q.instrument.name().to_string(),
                    q.mission.map(|m| m.to_string()).unwrap_or_default(),
                    strategy.to_string(),
                    match q.mission {
                        Some(m) if !strategy.is_empty() => order_position(m),
                        _ => String::new(),
                    },
                    i.to_string(),
                    text_cell(&item.id, raw),
                    value,
                    opt(item.min),
                    opt(item.max),
                    item.reverse.map(|r| r.to_string()).unwrap_or_default(),
                    item.subscale
                        .as_deref()
                        .map(|t| text_cell(t, raw))
                        .unwrap_or_default(),
                    opt(item.response_time_ms),
                    item.other_text
                        .as_deref()
                        .map(|t| text_cell(t, raw))
                        .unwrap_or_default(),
                    cell(item.attention.as_ref().map(|a| &a.expected)),
                    item.attention
                        .as_ref()
                        .map(|a| a.passed.to_string())
                        .unwrap_or_default(),
                ]);
                rows.push(row);
            }
        }
    }
    Ok(rows)
}

/// A session's stored records, typed for the pipeline. They were validated when they arrived,
/// so a failure here is the collector's own.
fn session_records(s: &SessionRow) -> Result<Vec<Record<SessionData>>, ApiError> {
    s.records
        .iter()
        .map(|r| {
            let kind = RecordKind::from_name(&r.kind)
                .ok_or_else(|| ApiError::internal(format!("stored kind {:?}", r.kind)))?;
            let de = &mut serde_json::Deserializer::from_str(&r.data);
            let data = SessionData::deserialize(kind, de, "data").map_err(ApiError::internal)?;
            Ok(Record {
                seq: r.seq,
                kind,
                data,
            })
        })
        .collect()
}

/// The missions table's rows of one session: only its last attempt (the earlier ones are in
/// the trials table), each mission kept with its measures or excluded with its reason.
fn mission_rows(s: &SessionRow, cells: &[String], raw: bool) -> Result<Vec<Vec<String>>, ApiError> {
    let decided = session::missions(&session_records(s)?);
    let attempt = session_attempt(s, decided.attempt);
    Ok(decided
        .missions
        .iter()
        .map(|m| {
            let mut row = cells.to_vec();
            row.push(attempt.clone());
            row.extend(mission_cells(m, raw));
            row
        })
        .collect())
}

/// The attempt number of a session's `attempt`-th restart.
fn session_attempt(s: &SessionRow, attempt: u32) -> String {
    (attempt + u32::try_from(s.attempt).unwrap_or(0)).to_string()
}

/// The cells of one mission in the missions table after `attempt` (the exclusion reason is a
/// text cell).
fn mission_cells(m: &MissionOutcome, raw: bool) -> Vec<String> {
    let summary = m.summary.as_ref();
    let kept = m.measures.as_ref().ok();
    let measure = |f: fn(&MissionMeasures) -> String| kept.map(f).unwrap_or_default();
    let excluded = m.measures.as_ref().err();
    let costs = summary.and_then(|m| m.decision_costs);
    vec![
        m.mission.to_string(),
        summary
            .and_then(|m| m.ended_by)
            .map(|e| e.name().to_string())
            .unwrap_or_default(),
        m.strategy.map(|s| s.name().to_string()).unwrap_or_default(),
        order_position(m.mission),
        m.sites.to_string(),
        measure(|x| x.agreements.to_string()),
        opt(summary.and_then(|m| m.initial_trust_rating)),
        measure(|x| opt(x.average_trust)),
        measure(|x| opt(x.end_trust)),
        measure(|x| x.health_left_pct.to_string()),
        measure(|x| x.unsearched_sites.to_string()),
        measure(|x| x.health_scored_pct.to_string()),
        measure(|x| x.time_spent_pct.to_string()),
        m.limits.time_limit_s.to_string(),
        opt(m.reported_health_weight()),
        measure(|x| opt(x.performance)),
        opt(summary.map(|m| m.performance)),
        excluded.is_some().to_string(),
        excluded.map(|e| e.code().to_string()).unwrap_or_default(),
        excluded
            .map(|e| text_cell(&e.to_string(), raw))
            .unwrap_or_default(),
        opt(costs.map(|c| c.health)),
        opt(costs.map(|c| c.time)),
        opt(costs.map(crate::study::break_even)),
        opt(summary.and_then(|m| m.drone_concentration)),
        summary
            .and_then(|m| m.threat_belief)
            .map(|b| b.name().to_string())
            .unwrap_or_default(),
    ]
}

/// The wide table's row of one session: the missions table's measures of its last attempt,
/// picked by column name for each strategy (empty where that strategy's mission is missing).
fn wide_row(s: &SessionRow, mut cells: Vec<String>, raw: bool) -> Result<Vec<String>, ApiError> {
    let decided = session::missions(&session_records(s)?);
    cells.push(session_attempt(s, decided.attempt));
    // The missions table's columns after the session's and `attempt`, as mission_cells has them.
    let names: Vec<String> = columns::missions()
        .columns
        .into_iter()
        .skip(columns::session_columns().len() + 1)
        .map(|c| c.name)
        .collect();
    let measures = columns::wide_measures();
    for strategy in Strategy::ALL {
        let mission = decided
            .missions
            .iter()
            .find(|m| m.strategy == Some(strategy))
            .map(|m| mission_cells(m, raw));
        for measure in &measures {
            let at = names.iter().position(|n| *n == measure.name);
            cells.push(
                mission
                    .as_ref()
                    .zip(at)
                    .map(|(m, i)| m[i].clone())
                    .unwrap_or_default(),
            );
        }
    }
    Ok(cells)
}

/// The sessions table's row of one session.
fn session_row(s: &SessionRow, mut cells: Vec<String>, raw: bool) -> Result<Vec<String>, ApiError> {
    let meta = typed::<SessionMeta>(s, "session_meta")?
        .pop()
        .map(|(_, m)| m);
    let (mut hidden, mut hidden_ms) = (0u32, 0.0);
    let mut problems: Vec<&str> = Vec::new();
    for (_, e) in typed::<Value>(s, "event")? {
        let name = e.get("name").and_then(Value::as_str);
        if name == Some("clock_paused") {
            hidden += 1;
            hidden_ms += e.get("paused_ms").and_then(Value::as_f64).unwrap_or(0.0);
        }
        if let Some(p) = admin::PROBLEM_EVENTS.iter().find(|p| Some(**p) == name) {
            problems.push(p);
        }
    }
    let problem_events = problems.len();
    problems.sort_unstable();
    problems.dedup();
    let end = s.completed_ms.unwrap_or(s.last_seen_ms);
    let text = |t: Option<&str>| t.map(|t| text_cell(t, raw)).unwrap_or_default();
    let window = meta.as_ref().and_then(|m| m.window);
    cells.extend([
        s.attempt.to_string(),
        s.created_ms.to_string(),
        s.last_seen_ms.to_string(),
        s.completed_ms.map(|t| t.to_string()).unwrap_or_default(),
        ((end - s.created_ms).max(0) as f64 / 1000.0).to_string(),
        s.records.len().to_string(),
        text(meta.as_ref().map(|m| m.app_version.as_str())),
        text(s.config_hash.as_deref()),
        text(meta.as_ref().and_then(|m| m.user_agent.as_deref())),
        window.map(|w| w.width.to_string()).unwrap_or_default(),
        window.map(|w| w.height.to_string()).unwrap_or_default(),
        hidden.to_string(),
        hidden_ms.to_string(),
        problem_events.to_string(),
        problems.join("|"),
    ]);
    Ok(cells)
}

/// The events table's rows of one session (the name and the whole event are text cells).
fn event_rows(s: &SessionRow, cells: &[String], raw: bool) -> Result<Vec<Vec<String>>, ApiError> {
    let attempt = attempts(s);
    let mut rows = Vec::new();
    for (r, attempt) in s
        .records
        .iter()
        .zip(&attempt)
        .filter(|(r, _)| r.kind == "event")
    {
        let e: Value = parse(&r.data)?;
        let client_ts = r
            .extra
            .as_deref()
            .map(parse)
            .transpose()?
            .and_then(|x| x.get("client_ts").and_then(Value::as_i64));
        let mut row = cells.to_vec();
        row.extend([
            r.seq.to_string(),
            attempt.to_string(),
            text_cell(e.get("name").and_then(Value::as_str).unwrap_or(""), raw),
            e.get("mission")
                .and_then(Value::as_u64)
                .map(|m| m.to_string())
                .unwrap_or_default(),
            client_ts.map(|t| t.to_string()).unwrap_or_default(),
            r.received_ms.to_string(),
            text_cell(&r.data, raw),
        ]);
        rows.push(row);
    }
    Ok(rows)
}
