//! The SQLite store: schema migrations, and the writes, all on one writer thread.
//!
//! One connection owned by one thread does every write, in the order requests arrive, so two
//! session creations never see the same counts and a batch's duplicate check cannot race. Each
//! request is one transaction; its answer is sent after `COMMIT` returns (WAL, `synchronous =
//! FULL`: the commit is on disk). Reads for the export and the status view use their own
//! connections, which WAL lets run beside the writer.

use std::path::{Path, PathBuf};
use std::sync::mpsc;

use axum::http::StatusCode;
use rusqlite::{Connection, OptionalExtension, params};
use serde::Serialize;

use super::error::ApiError;
use super::replay::{SessionFacts, StoredRecord};
use super::study::CompletionRule;
use crate::strategy::Strategy;

pub use crate::study::LATIN_SQUARE;

/// Migrations, in order; `PRAGMA user_version` is how many have run.
const MIGRATIONS: &[&str] = &[
    r#"
CREATE TABLE sessions (
    id              TEXT PRIMARY KEY,
    study_id        TEXT NOT NULL,
    platform        TEXT NOT NULL,
    participant_id  TEXT NOT NULL,
    participant     TEXT NOT NULL,   -- the participant object as sent (JSON)
    config_hash     TEXT,
    client          TEXT,            -- the client object as sent (JSON)
    order_row       INTEGER NOT NULL,
    created_ms      INTEGER NOT NULL,
    last_seen_ms    INTEGER NOT NULL,
    completed_ms    INTEGER,
    acked_through   INTEGER NOT NULL DEFAULT -1
);
CREATE INDEX sessions_participant ON sessions (study_id, platform, participant_id);
CREATE TABLE records (
    session_id  TEXT NOT NULL REFERENCES sessions (id),
    seq         INTEGER NOT NULL,
    kind        TEXT NOT NULL,
    data        TEXT NOT NULL,       -- the record's data (JSON, keys sorted)
    extra       TEXT,                -- other envelope fields (JSON), if any
    received_ms INTEGER NOT NULL,
    PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;
"#,
    r#"
-- Who may write a session, which attempt of a participant it is, and whether it counts.
ALTER TABLE sessions ADD COLUMN participant_key TEXT;  -- participant_id normalized (participant_key())
ALTER TABLE sessions ADD COLUMN token TEXT;            -- the write secret; NULL: read-only (made before tokens)
ALTER TABLE sessions ADD COLUMN attempt INTEGER NOT NULL DEFAULT 0;
ALTER TABLE sessions ADD COLUMN attempt_of TEXT;       -- the participant's attempt 0, NULL for it
ALTER TABLE sessions ADD COLUMN pilot INTEGER NOT NULL DEFAULT 0;  -- simulated: no live code, not counted
ALTER TABLE sessions ADD COLUMN rule_met INTEGER;      -- 1: completed with the completion rule met
UPDATE sessions SET participant_key = participant_id;
CREATE INDEX sessions_participant_key ON sessions (study_id, platform, participant_key);
"#,
    r#"
-- The researcher's exclusion (the console, docs/collector.md): the session stays stored and
-- exported, but the analysis and the Latin-square balance leave it out.
ALTER TABLE sessions ADD COLUMN excluded_reason TEXT;   -- NULL: not excluded
ALTER TABLE sessions ADD COLUMN excluded_ms INTEGER;
-- The console reads records by kind (events, summaries) across sessions.
CREATE INDEX records_kind ON records (kind, session_id);
"#,
    r#"
-- Withdrawals (the console, docs/api.md): what was deleted, never whose. No id, no participant.
CREATE TABLE audit (
    at_ms     INTEGER NOT NULL,
    action    TEXT NOT NULL,      -- 'withdrawal'
    study_id  TEXT NOT NULL,
    sessions  INTEGER NOT NULL,   -- sessions deleted (a participant's attempts)
    records   INTEGER NOT NULL    -- records deleted
);
"#,
    r#"
-- What the console lists of every session, kept as records are stored instead of read from
-- them at every request (docs/benchmarks.md "the console's requests"): how many records the
-- session has, where its last trial (the highest seq) was, and its missions' durations.
-- Records are deleted only with their session (a withdrawal), so inserts are all these follow.
ALTER TABLE sessions ADD COLUMN record_count INTEGER NOT NULL DEFAULT 0;
ALTER TABLE sessions ADD COLUMN last_trial_seq INTEGER;  -- NULL: no trial yet
ALTER TABLE sessions ADD COLUMN last_mission INTEGER;
ALTER TABLE sessions ADD COLUMN last_site INTEGER;
UPDATE sessions SET
    record_count = (SELECT COUNT(*) FROM records r WHERE r.session_id = sessions.id),
    last_trial_seq = (SELECT MAX(r.seq) FROM records r
                      WHERE r.session_id = sessions.id AND r.kind = 'trial');
UPDATE sessions SET
    last_mission = (SELECT json_extract(r.data, '$.mission') FROM records r
                    WHERE r.session_id = sessions.id AND r.seq = sessions.last_trial_seq),
    last_site = (SELECT json_extract(r.data, '$.site') FROM records r
                 WHERE r.session_id = sessions.id AND r.seq = sessions.last_trial_seq)
WHERE last_trial_seq IS NOT NULL;
CREATE TRIGGER records_counted AFTER INSERT ON records BEGIN
    UPDATE sessions SET record_count = record_count + 1 WHERE id = NEW.session_id;
END;
CREATE TRIGGER records_last_trial AFTER INSERT ON records WHEN NEW.kind = 'trial' BEGIN
    UPDATE sessions SET last_trial_seq = NEW.seq,
                        last_mission = json_extract(NEW.data, '$.mission'),
                        last_site = json_extract(NEW.data, '$.site')
    WHERE id = NEW.session_id AND (last_trial_seq IS NULL OR last_trial_seq < NEW.seq);
END;
-- The missions' durations (admin::durations), kept as summaries are stored.
CREATE TABLE mission_times (
    session_id  TEXT NOT NULL REFERENCES sessions (id) ON DELETE CASCADE,
    seq         INTEGER NOT NULL,
    elapsed_s   REAL,
    sites       REAL,
    PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;
INSERT INTO mission_times
    SELECT session_id, seq, json_extract(data, '$.elapsed_s'), json_extract(data, '$.sites')
    FROM records WHERE kind = 'mission_summary';
CREATE TRIGGER records_mission_time AFTER INSERT ON records
WHEN NEW.kind = 'mission_summary' BEGIN
    INSERT INTO mission_times VALUES (NEW.session_id, NEW.seq,
        json_extract(NEW.data, '$.elapsed_s'), json_extract(NEW.data, '$.sites'));
END;
-- The problem events by name, without reading every event record (admin::problems).
CREATE INDEX records_event_name ON records (json_extract(data, '$.name'), session_id)
    WHERE kind = 'event';
"#,
    r#"
-- sessions.token holds the write secret's digest, `sha256:<hex>` (token_digest), never the
-- secret: a copy of the database (a backup, a file shared with a colleague) lets nobody write
-- to a session. The data step (hash_tokens) digests the tokens stored before.
SELECT 1;
"#,
    r#"
-- The replay check of /complete (collector/replay.rs): the seeds the collector drew for the
-- session's missions, and why the replay refused it. A rejected session gets no code, holds no
-- Latin-square row and is exported as excluded with its reason.
ALTER TABLE sessions ADD COLUMN mission_seeds TEXT;     -- JSON [s0, s1, s2]; NULL: made before
ALTER TABLE sessions ADD COLUMN rejected_reason TEXT;   -- 'reject: ...'; NULL: not rejected
ALTER TABLE sessions ADD COLUMN rejected_ms INTEGER;
"#,
    r#"
-- sessions.platform holds the platform's name as the repeat check compares it (platform_name:
-- case and width folded), and participant_key narrows fullwidth forms; the data step
-- (normalize_platforms) rewrites the sessions stored before. The participant object keeps the
-- platform as sent.
SELECT 1;
"#,
];

/// Opens (creating if needed) the database and runs the migrations it lacks.
pub fn open(path: &Path) -> Result<Connection, String> {
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let mut conn =
        Connection::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
    let setup = || -> rusqlite::Result<()> {
        conn.busy_timeout(std::time::Duration::from_secs(10))?;
        let mode: String = conn.query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))?;
        if !mode.eq_ignore_ascii_case("wal") {
            return Err(rusqlite::Error::InvalidQuery);
        }
        conn.execute_batch("PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON;")?;
        Ok(())
    };
    setup().map_err(|e| format!("cannot set up {} (WAL mode): {e}", path.display()))?;
    migrate(&mut conn).map_err(|e| format!("migrating {}: {e}", path.display()))?;
    Ok(conn)
}

fn migrate(conn: &mut Connection) -> rusqlite::Result<()> {
    let version: usize = conn.query_row("PRAGMA user_version", [], |r| r.get(0))?;
    for (i, sql) in MIGRATIONS.iter().enumerate().skip(version) {
        let tx = conn.transaction()?;
        tx.execute_batch(sql)?;
        if i == 1 {
            normalize_keys(&tx)?;
        }
        if i == 5 {
            hash_tokens(&tx)?;
        }
        if i == 7 {
            normalize_platforms(&tx)?;
        }
        tx.execute_batch(&format!("PRAGMA user_version = {}", i + 1))?;
        tx.commit()?;
    }
    Ok(())
}

/// How the database keeps a session token: its digest (migration 6), compared with the digest
/// of the token a request gives.
fn token_digest(token: &str) -> String {
    super::study::sha256(token)
}

/// Migration 6's data step: the digest in place of every token stored before it.
fn hash_tokens(tx: &rusqlite::Transaction<'_>) -> rusqlite::Result<()> {
    let rows: Vec<(String, String)> = tx
        .prepare("SELECT id, token FROM sessions WHERE token IS NOT NULL")?
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?
        .collect::<rusqlite::Result<_>>()?;
    let mut update = tx.prepare("UPDATE sessions SET token = ?2 WHERE id = ?1")?;
    for (id, token) in rows {
        update.execute(params![id, token_digest(&token)])?;
    }
    Ok(())
}

/// Migration 8's data step: every stored session's platform name and key as
/// [`platform_name`] and [`participant_key`] make them now.
fn normalize_platforms(tx: &rusqlite::Transaction<'_>) -> rusqlite::Result<()> {
    let rows: Vec<(String, String, String)> = tx
        .prepare("SELECT id, platform, participant_id FROM sessions")?
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))?
        .collect::<rusqlite::Result<_>>()?;
    let mut set =
        tx.prepare("UPDATE sessions SET platform = ?2, participant_key = ?3 WHERE id = ?1")?;
    for (id, platform, pid) in rows {
        set.execute(params![
            id,
            platform_name(&platform),
            participant_key(&platform, &pid)
        ])?;
    }
    Ok(())
}

/// Migration 2's data step: the repeat check's key of every session stored before it.
fn normalize_keys(tx: &rusqlite::Transaction<'_>) -> rusqlite::Result<()> {
    let rows: Vec<(String, String, String)> = tx
        .prepare("SELECT id, platform, participant_id FROM sessions")?
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)))?
        .collect::<rusqlite::Result<_>>()?;
    let mut set = tx.prepare("UPDATE sessions SET participant_key = ?2 WHERE id = ?1")?;
    for (id, platform, pid) in rows {
        set.execute(params![id, participant_key(&platform, &pid)])?;
    }
    Ok(())
}

/// A read-only connection for the export and the status view.
pub fn open_reader(path: &Path) -> rusqlite::Result<Connection> {
    let conn = Connection::open_with_flags(
        path,
        rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY | rusqlite::OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )?;
    conn.busy_timeout(std::time::Duration::from_secs(10))?;
    Ok(conn)
}

type Job = Box<dyn FnOnce(&mut Connection) + Send>;

/// The handle to the writer thread.
#[derive(Clone)]
pub struct Db {
    jobs: mpsc::Sender<Job>,
    path: PathBuf,
}

impl Db {
    /// Starts the writer thread on `conn`.
    pub fn start(conn: Connection, path: PathBuf) -> Db {
        let (jobs, rx) = mpsc::channel::<Job>();
        std::thread::Builder::new()
            .name("trustaware-db".into())
            .spawn(move || {
                let mut conn = conn;
                for job in rx {
                    job(&mut conn);
                }
            })
            .expect("spawning the database thread");
        Db { jobs, path }
    }

    /// The database file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Runs `f` on the writer connection and waits (without blocking the runtime) for its answer.
    pub async fn write<R: Send + 'static>(
        &self,
        f: impl FnOnce(&mut Connection) -> Result<R, ApiError> + Send + 'static,
    ) -> Result<R, ApiError> {
        let (tx, rx) = tokio::sync::oneshot::channel();
        self.jobs
            .send(Box::new(move |conn| {
                let _ = tx.send(f(conn));
            }))
            .map_err(|_| ApiError::internal("database thread stopped"))?;
        rx.await
            .map_err(|_| ApiError::internal("database thread dropped a job"))?
    }

    /// Runs `f` on a fresh read-only connection on the blocking pool.
    pub async fn read<R: Send + 'static>(
        &self,
        f: impl FnOnce(&Connection) -> Result<R, ApiError> + Send + 'static,
    ) -> Result<R, ApiError> {
        let path = self.path.clone();
        tokio::task::spawn_blocking(move || {
            let conn = open_reader(&path)?;
            f(&conn)
        })
        .await
        .map_err(ApiError::internal)?
    }
}

/// Whether a session of `study_id` by the participant of `platform` and normalized `key`
/// ([`participant_key`]) has completed.
pub fn has_completed(
    conn: &Connection,
    study_id: &str,
    platform: &str,
    key: &str,
) -> rusqlite::Result<bool> {
    conn.query_row(
        "SELECT EXISTS (SELECT 1 FROM sessions WHERE study_id = ?1 AND platform = ?2
                        AND participant_key = ?3 AND completed_ms IS NOT NULL)",
        params![study_id, platform, key],
        |r| r.get(0),
    )
}

/// Zero-width spaces and joiners, soft hyphens, bidi marks, BOMs, variation selectors, tags.
fn invisible(c: char) -> bool {
    matches!(c,
        '\u{00AD}' | '\u{034F}' | '\u{061C}' | '\u{115F}' | '\u{1160}' | '\u{17B4}'
        | '\u{17B5}' | '\u{180B}'..='\u{180F}' | '\u{200B}'..='\u{200F}'
        | '\u{202A}'..='\u{202E}' | '\u{2060}'..='\u{206F}' | '\u{3164}'
        | '\u{FE00}'..='\u{FE0F}' | '\u{FEFF}' | '\u{FFA0}' | '\u{1D173}'..='\u{1D17A}'
        | '\u{E0000}'..='\u{E0FFF}')
}

/// The fullwidth forms of ASCII (`Ｐ`, `１`, the ideographic space) as ASCII, the rest as it is:
/// what an IME or a copy from a CJK page makes of an id typed in ASCII.
fn narrow(c: char) -> char {
    match c {
        '\u{FF01}'..='\u{FF5E}' => char::from_u32(c as u32 - 0xFEE0).unwrap_or(c),
        '\u{3000}' => ' ',
        _ => c,
    }
}

/// The platform name the collector keeps and compares (`sessions.platform`): without invisible
/// characters, fullwidth forms narrowed, trimmed, lower-cased. `Prolific`, `PROLIFIC` and
/// `ｐｒｏｌｉｆｉｃ` are one platform, so the repeat check cannot be dodged by the name's spelling.
pub fn platform_name(platform: &str) -> String {
    let kept: String = platform
        .chars()
        .filter(|&c| !invisible(c))
        .map(narrow)
        .collect();
    kept.trim().to_lowercase()
}

/// The participant id the repeat check compares: trimmed, without invisible characters
/// (zero-width spaces and joiners, soft hyphens, bidi marks, BOMs, variation selectors, tags),
/// fullwidth forms of ASCII narrowed (`５Ｆ８` is `5F8`), and for platforms whose ids are
/// case-insensitive (`prolific`, `mturk`, `sona`, named in any case or width: hex,
/// alphanumeric or numeric ids) without any whitespace and lower-cased. The id as sent is kept
/// beside it (`participant_id`).
pub fn participant_key(platform: &str, id: &str) -> String {
    let folded = matches!(
        platform_name(platform).as_str(),
        "prolific" | "mturk" | "sona"
    );
    let kept: String = id
        .chars()
        .filter(|&c| !invisible(c))
        .map(narrow)
        .filter(|&c| !(folded && c.is_whitespace()))
        .collect();
    let kept = kept.trim();
    if folded {
        kept.to_lowercase()
    } else {
        kept.to_string()
    }
}

/// A validated session creation request.
pub struct NewSession {
    pub study_id: String,
    pub platform: String,
    /// As sent.
    pub participant_id: String,
    /// [`participant_key`] of it: what the repeat check compares.
    pub participant_key: String,
    pub participant_json: String,
    pub config_hash: Option<String>,
    pub client_json: Option<String>,
    pub allow_repeats: bool,
    /// A simulated participant: never the live code, never counted for the balance.
    pub pilot: bool,
    /// The session id and token this browser kept, if any: resumes that session.
    pub resume: Option<(String, String)>,
    /// The seeds drawn for a new session's three missions (the study's own where its page
    /// config fixes them); `None` for a study whose missions the collector does not know.
    pub mission_seeds: Option<[u64; 3]>,
}

/// What `POST /sessions` answers for a session to write to.
#[derive(Serialize, Debug)]
pub struct SessionAssigned {
    pub session_id: String,
    /// The secret every write to the session needs; only in the answer that made it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub session_token: Option<String>,
    /// 0, or how many earlier attempts (sessions) of this participant there are.
    pub attempt: i64,
    pub condition_order: Vec<&'static str>,
    pub order_row: usize,
    pub resumed: bool,
    pub completed: bool,
    pub pilot: bool,
    pub acked_through: i64,
    /// The highest stored seq + 1 (0 when none): where a resuming client continues numbering.
    pub next_seq: i64,
    /// The seeds of the session's missions 0-2, which the page must play (absent for a study
    /// whose missions the collector does not know, or a session made before it drew them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mission_seeds: Option<[u64; 3]>,
}

/// A session's stored seeds (`mission_seeds`, JSON), `None` when absent or unreadable.
pub fn parse_seeds(text: Option<&str>) -> Option<[u64; 3]> {
    serde_json::from_str(text?).ok()
}

/// The outcome of `POST /sessions`.
#[derive(Debug)]
pub enum Opened {
    /// A session to write to: new, a new attempt, or resumed with its token.
    Session(SessionAssigned),
    /// The participant has completed the study (and repeats are off): nothing to write.
    Completed,
}

pub fn condition_order(row: usize) -> Vec<&'static str> {
    LATIN_SQUARE[row % 3].iter().map(|s| s.name()).collect()
}

/// Resumes the session whose token the browser kept; else, for a participant who already has
/// sessions (and no repeats), says they completed or opens a new attempt in the same Latin
/// square row; else assigns the least-used row. Only participations that count take part in
/// the balance: never a pilot one, a completed one only when the completion rule was met, an
/// unfinished one while it is active (seen within `abandon_after_ms`); a participant's
/// attempts count once.
pub fn create_session(
    conn: &mut Connection,
    req: NewSession,
    id: String,
    token: String,
    now_ms: i64,
    abandon_after_ms: i64,
) -> Result<Opened, ApiError> {
    let tx = conn.transaction()?;
    type Row = (
        String,
        i64,
        bool,
        i64,
        Option<String>,
        i64,
        bool,
        Option<String>,
    );
    let read = |r: &rusqlite::Row<'_>| -> rusqlite::Result<Row> {
        Ok((
            r.get(0)?,
            r.get(1)?,
            r.get(2)?,
            r.get(3)?,
            r.get(4)?,
            r.get(5)?,
            r.get(6)?,
            r.get(7)?,
        ))
    };
    const COLUMNS: &str = "id, order_row, completed_ms IS NOT NULL, acked_through, token, \
                           attempt, pilot, mission_seeds";
    if let Some((rid, rtoken)) = &req.resume {
        let found: Option<Row> = tx
            .query_row(
                &format!(
                    "SELECT {COLUMNS} FROM sessions WHERE id = ?1 AND study_id = ?2
                     AND platform = ?3 AND participant_key = ?4"
                ),
                params![rid, req.study_id, req.platform, req.participant_key],
                read,
            )
            .optional()?;
        if let Some((sid, row, completed, acked, Some(stored), attempt, pilot, seeds)) = found
            && super::api::same_secret(&token_digest(rtoken), &stored)
        {
            if completed {
                return Ok(Opened::Completed);
            }
            tx.execute(
                "UPDATE sessions SET last_seen_ms = ?2 WHERE id = ?1",
                params![sid, now_ms],
            )?;
            let next_seq: i64 = tx.query_row(
                "SELECT COALESCE(MAX(seq) + 1, 0) FROM records WHERE session_id = ?1",
                params![sid],
                |r| r.get(0),
            )?;
            tx.commit()?;
            let row = row as usize;
            return Ok(Opened::Session(SessionAssigned {
                session_id: sid,
                session_token: None,
                attempt,
                condition_order: condition_order(row),
                order_row: row,
                resumed: true,
                completed: false,
                pilot,
                acked_through: acked,
                next_seq,
                mission_seeds: parse_seeds(seeds.as_deref()),
            }));
        }
    }
    let mut attempt = 0i64;
    let mut attempt_of: Option<String> = None;
    let mut row: Option<usize> = None;
    if !req.allow_repeats {
        if has_completed(&tx, &req.study_id, &req.platform, &req.participant_key)? {
            return Ok(Opened::Completed);
        }
        // Without the token, a participant who has sessions gets a new attempt: a session of
        // its own, which cannot alter what the earlier ones stored.
        let first: Option<(String, i64, i64)> = tx
            .query_row(
                "SELECT COALESCE(attempt_of, id), order_row,
                        (SELECT MAX(attempt) FROM sessions WHERE study_id = ?1 AND platform = ?2
                         AND participant_key = ?3)
                 FROM sessions WHERE study_id = ?1 AND platform = ?2 AND participant_key = ?3
                 ORDER BY attempt LIMIT 1",
                params![req.study_id, req.platform, req.participant_key],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
            )
            .optional()?;
        if let Some((first, first_row, max_attempt)) = first {
            attempt = max_attempt + 1;
            attempt_of = Some(first);
            row = Some(first_row as usize);
        }
    }
    let row = match row {
        Some(r) => r,
        None => {
            let held = row_holders(&tx, &req.study_id, now_ms - abandon_after_ms)?;
            crate::study::least_used_row(held.map(|h| h.participants))
        }
    };
    tx.execute(
        "INSERT INTO sessions (id, study_id, platform, participant_id, participant, config_hash,
                               client, order_row, created_ms, last_seen_ms, participant_key,
                               token, attempt, attempt_of, pilot, mission_seeds)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?9, ?10, ?11, ?12, ?13, ?14, ?15)",
        params![
            id,
            req.study_id,
            req.platform,
            req.participant_id,
            req.participant_json,
            req.config_hash,
            req.client_json,
            row as i64,
            now_ms,
            req.participant_key,
            token_digest(&token),
            attempt,
            attempt_of,
            req.pilot,
            req.mission_seeds
                .map(|s| serde_json::to_string(&s).expect("three integers")),
        ],
    )?;
    tx.commit()?;
    Ok(Opened::Session(SessionAssigned {
        session_id: id,
        session_token: Some(token),
        attempt,
        condition_order: condition_order(row),
        order_row: row,
        resumed: false,
        completed: false,
        pilot: req.pilot,
        acked_through: -1,
        next_seq: 0,
        mission_seeds: req.mission_seeds,
    }))
}

/// Who holds one Latin-square row of a study.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RowHolders {
    /// Participants (a participant's attempts once) that hold the row: what assignment counts.
    pub participants: i64,
    /// Of the sessions holding it, those completed with the completion rule met.
    pub completed: i64,
    /// Of the sessions holding it, those unfinished and active.
    pub active: i64,
}

/// Per Latin-square row, who holds it: the one home of the balance rule. A session holds its
/// row unless it is a pilot (simulated) one or excluded by the researcher, and only while it
/// is active (seen at or after `active_since_ms`) or completed with the completion rule met.
pub fn row_holders(
    conn: &Connection,
    study_id: &str,
    active_since_ms: i64,
) -> rusqlite::Result<[RowHolders; 3]> {
    let mut held = [RowHolders::default(); 3];
    let mut stmt = conn.prepare_cached(
        "SELECT order_row, COUNT(DISTINCT COALESCE(attempt_of, id)),
                COALESCE(SUM(rule_met = 1), 0), COALESCE(SUM(completed_ms IS NULL), 0)
         FROM sessions
         WHERE study_id = ?1 AND pilot = 0 AND excluded_reason IS NULL
           AND rejected_reason IS NULL
           AND (rule_met = 1 OR (completed_ms IS NULL AND last_seen_ms >= ?2))
         GROUP BY order_row",
    )?;
    let rows = stmt.query_map(params![study_id, active_since_ms], |r| {
        Ok((r.get::<_, i64>(0)?, r.get(1)?, r.get(2)?, r.get(3)?))
    })?;
    for r in rows {
        let (row, participants, completed, active) = r?;
        if let Some(h) = held.get_mut(row as usize) {
            *h = RowHolders {
                participants,
                completed,
                active,
            };
        }
    }
    Ok(held)
}

/// Marks a session excluded with `reason` (`Some`), or lifts its exclusion (`None`); 404 for
/// an unknown session. Nothing of its data changes.
pub fn set_exclusion(
    conn: &mut Connection,
    session_id: &str,
    reason: Option<&str>,
    now_ms: i64,
) -> Result<(), ApiError> {
    let changed = conn.execute(
        "UPDATE sessions SET excluded_reason = ?2, excluded_ms = CASE WHEN ?2 IS NULL
                                                   THEN NULL ELSE ?3 END WHERE id = ?1",
        params![session_id, reason, now_ms],
    )?;
    if changed == 0 {
        return Err(ApiError::not_found("session"));
    }
    Ok(())
}

/// What a withdrawal deleted.
#[derive(Debug, PartialEq, Eq, Serialize)]
pub struct Deleted {
    pub study_id: String,
    pub sessions: i64,
    pub records: i64,
}

/// Whose data a withdrawal deletes: the participant of a session, or a participant by id.
pub enum Withdrawing<'a> {
    /// The participant who holds this session.
    Session(&'a str),
    /// `(study_id, platform, participant_key)`.
    Participant(&'a str, &'a str, &'a str),
}

/// Deletes every session (all attempts) and record of one participant in one study, in one
/// transaction, and writes an audit entry with the counts only; 404 when there is nothing.
pub fn withdraw(
    conn: &mut Connection,
    who: Withdrawing<'_>,
    now_ms: i64,
) -> Result<Deleted, ApiError> {
    let tx = conn.transaction()?;
    let found: Option<(String, String, String)> = match who {
        Withdrawing::Session(id) => tx
            .query_row(
                "SELECT study_id, platform, COALESCE(participant_key, participant_id)
                 FROM sessions WHERE id = ?1",
                params![id],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
            )
            .optional()?,
        Withdrawing::Participant(study, platform, key) => {
            Some((study.to_string(), platform.to_string(), key.to_string()))
        }
    };
    let Some((study_id, platform, key)) = found else {
        return Err(ApiError::not_found("session"));
    };
    const THEIRS: &str = "SELECT id FROM sessions WHERE study_id = ?1 AND platform = ?2
                          AND COALESCE(participant_key, participant_id) = ?3";
    let records = tx.execute(
        &format!("DELETE FROM records WHERE session_id IN ({THEIRS})"),
        params![study_id, platform, key],
    )? as i64;
    let sessions = tx.execute(
        &format!("DELETE FROM sessions WHERE id IN ({THEIRS})"),
        params![study_id, platform, key],
    )? as i64;
    if sessions == 0 {
        return Err(ApiError::not_found("participant"));
    }
    tx.execute(
        "INSERT INTO audit (at_ms, action, study_id, sessions, records)
         VALUES (?1, 'withdrawal', ?2, ?3, ?4)",
        params![now_ms, study_id, sessions, records],
    )?;
    tx.commit()?;
    Ok(Deleted {
        study_id,
        sessions,
        records,
    })
}

/// 404 for an unknown session, 403 unless `token` is the session's; its `acked_through`.
fn authorize(
    tx: &rusqlite::Transaction<'_>,
    session_id: &str,
    token: &str,
) -> Result<i64, ApiError> {
    let (acked, stored): (i64, Option<String>) = tx
        .query_row(
            "SELECT acked_through, token FROM sessions WHERE id = ?1",
            params![session_id],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .optional()?
        .ok_or_else(|| ApiError::not_found("session"))?;
    match stored {
        Some(stored) if super::api::same_secret(&token_digest(token), &stored) => Ok(acked),
        _ => Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "wrong session token: only the browser that opened this session may write to it",
        )),
    }
}

/// One validated record ready to store.
#[derive(Debug)]
pub struct NewRecord {
    pub seq: i64,
    pub kind: &'static str,
    pub data: String,
    pub extra: Option<String>,
    /// A `session_meta` that says `simulated: true`, or a `speed` above 1: the session becomes a
    /// pilot one.
    pub simulated: bool,
}

/// Stores a batch in one transaction: all or nothing, only with the session's `token`. A
/// repeat of a stored `(session, seq)` with the same kind and data is acknowledged again; with
/// different content the batch is refused (409). Returns `acked_through`: the highest `n` with
/// every seq `0..=n` stored, -1 if seq 0 is not.
pub fn add_records(
    conn: &mut Connection,
    session_id: &str,
    token: &str,
    records: &[NewRecord],
    now_ms: i64,
) -> Result<i64, ApiError> {
    let tx = conn.transaction()?;
    let acked = authorize(&tx, session_id, token)?;
    {
        let mut find =
            tx.prepare_cached("SELECT kind, data FROM records WHERE session_id = ?1 AND seq = ?2")?;
        let mut insert = tx.prepare_cached(
            "INSERT INTO records (session_id, seq, kind, data, extra, received_ms)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
        )?;
        for (i, r) in records.iter().enumerate() {
            let stored = find
                .query_row(params![session_id, r.seq], |row| {
                    Ok((row.get::<_, String>(0)?, row.get::<_, String>(1)?))
                })
                .optional()?;
            match stored {
                Some((kind, data)) if kind == r.kind && data == r.data => {}
                Some(_) => {
                    return Err(ApiError::field(
                        StatusCode::CONFLICT,
                        format!("records[{i}].seq"),
                        format!("seq {} is already stored with different content", r.seq),
                    ));
                }
                None => {
                    insert.execute(params![session_id, r.seq, r.kind, r.data, r.extra, now_ms])?;
                }
            }
        }
    }
    let mut acked = acked;
    {
        let mut exists =
            tx.prepare_cached("SELECT 1 FROM records WHERE session_id = ?1 AND seq = ?2")?;
        while exists.exists(params![session_id, acked + 1])? {
            acked += 1;
        }
    }
    tx.execute(
        "UPDATE sessions SET acked_through = ?2, last_seen_ms = ?3,
                             pilot = pilot OR ?4 WHERE id = ?1",
        params![
            session_id,
            acked,
            now_ms,
            records.iter().any(|r| r.simulated)
        ],
    )?;
    tx.commit()?;
    Ok(acked)
}

/// What the completion rule's check reads: the session's summaries and questionnaires.
pub fn missing(
    conn: &Connection,
    session_id: &str,
    rule: &CompletionRule,
) -> Result<Vec<String>, ApiError> {
    let mut stmt = conn.prepare_cached(
        "SELECT kind, data FROM records WHERE session_id = ?1
         AND kind IN ('mission_summary', 'questionnaire')",
    )?;
    let rows = stmt
        .query_map(params![session_id], |r| {
            Ok((r.get::<_, String>(0)?, r.get::<_, String>(1)?))
        })?
        .collect::<rusqlite::Result<Vec<_>>>()?;
    Ok(rule.missing(rows.iter().map(|(k, d)| (k.as_str(), d.as_str()))))
}

/// A completed session, as `/complete` reports it.
#[derive(Debug, PartialEq, Eq)]
pub struct Completed {
    pub study_id: String,
    pub acked_through: i64,
    /// A simulated session: it gets no live code.
    pub pilot: bool,
}

/// A session as `/complete`'s replay reads it ([`read_for_replay`]).
pub struct ToReplay {
    /// Already completed: nothing to replay.
    pub done: bool,
    /// Already rejected: nothing to replay.
    pub rejected: bool,
    /// The seeds, order, pilot flag and opening time.
    pub facts: SessionFacts,
    /// Its records in seq order, with their receive times.
    pub records: Vec<StoredRecord>,
}

/// Reads what the replay of session `session_id` needs (on a reader, so the replay's CPU
/// never holds the writer): 404 for an unknown session, 403 without its `token`, so nobody
/// makes the collector replay a session that is not theirs. `fixed_order` is the page
/// config's when it fixes the strategies' order.
pub fn read_for_replay(
    conn: &Connection,
    session_id: &str,
    token: &str,
    fixed_order: Option<[Strategy; 3]>,
) -> Result<ToReplay, ApiError> {
    let tx = conn.unchecked_transaction()?; // one snapshot
    type Row = (Option<String>, bool, bool, bool, i64, i64, Option<String>);
    let (stored, done, rejected, pilot, row, created_ms, seeds): Row = tx
        .query_row(
            "SELECT token, completed_ms IS NOT NULL, rejected_reason IS NOT NULL, pilot,
                    order_row, created_ms, mission_seeds
             FROM sessions WHERE id = ?1",
            params![session_id],
            |r| {
                Ok((
                    r.get(0)?,
                    r.get(1)?,
                    r.get(2)?,
                    r.get(3)?,
                    r.get(4)?,
                    r.get(5)?,
                    r.get(6)?,
                ))
            },
        )
        .optional()?
        .ok_or_else(|| ApiError::not_found("session"))?;
    if !stored.is_some_and(|s| super::api::same_secret(&token_digest(token), &s)) {
        return Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "wrong session token: only the browser that opened this session may write to it",
        ));
    }
    let mut records = Vec::new();
    if !done && !rejected {
        let mut stmt = tx.prepare_cached(
            "SELECT seq, kind, data, received_ms FROM records WHERE session_id = ?1 ORDER BY seq",
        )?;
        let rows = stmt.query_map(params![session_id], |r| {
            Ok(StoredRecord {
                seq: r.get(0)?,
                kind: r.get(1)?,
                data: r.get(2)?,
                received_ms: r.get(3)?,
            })
        })?;
        for r in rows {
            records.push(r?);
        }
    }
    Ok(ToReplay {
        done,
        rejected,
        facts: SessionFacts {
            seeds: parse_seeds(seeds.as_deref()),
            order: fixed_order.unwrap_or(crate::study::LATIN_SQUARE[(row as usize) % 3]),
            pilot,
            created_ms,
        },
        records,
    })
}

/// The replay's verdict on a session, for [`complete`]: the number of records it read and its
/// rejection, if any.
pub struct Verdict {
    /// Records replayed: `/complete` refuses (409, ask again) if more arrived since.
    pub records: usize,
    /// `Err(reason)`: the session is rejected.
    pub outcome: Result<(), String>,
}

/// Marks a session complete (once; later calls keep the first time), only with its `token` and
/// only when its stored records meet `rule` (else 409 listing what is missing); and, unless
/// repeats are allowed, not when another attempt of the participant already completed (409).
/// With a `verdict` (a study whose missions the collector knows) the replay must have passed:
/// a failed one is recorded (`rejected_reason`, `reject: ...`) and answered 409 with the
/// reason, now and at every later call; the session never completes.
pub fn complete(
    conn: &mut Connection,
    session_id: &str,
    token: &str,
    rule: &CompletionRule,
    allow_repeats: bool,
    now_ms: i64,
    verdict: Option<Verdict>,
) -> Result<Completed, ApiError> {
    let tx = conn.transaction()?;
    let acked_through = authorize(&tx, session_id, token)?;
    type Row = (String, bool, bool, String, String, Option<String>, i64);
    let (study_id, done, pilot, platform, key, rejected, count): Row = tx.query_row(
        "SELECT study_id, completed_ms IS NOT NULL, pilot, platform, participant_key,
                rejected_reason, record_count
         FROM sessions WHERE id = ?1",
        params![session_id],
        |r| {
            Ok((
                r.get(0)?,
                r.get(1)?,
                r.get(2)?,
                r.get(3)?,
                r.get(4)?,
                r.get(5)?,
                r.get(6)?,
            ))
        },
    )?;
    let refused = |reason: String| ApiError::field(StatusCode::CONFLICT, "records", reason);
    if let Some(reason) = rejected {
        return Err(refused(reason));
    }
    if !done {
        let lacking = missing(&tx, session_id, rule)?;
        if !lacking.is_empty() {
            return Err(ApiError::field(
                StatusCode::CONFLICT,
                "records",
                format!(
                    "the session is not complete: its stored records lack {}",
                    lacking.join(", ")
                ),
            ));
        }
        if let Some(v) = verdict {
            if v.records as i64 != count {
                return Err(refused(
                    "records arrived while the session was being checked: ask again".into(),
                ));
            }
            if let Err(reason) = v.outcome {
                let reason = format!("reject: {reason}");
                tx.execute(
                    "UPDATE sessions SET rejected_reason = ?2, rejected_ms = ?3,
                                         last_seen_ms = ?3 WHERE id = ?1",
                    params![session_id, reason, now_ms],
                )?;
                tx.commit()?;
                return Err(refused(reason));
            }
        }
        let other: bool = tx.query_row(
            "SELECT EXISTS (SELECT 1 FROM sessions WHERE study_id = ?1 AND platform = ?2
                            AND participant_key = ?3 AND id <> ?4 AND completed_ms IS NOT NULL)",
            params![study_id, platform, key, session_id],
            |r| r.get(0),
        )?;
        if other && !allow_repeats {
            return Err(ApiError::field(
                StatusCode::CONFLICT,
                "participant",
                "this participant already completed the study in another session",
            ));
        }
    }
    tx.execute(
        "UPDATE sessions SET completed_ms = COALESCE(completed_ms, ?2), rule_met = 1,
                             last_seen_ms = ?2 WHERE id = ?1",
        params![session_id, now_ms],
    )?;
    tx.commit()?;
    Ok(Completed {
        study_id,
        acked_through,
        pilot,
    })
}

/// Sessions marked complete before the completion rule existed (`rule_met` NULL) are checked
/// against their study's rule once, so only those whose data meet it keep counting for the
/// balance. Returns how many were checked.
pub fn check_old_completions(
    conn: &mut Connection,
    rule_of: impl Fn(&str) -> CompletionRule,
) -> Result<usize, ApiError> {
    let tx = conn.transaction()?;
    let old: Vec<(String, String)> = tx
        .prepare(
            "SELECT id, study_id FROM sessions WHERE completed_ms IS NOT NULL AND rule_met IS NULL",
        )?
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?
        .collect::<rusqlite::Result<_>>()?;
    for (id, study) in &old {
        let met = missing(&tx, id, &rule_of(study))?.is_empty();
        tx.execute(
            "UPDATE sessions SET rule_met = ?2 WHERE id = ?1",
            params![id, met],
        )?;
    }
    tx.commit()?;
    Ok(old.len())
}

/// A session as the export reads it.
pub struct SessionRow {
    /// The session id.
    pub id: String,
    /// The study it belongs to.
    pub study_id: String,
    /// The participant's platform (`prolific`, ...).
    pub platform: String,
    /// The participant's id on the platform.
    pub participant_id: String,
    /// The participant object the page sent, as JSON text.
    pub participant: String,
    /// The page config's hash, if sent.
    pub config_hash: Option<String>,
    /// The client object the page sent, as JSON text.
    pub client: Option<String>,
    /// The Latin-square row assigned.
    pub order_row: usize,
    /// When it was opened (ms since the epoch).
    pub created_ms: i64,
    /// When it was last written to.
    pub last_seen_ms: i64,
    /// When it was completed, if it was.
    pub completed_ms: Option<i64>,
    /// The highest acknowledged record seq (-1: none).
    pub acked_through: i64,
    /// `participant_key(platform, participant_id)`: the id normalized for comparison.
    pub participant_key: String,
    /// 0, or the participant's attempt number (a new session opened without the token).
    pub attempt: i64,
    /// The participant's attempt 0, for a later attempt.
    pub attempt_of: Option<String>,
    /// Simulated: no live code, not counted for the balance.
    pub pilot: bool,
    /// Its records, in seq order.
    pub records: Vec<RecordRow>,
}

/// A stored record.
pub struct RecordRow {
    /// Its number in the session.
    pub seq: i64,
    /// Its kind (`trial`, `event`, ...).
    pub kind: String,
    /// Its data, as JSON text.
    pub data: String,
    /// Fields the collector keeps beside the data, as JSON text.
    pub extra: Option<String>,
    /// When it was received (ms since the epoch).
    pub received_ms: i64,
}

/// Every session with its records, in creation order and seq order (the tests' view).
#[cfg(test)]
pub fn load_all(conn: &Connection) -> Result<Vec<SessionRow>, ApiError> {
    let mut sessions = Vec::new();
    for_each_session(conn, None, |s, _| {
        sessions.push(s);
        Ok(())
    })?;
    Ok(sessions)
}

/// The columns [`session_row`] reads, in its order.
const SESSION_COLUMNS: &str =
    "id, study_id, platform, participant_id, participant, config_hash, client, order_row,
     created_ms, last_seen_ms, completed_ms, acked_through,
     COALESCE(participant_key, participant_id), attempt, attempt_of, pilot,
     COALESCE(rejected_reason, excluded_reason)";

/// A session as [`SESSION_COLUMNS`] read it, without its records, and its exclusion reason.
fn session_row(r: &rusqlite::Row<'_>) -> rusqlite::Result<(SessionRow, Option<String>)> {
    let s = SessionRow {
        id: r.get(0)?,
        study_id: r.get(1)?,
        platform: r.get(2)?,
        participant_id: r.get(3)?,
        participant: r.get(4)?,
        config_hash: r.get(5)?,
        client: r.get(6)?,
        order_row: r.get::<_, i64>(7)? as usize,
        created_ms: r.get(8)?,
        last_seen_ms: r.get(9)?,
        completed_ms: r.get(10)?,
        acked_through: r.get(11)?,
        participant_key: r.get(12)?,
        attempt: r.get(13)?,
        attempt_of: r.get(14)?,
        pilot: r.get(15)?,
        records: Vec::new(),
    };
    Ok((s, r.get(16)?))
}

/// Reads the records of `s` (in seq order) with `records`, the prepared [`RECORDS`] query.
fn load_records(records: &mut rusqlite::Statement<'_>, s: &mut SessionRow) -> rusqlite::Result<()> {
    let mut recs = records.query(params![s.id])?;
    while let Some(r) = recs.next()? {
        s.records.push(RecordRow {
            seq: r.get(0)?,
            kind: r.get(1)?,
            data: r.get(2)?,
            extra: r.get(3)?,
            received_ms: r.get(4)?,
        });
    }
    Ok(())
}

/// One session's records, in seq order.
const RECORDS: &str = "SELECT seq, kind, data, extra, received_ms FROM records
                       WHERE session_id = ?1 ORDER BY seq";

/// Hands `f` every session with its records and its exclusion reason, one at a time, in
/// creation order and seq order, all from one snapshot: memory holds one session, whatever the
/// database's size (the streamed export). With `study`, only that study's sessions.
pub fn for_each_session(
    conn: &Connection,
    study: Option<&str>,
    mut f: impl FnMut(SessionRow, Option<String>) -> Result<(), ApiError>,
) -> Result<(), ApiError> {
    let tx = conn.unchecked_transaction()?; // one snapshot for every query
    let mut stmt = tx.prepare(&format!(
        "SELECT {SESSION_COLUMNS} FROM sessions WHERE ?1 IS NULL OR study_id = ?1
         ORDER BY created_ms, id"
    ))?;
    let mut records = tx.prepare(RECORDS)?;
    let mut rows = stmt.query(params![study])?;
    while let Some(r) = rows.next()? {
        let (mut s, excluded) = session_row(r)?;
        load_records(&mut records, &mut s)?;
        f(s, excluded)?;
    }
    Ok(())
}

/// One session with its records and its exclusion reason; `None` if there is no such session.
pub fn load_session(
    conn: &Connection,
    id: &str,
) -> Result<Option<(SessionRow, Option<String>)>, ApiError> {
    let tx = conn.unchecked_transaction()?;
    let found = tx
        .query_row(
            &format!("SELECT {SESSION_COLUMNS} FROM sessions WHERE id = ?1"),
            params![id],
            session_row,
        )
        .optional()?;
    let Some((mut s, excluded)) = found else {
        return Ok(None);
    };
    load_records(&mut tx.prepare(RECORDS)?, &mut s)?;
    Ok(Some((s, excluded)))
}

/// Counts of one Latin square row in one study.
#[derive(Serialize, Default, Clone)]
pub struct RowCounts {
    pub order_row: usize,
    pub condition_order: Vec<&'static str>,
    pub completed: i64,
    pub active: i64,
    pub abandoned: i64,
    /// Simulated sessions, counted apart (never for the balance).
    pub pilot: i64,
}

/// Per study, per row: completed, active (seen within `abandon_after_ms`), abandoned, and
/// apart from those three the pilot (simulated) sessions.
pub fn status(
    conn: &Connection,
    now_ms: i64,
    abandon_after_ms: i64,
) -> Result<Vec<(String, Vec<RowCounts>)>, ApiError> {
    let mut stmt = conn.prepare(
        "SELECT study_id, order_row,
                SUM(pilot = 0 AND completed_ms IS NOT NULL),
                SUM(pilot = 0 AND completed_ms IS NULL AND last_seen_ms >= ?1),
                SUM(pilot = 0 AND completed_ms IS NULL AND last_seen_ms < ?1),
                SUM(pilot)
         FROM sessions GROUP BY study_id, order_row ORDER BY study_id, order_row",
    )?;
    let rows = stmt.query_map(params![now_ms - abandon_after_ms], |r| {
        Ok((
            r.get::<_, String>(0)?,
            r.get::<_, i64>(1)? as usize,
            r.get::<_, i64>(2)?,
            r.get::<_, i64>(3)?,
            r.get::<_, i64>(4)?,
            r.get::<_, i64>(5)?,
        ))
    })?;
    let mut out: Vec<(String, Vec<RowCounts>)> = Vec::new();
    for row in rows {
        let (study, order_row, completed, active, abandoned, pilot) = row?;
        if out.last().map(|(s, _)| s != &study).unwrap_or(true) {
            let empty = (0..3)
                .map(|r| RowCounts {
                    order_row: r,
                    condition_order: condition_order(r),
                    ..Default::default()
                })
                .collect();
            out.push((study.clone(), empty));
        }
        if let Some(c) = out.last_mut().and_then(|(_, rows)| rows.get_mut(order_row)) {
            c.completed = completed;
            c.active = active;
            c.abandoned = abandoned;
            c.pilot = pilot;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::Instrument;

    /// A migrated in-memory database (WAL needs a file; these tests need only the schema).
    fn conn() -> Connection {
        let mut conn = Connection::open_in_memory().unwrap();
        conn.execute_batch("PRAGMA foreign_keys = ON;").unwrap();
        migrate(&mut conn).unwrap();
        conn
    }

    fn new_session(study: &str, participant: &str, allow_repeats: bool) -> NewSession {
        NewSession {
            study_id: study.into(),
            platform: "prolific".into(),
            participant_id: participant.into(),
            participant_key: participant_key("prolific", participant),
            participant_json: format!(r#"{{"id":"{participant}","platform":"prolific"}}"#),
            config_hash: None,
            client_json: None,
            allow_repeats,
            pilot: false,
            resume: None,
            mission_seeds: None,
        }
    }

    /// Opens a session with id `id` and token `tok-<id>`; panics unless there is one to write.
    fn open(conn: &mut Connection, req: NewSession, id: &str, now: i64) -> SessionAssigned {
        match create_session(conn, req, id.into(), format!("tok-{id}"), now, HOUR).unwrap() {
            Opened::Session(s) => s,
            Opened::Completed => panic!("{id}: the participant completed"),
        }
    }

    fn tok(id: &str) -> String {
        format!("tok-{id}")
    }

    /// A rule every session meets: for the tests that are about something else.
    fn no_rule() -> CompletionRule {
        CompletionRule {
            mission_summaries: 0,
            ..CompletionRule::default()
        }
    }

    fn rec(seq: i64, data: &str) -> NewRecord {
        NewRecord {
            seq,
            kind: "event",
            data: format!(r#"{{"name":"{data}"}}"#),
            extra: None,
            simulated: false,
        }
    }

    fn summary(seq: i64, mission: u32) -> NewRecord {
        NewRecord {
            seq,
            kind: "mission_summary",
            data: format!(r#"{{"mission":{mission}}}"#),
            extra: None,
            simulated: false,
        }
    }

    fn stored(conn: &Connection, session: &str) -> Vec<(i64, String, i64)> {
        load_all(conn)
            .unwrap()
            .into_iter()
            .find(|s| s.id == session)
            .unwrap()
            .records
            .into_iter()
            .map(|r| (r.seq, r.data, r.received_ms))
            .collect()
    }

    const HOUR: i64 = 3_600_000;

    #[test]
    fn migrations_run_once() {
        let mut conn = conn();
        migrate(&mut conn).unwrap(); // a restart: nothing left to run, nothing fails
        let version: usize = conn
            .query_row("PRAGMA user_version", [], |r| r.get(0))
            .unwrap();
        assert_eq!(version, MIGRATIONS.len());
    }

    #[test]
    fn migration_2_keys_the_sessions_stored_before_it() {
        let mut conn = Connection::open_in_memory().unwrap();
        conn.execute_batch(MIGRATIONS[0]).unwrap();
        conn.execute_batch("PRAGMA user_version = 1").unwrap();
        conn.execute(
            "INSERT INTO sessions (id, study_id, platform, participant_id, participant,
                                   order_row, created_ms, last_seen_ms, completed_ms)
             VALUES ('old', 's', 'prolific', ' 5F8E1', '{}', 0, 0, 0, 5)",
            [],
        )
        .unwrap();
        migrate(&mut conn).unwrap();
        let s = load_all(&conn).unwrap().remove(0);
        assert_eq!(
            (s.participant_id.as_str(), s.participant_key.as_str()),
            (" 5F8E1", "5f8e1")
        );
        // It was completed before the rule existed: checked once, it lacks its summaries.
        assert_eq!(
            check_old_completions(&mut conn, |_| CompletionRule::default()).unwrap(),
            1
        );
        let met: Option<bool> = conn
            .query_row("SELECT rule_met FROM sessions", [], |r| r.get(0))
            .unwrap();
        assert_eq!(met, Some(false));
        assert_eq!(
            check_old_completions(&mut conn, |_| no_rule()).unwrap(),
            0,
            "once"
        );
        // Made before tokens: nobody can write to it.
        let e = add_records(&mut conn, "old", "", &[rec(0, "x")], 1).unwrap_err();
        assert_eq!(e.status, StatusCode::FORBIDDEN);
    }

    fn trial(seq: i64, mission: u32, site: u32) -> NewRecord {
        NewRecord {
            seq,
            kind: "trial",
            data: format!(r#"{{"mission":{mission},"site":{site}}}"#),
            extra: None,
            simulated: false,
        }
    }

    /// A session's record count and last trial's mission and site.
    type Kept = (i64, Option<i64>, Option<i64>);

    /// What migration 5 keeps in `sessions`, and the same read from the records themselves
    /// (the queries the console ran at every request before).
    fn kept_and_recounted(conn: &Connection) -> Vec<[Kept; 2]> {
        let mut stmt = conn
            .prepare(
                "SELECT record_count, last_mission, last_site,
                    (SELECT COUNT(*) FROM records r WHERE r.session_id = s.id),
                    (SELECT json_extract(r.data, '$.mission') FROM records r
                     WHERE r.session_id = s.id AND r.kind = 'trial' ORDER BY r.seq DESC LIMIT 1),
                    (SELECT json_extract(r.data, '$.site') FROM records r
                     WHERE r.session_id = s.id AND r.kind = 'trial' ORDER BY r.seq DESC LIMIT 1)
                 FROM sessions s ORDER BY s.id",
            )
            .unwrap();
        stmt.query_map([], |r| {
            Ok([
                (r.get(0)?, r.get(1)?, r.get(2)?),
                (r.get(3)?, r.get(4)?, r.get(5)?),
            ])
        })
        .unwrap()
        .collect::<rusqlite::Result<_>>()
        .unwrap()
    }

    #[test]
    fn each_sessions_count_and_last_trial_follow_its_records() {
        let mut conn = conn();
        open(&mut conn, new_session("s", "p", false), "S", 0);
        open(&mut conn, new_session("s", "q", false), "T", 0);
        let before = kept_and_recounted(&conn);
        assert_eq!(before[0][0], (0, None, None), "nothing stored yet");
        // Out of order, with a repeat and a gap: the last trial is the highest seq, not the
        // last to arrive, and a repeat is not counted twice.
        let batches: [(&str, Vec<NewRecord>); 5] = [
            ("S", vec![rec(0, "a"), trial(1, 0, 1), trial(4, 1, 7)]),
            ("S", vec![trial(2, 0, 2), trial(3, 0, 3)]),
            ("S", vec![trial(1, 0, 1), trial(2, 0, 2)]),
            ("T", vec![rec(0, "b")]),
            ("S", vec![summary(5, 1), rec(6, "c")]),
        ];
        for (i, (id, batch)) in batches.iter().enumerate() {
            add_records(&mut conn, id, &tok(id), batch, i as i64).unwrap();
            for [kept, recounted] in kept_and_recounted(&conn) {
                assert_eq!(kept, recounted, "after batch {i}");
            }
        }
        let after = kept_and_recounted(&conn);
        assert_eq!(after[0][0], (7, Some(1), Some(7)));
        assert_eq!(after[1][0], (1, None, None), "no trial");
        // A refused batch (a conflict) stores nothing and counts nothing.
        add_records(
            &mut conn,
            "S",
            &tok("S"),
            &[trial(7, 2, 1), rec(0, "other")],
            9,
        )
        .unwrap_err();
        assert_eq!(kept_and_recounted(&conn), after);
        // The missions' durations, kept as the summaries arrive; gone with a withdrawal.
        let timed = NewRecord {
            data: r#"{"elapsed_s":612.5,"mission":2,"sites":40}"#.into(),
            ..summary(7, 2)
        };
        add_records(&mut conn, "S", &tok("S"), &[timed], 10).unwrap();
        let times = |conn: &Connection| -> Vec<(String, i64, Option<f64>, Option<f64>)> {
            conn.prepare("SELECT * FROM mission_times ORDER BY session_id, seq")
                .unwrap()
                .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
                .unwrap()
                .collect::<rusqlite::Result<_>>()
                .unwrap()
        };
        assert_eq!(
            times(&conn),
            [
                ("S".into(), 5, None, None),
                ("S".into(), 7, Some(612.5), Some(40.0))
            ]
        );
        withdraw(&mut conn, Withdrawing::Session("S"), 11).unwrap();
        assert_eq!(times(&conn), []);
    }

    #[test]
    fn migration_5_counts_the_records_stored_before_it() {
        let mut conn = Connection::open_in_memory().unwrap();
        for sql in &MIGRATIONS[..4] {
            conn.execute_batch(sql).unwrap();
        }
        conn.execute_batch("PRAGMA user_version = 4").unwrap();
        conn.execute_batch(
            "INSERT INTO sessions (id, study_id, platform, participant_id, participant,
                                   order_row, created_ms, last_seen_ms)
             VALUES ('a', 's', 'lab', 'p', '{}', 0, 0, 0), ('b', 's', 'lab', 'q', '{}', 1, 0, 0);
             INSERT INTO records (session_id, seq, kind, data, received_ms) VALUES
                ('a', 0, 'event', '{\"name\":\"x\"}', 0),
                ('a', 1, 'trial', '{\"mission\":0,\"site\":1}', 0),
                ('a', 3, 'trial', '{\"mission\":2,\"site\":40}', 0),
                ('a', 2, 'trial', '{\"mission\":1,\"site\":9}', 0),
                ('a', 4, 'mission_summary', '{\"elapsed_s\":300,\"sites\":40}', 0),
                ('b', 0, 'event', '{\"name\":\"y\"}', 0);",
        )
        .unwrap();
        migrate(&mut conn).unwrap();
        let got = kept_and_recounted(&conn);
        let timed: (i64, f64) = conn
            .query_row("SELECT seq, elapsed_s FROM mission_times", [], |r| {
                Ok((r.get(0)?, r.get(1)?))
            })
            .unwrap();
        assert_eq!(timed, (4, 300.0), "the summary stored before");
        assert_eq!(got[0][0], (5, Some(2), Some(40)));
        assert_eq!(got[1][0], (1, None, None));
        for [kept, recounted] in got {
            assert_eq!(kept, recounted);
        }
    }

    /// sha256("tok-A"), computed independently (`printf %s tok-A | sha256sum`).
    const SHA_TOK_A: &str =
        "sha256:717876b49cd1155c2f9dc247c7438b0ba82066a6ea71ae5a069f506bb52c7f8e";

    /// The token column of session `id`.
    fn stored_token(conn: &Connection, id: &str) -> Option<String> {
        conn.query_row("SELECT token FROM sessions WHERE id = ?1", [id], |r| {
            r.get(0)
        })
        .unwrap()
    }

    #[test]
    fn the_database_keeps_a_tokens_digest_never_the_token() {
        let mut conn = conn();
        let a = open(&mut conn, new_session("s", "p", false), "A", 0);
        assert_eq!(
            a.session_token.as_deref(),
            Some("tok-A"),
            "the browser gets the token"
        );
        let kept = stored_token(&conn, "A").unwrap();
        assert_eq!(kept, SHA_TOK_A);
        // The token writes; the digest itself, as a leaked copy would give it, does not.
        add_records(&mut conn, "A", "tok-A", &[rec(0, "a")], 1).unwrap();
        let e = add_records(&mut conn, "A", &kept, &[rec(1, "b")], 2).unwrap_err();
        assert_eq!(e.status, StatusCode::FORBIDDEN);
    }

    #[test]
    fn migration_6_digests_the_tokens_stored_before_it() {
        let mut conn = Connection::open_in_memory().unwrap();
        for sql in &MIGRATIONS[..5] {
            conn.execute_batch(sql).unwrap();
        }
        conn.execute_batch(
            "PRAGMA user_version = 5;
             INSERT INTO sessions (id, study_id, platform, participant_id, participant, order_row,
                                   created_ms, last_seen_ms, participant_key, token)
             VALUES ('A', 's', 'lab', 'p', '{}', 0, 0, 0, 'p', 'tok-A'),
                    ('old', 's', 'lab', 'q', '{}', 1, 0, 0, 'q', NULL);",
        )
        .unwrap();
        migrate(&mut conn).unwrap();
        assert_eq!(stored_token(&conn, "A").as_deref(), Some(SHA_TOK_A));
        assert_eq!(
            stored_token(&conn, "old"),
            None,
            "made before tokens: still nobody's"
        );
        // The browser that kept the token still writes.
        assert_eq!(
            add_records(&mut conn, "A", "tok-A", &[rec(0, "a")], 1).unwrap(),
            0
        );
    }

    /// Migration 8 names every stored session's platform as the repeat check compares it now
    /// and narrows the fullwidth forms in its key: a participant who completed as `Prolific`
    /// with a fullwidth id is found as `prolific` with the ASCII one.
    #[test]
    fn migration_8_normalizes_the_platforms_stored_before_it() {
        let mut conn = Connection::open_in_memory().unwrap();
        for sql in &MIGRATIONS[..7] {
            conn.execute_batch(sql).unwrap();
        }
        conn.execute_batch(
            "PRAGMA user_version = 7;
             INSERT INTO sessions (id, study_id, platform, participant_id, participant, order_row,
                                   created_ms, last_seen_ms, completed_ms, participant_key)
             VALUES ('A', 's', 'Prolific', '\u{FF15}F8', '{}', 0, 0, 0, 5, '\u{FF15}F8');",
        )
        .unwrap();
        migrate(&mut conn).unwrap();
        let (platform, key): (String, String) = conn
            .query_row(
                "SELECT platform, participant_key FROM sessions WHERE id = 'A'",
                [],
                |r| Ok((r.get(0)?, r.get(1)?)),
            )
            .unwrap();
        assert_eq!((platform.as_str(), key.as_str()), ("prolific", "5f8"));
        assert!(
            has_completed(
                &conn,
                "s",
                &platform_name("PROLIFIC"),
                &participant_key("PROLIFIC", "5F8")
            )
            .unwrap()
        );
    }

    #[test]
    fn participant_ids_are_compared_normalized() {
        for same in [
            "5f8e1",
            "5F8E1",
            " 5f8e1",
            "5f8e1\t",
            "5f\u{200B}8e1",
            "\u{FEFF}5F8E1\u{2060}",
        ] {
            assert_eq!(participant_key("prolific", same), "5f8e1", "{same:?}");
            assert_eq!(participant_key("mturk", same), "5f8e1", "{same:?}");
        }
        // A lab's ids keep their case (and inner spaces); invisible characters still go.
        assert_eq!(participant_key("lab", " P 01\u{200D} "), "P 01");
        let mut conn = conn();
        let first = open(&mut conn, new_session("s", "5F8E1", false), "A", 0);
        assert_eq!(first.attempt, 0);
        let again = open(&mut conn, new_session("s", " 5f\u{200B}8e1", false), "B", 1);
        assert_eq!(
            again.attempt, 1,
            "the same participant: a new attempt, not a new one"
        );
        assert_eq!(again.order_row, first.order_row);
        let s = load_all(&conn).unwrap();
        assert_eq!(
            s[1].participant_id, " 5f\u{200B}8e1",
            "the id as sent is kept"
        );
        assert_eq!(s[1].attempt_of.as_deref(), Some("A"));
    }

    #[test]
    fn the_same_batch_twice_is_stored_once_and_acknowledged_again() {
        let mut conn = conn();
        open(&mut conn, new_session("s", "p", false), "S", 0);
        let batch = [rec(0, "a"), rec(1, "b")];
        assert_eq!(
            add_records(&mut conn, "S", &tok("S"), &batch, 10).unwrap(),
            1
        );
        assert_eq!(
            add_records(&mut conn, "S", &tok("S"), &batch, 20).unwrap(),
            1
        );
        let rows = stored(&conn, "S");
        assert_eq!(rows.len(), 2);
        assert!(
            rows.iter().all(|r| r.2 == 10),
            "a repeat keeps the first arrival time: {rows:?}"
        );
    }

    #[test]
    fn a_seq_stored_with_other_content_refuses_the_whole_batch() {
        let mut conn = conn();
        open(&mut conn, new_session("s", "p", false), "S", 0);
        add_records(&mut conn, "S", &tok("S"), &[rec(0, "a")], 1).unwrap();
        let e = add_records(
            &mut conn,
            "S",
            &tok("S"),
            &[rec(1, "new"), rec(0, "changed")],
            2,
        )
        .unwrap_err();
        assert_eq!(e.status, StatusCode::CONFLICT);
        assert_eq!(e.field.as_deref(), Some("records[1].seq"));
        assert_eq!(e.error, "seq 0 is already stored with different content");
        // All or nothing: seq 1 of the refused batch was not kept, seq 0 is unchanged.
        assert_eq!(
            stored(&conn, "S"),
            vec![(0, r#"{"name":"a"}"#.to_string(), 1)]
        );
    }

    #[test]
    fn acked_through_stops_at_the_first_gap_and_next_seq_is_past_the_highest() {
        let mut conn = conn();
        open(&mut conn, new_session("s", "p", false), "S", 0);
        assert_eq!(
            add_records(&mut conn, "S", &tok("S"), &[rec(1, "b")], 1).unwrap(),
            -1
        );
        assert_eq!(
            add_records(&mut conn, "S", &tok("S"), &[rec(0, "a"), rec(5, "f")], 2).unwrap(),
            1
        );
        let mut req = new_session("s", "p", false);
        req.resume = Some(("S".into(), tok("S")));
        let resumed = open(&mut conn, req, "T", 3);
        assert!(resumed.resumed);
        assert_eq!(resumed.session_id, "S", "the new id is not used on resume");
        assert_eq!(resumed.session_token, None, "the token is given once");
        assert_eq!(resumed.acked_through, 1);
        assert_eq!(resumed.next_seq, 6);
        // Filling the gap moves the ack over everything stored after it.
        assert_eq!(
            add_records(
                &mut conn,
                "S",
                &tok("S"),
                &[rec(2, "c"), rec(3, "d"), rec(4, "e")],
                4
            )
            .unwrap(),
            5
        );
    }

    #[test]
    fn only_the_token_writes_and_without_it_a_participant_gets_a_new_attempt() {
        let mut conn = conn();
        let a = open(&mut conn, new_session("s", "p", false), "A", 0);
        assert_eq!(a.session_token.as_deref(), Some("tok-A"));
        add_records(&mut conn, "A", &tok("A"), &[rec(0, "mine")], 1).unwrap();
        for wrong in ["", "tok-B", "tok-a", "tok-AA"] {
            let e = add_records(&mut conn, "A", wrong, &[rec(1, "theirs")], 2).unwrap_err();
            assert_eq!(e.status, StatusCode::FORBIDDEN, "{wrong:?}");
            let e = complete(&mut conn, "A", wrong, &no_rule(), false, 2, None).unwrap_err();
            assert_eq!(e.status, StatusCode::FORBIDDEN, "{wrong:?}");
        }
        // A wrong token to resume with is no token: a new attempt, in the same row.
        let mut req = new_session("s", "p", false);
        req.resume = Some(("A".into(), "guess".into()));
        let b = open(&mut conn, req, "B", 3);
        assert_eq!(
            (b.session_id.as_str(), b.attempt, b.resumed),
            ("B", 1, false)
        );
        assert_eq!(b.order_row, a.order_row);
        assert_eq!(b.next_seq, 0, "its own seqs: nothing collides with A's");
        add_records(&mut conn, "B", &tok("B"), &[rec(0, "other device")], 4).unwrap();
        assert_eq!(
            stored(&conn, "A"),
            vec![(0, r#"{"name":"mine"}"#.into(), 1)]
        );
        // One participation: the two attempts count once for the balance.
        let c = open(&mut conn, new_session("s", "q", false), "C", 5);
        assert_eq!(c.order_row, 1);
        let d = open(&mut conn, new_session("s", "r", false), "D", 5);
        assert_eq!(d.order_row, 2);
        let e = open(&mut conn, new_session("s", "t", false), "E", 5);
        assert_eq!(e.order_row, 0);
    }

    #[test]
    fn records_for_an_unknown_session_are_refused() {
        let mut conn = conn();
        let e = add_records(&mut conn, "nope", "t", &[rec(0, "a")], 1).unwrap_err();
        assert_eq!(e.status, StatusCode::NOT_FOUND);
        assert_eq!(e.error, "session not found");
        let e = complete(&mut conn, "nope", "t", &no_rule(), false, 1, None).unwrap_err();
        assert_eq!(e.status, StatusCode::NOT_FOUND);
    }

    #[test]
    fn completion_needs_the_rule_met_and_keeps_its_first_time() {
        let mut conn = conn();
        open(&mut conn, new_session("st", "p", false), "S", 0);
        let rule = CompletionRule {
            mission_summaries: 2,
            questionnaires: vec![Instrument::Demographics],
            per_mission_questionnaires: vec![],
            ..Default::default()
        };
        let e = complete(&mut conn, "S", &tok("S"), &rule, false, 1, None).unwrap_err();
        assert_eq!(e.status, StatusCode::CONFLICT);
        assert_eq!(
            e.error,
            "the session is not complete: its stored records lack mission_summary of mission \
             0, mission_summary of mission 1, questionnaire demographics"
        );
        let demographics = NewRecord {
            seq: 2,
            kind: "questionnaire",
            data: r#"{"instrument":"demographics","items":[]}"#.into(),
            extra: None,
            simulated: false,
        };
        add_records(
            &mut conn,
            "S",
            &tok("S"),
            &[summary(0, 0), summary(1, 1), demographics],
            5,
        )
        .unwrap();
        let done = complete(&mut conn, "S", &tok("S"), &rule, false, 10, None).unwrap();
        assert_eq!(
            (done.study_id.as_str(), done.acked_through, done.pilot),
            ("st", 2, false)
        );
        // Records that arrive after /complete (a queue draining late) are still stored.
        add_records(&mut conn, "S", &tok("S"), &[rec(3, "c")], 15).unwrap();
        assert_eq!(
            complete(&mut conn, "S", &tok("S"), &rule, false, 20, None)
                .unwrap()
                .acked_through,
            3
        );
        let s = load_all(&conn).unwrap().remove(0);
        assert_eq!(
            s.completed_ms,
            Some(10),
            "the first completion time is kept"
        );
        assert_eq!(s.last_seen_ms, 20);
        // Completed: whoever comes back with this id gets no session (and no code).
        let again = create_session(
            &mut conn,
            new_session("st", "P ", false),
            "T".into(),
            "t".into(),
            30,
            HOUR,
        )
        .unwrap();
        assert!(matches!(again, Opened::Completed), "{again:?}");
    }

    #[test]
    fn a_second_attempt_cannot_complete_after_the_first_did() {
        let mut conn = conn();
        open(&mut conn, new_session("s", "p", false), "A", 0);
        open(&mut conn, new_session("s", "p", false), "B", 1);
        complete(&mut conn, "A", &tok("A"), &no_rule(), false, 2, None).unwrap();
        let e = complete(&mut conn, "B", &tok("B"), &no_rule(), false, 3, None).unwrap_err();
        assert_eq!(e.status, StatusCode::CONFLICT);
        assert_eq!(e.field.as_deref(), Some("participant"));
    }

    #[test]
    fn the_latin_square_rows_fill_evenly() {
        let mut conn = conn();
        let mut rows = Vec::new();
        for i in 0..9 {
            let s = open(
                &mut conn,
                new_session("s", &format!("p{i}"), false),
                &format!("S{i}"),
                i,
            );
            assert!(!s.resumed);
            assert_eq!(s.condition_order, condition_order(s.order_row));
            rows.push(s.order_row);
        }
        assert_eq!(rows, vec![0, 1, 2, 0, 1, 2, 0, 1, 2]);
        // Another study counts on its own.
        let other = open(&mut conn, new_session("t", "p0", false), "T", 9);
        assert_eq!(other.order_row, 0);
        assert_eq!(
            other.attempt, 0,
            "the same participant id in another study is new"
        );
        // Each row's three orders are a rotation of the strategies.
        for r in 0..3 {
            let mut order = condition_order(r);
            order.sort();
            assert_eq!(order, vec!["adaptive", "non-adaptive", "non-learner"]);
        }
    }

    #[test]
    fn an_abandoned_session_frees_its_row_and_a_completed_one_does_not() {
        let mut conn = conn();
        let s = |conn: &mut Connection, p: &str, now: i64| {
            open(conn, new_session("s", p, false), &format!("S-{p}"), now).order_row
        };
        assert_eq!(s(&mut conn, "a", 0), 0);
        assert_eq!(s(&mut conn, "b", 0), 1);
        assert_eq!(s(&mut conn, "c", 0), 2);
        complete(&mut conn, "S-b", &tok("S-b"), &no_rule(), false, 0, None).unwrap();
        add_records(&mut conn, "S-c", &tok("S-c"), &[rec(0, "ping")], HOUR).unwrap();
        // At HOUR + 1: a (last seen at 0) is abandoned, b is completed, c was seen at HOUR.
        assert_eq!(s(&mut conn, "d", HOUR + 1), 0);
        let status = status(&conn, HOUR + 1, HOUR).unwrap();
        let (study, rows) = &status[0];
        assert_eq!(study, "s");
        let counts: Vec<_> = rows
            .iter()
            .map(|r| (r.completed, r.active, r.abandoned))
            .collect();
        assert_eq!(counts, vec![(0, 1, 1), (1, 0, 0), (0, 1, 0)]);
    }

    #[test]
    fn completed_without_the_rule_or_simulated_sessions_do_not_count() {
        let mut conn = conn();
        // a asked to complete without its summaries: refused, so it is only an unfinished
        // session, and stops counting once abandoned.
        let a = open(&mut conn, new_session("s", "a", false), "A", 0);
        assert_eq!(a.order_row, 0);
        assert!(
            complete(
                &mut conn,
                "A",
                &tok("A"),
                &CompletionRule::default(),
                false,
                0,
                None,
            )
            .is_err()
        );
        // A simulated session (said at creation, or by its session_meta) never counts.
        let mut sim = new_session("s", "sim", false);
        sim.pilot = true;
        let b = open(&mut conn, sim, "B", 0);
        assert!(b.pilot);
        assert_eq!(b.order_row, 1);
        let c = open(&mut conn, new_session("s", "c", false), "C", 0);
        assert_eq!(c.order_row, 1, "B does not hold row 1");
        let meta = NewRecord {
            seq: 0,
            kind: "session_meta",
            data: "{}".into(),
            extra: None,
            simulated: true,
        };
        add_records(&mut conn, "C", &tok("C"), &[meta], 1).unwrap();
        let done = complete(&mut conn, "C", &tok("C"), &no_rule(), false, 2, None).unwrap();
        assert!(done.pilot, "its session_meta said simulated");
        let d = open(&mut conn, new_session("s", "d", false), "D", HOUR + 1);
        assert_eq!(
            d.order_row, 0,
            "A is abandoned and C is a pilot: all rows empty"
        );
        let rows = &status(&conn, HOUR + 1, HOUR).unwrap()[0].1;
        let pilots: Vec<_> = rows.iter().map(|r| (r.pilot, r.completed)).collect();
        assert_eq!(pilots, vec![(0, 0), (2, 0), (0, 0)]);
    }

    #[test]
    fn repeats_start_a_new_participation_only_when_allowed() {
        let mut conn = conn();
        let first = open(&mut conn, new_session("s", "p", true), "A", 0);
        complete(&mut conn, "A", &tok("A"), &no_rule(), true, 0, None).unwrap();
        let second = open(&mut conn, new_session("s", "p", true), "B", 1);
        assert!(!second.resumed);
        assert_eq!((second.session_id.as_str(), second.attempt), ("B", 0));
        assert_ne!(first.order_row, second.order_row);
        complete(&mut conn, "B", &tok("B"), &no_rule(), true, 2, None).unwrap();
        let third = create_session(
            &mut conn,
            new_session("s", "p", false),
            "C".into(),
            "t".into(),
            2,
            HOUR,
        )
        .unwrap();
        assert!(matches!(third, Opened::Completed));
    }
}
