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

pub use crate::study::LATIN_SQUARE;

/// Migrations, in order; `PRAGMA user_version` is how many have run.
const MIGRATIONS: &[&str] = &[r#"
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
"#];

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
        tx.execute_batch(&format!("PRAGMA user_version = {}", i + 1))?;
        tx.commit()?;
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

/// A validated session creation request.
pub struct NewSession {
    pub study_id: String,
    pub platform: String,
    pub participant_id: String,
    pub participant_json: String,
    pub config_hash: Option<String>,
    pub client_json: Option<String>,
    pub allow_repeats: bool,
}

/// What `POST /sessions` answers.
#[derive(Serialize, Debug)]
pub struct SessionAssigned {
    pub session_id: String,
    pub condition_order: Vec<&'static str>,
    pub order_row: usize,
    pub resumed: bool,
    pub completed: bool,
    pub acked_through: i64,
    /// The highest stored seq + 1 (0 when none): where a client without local state (another
    /// browser, cleared storage) must continue numbering so nothing collides.
    pub next_seq: i64,
}

pub fn condition_order(row: usize) -> Vec<&'static str> {
    LATIN_SQUARE[row % 3].iter().map(|s| s.name()).collect()
}

/// Resumes the participant's session, or assigns the least-used Latin square row.
pub fn create_session(
    conn: &mut Connection,
    req: NewSession,
    id: String,
    now_ms: i64,
    abandon_after_ms: i64,
) -> Result<SessionAssigned, ApiError> {
    let tx = conn.transaction()?;
    if !req.allow_repeats {
        let existing = tx
            .query_row(
                "SELECT id, order_row, completed_ms IS NOT NULL, acked_through FROM sessions
                 WHERE study_id = ?1 AND platform = ?2 AND participant_id = ?3
                 ORDER BY created_ms DESC LIMIT 1",
                params![req.study_id, req.platform, req.participant_id],
                |r| {
                    Ok((
                        r.get::<_, String>(0)?,
                        r.get::<_, i64>(1)?,
                        r.get::<_, bool>(2)?,
                        r.get::<_, i64>(3)?,
                    ))
                },
            )
            .optional()?;
        if let Some((id, row, completed, acked)) = existing {
            tx.execute(
                "UPDATE sessions SET last_seen_ms = ?2 WHERE id = ?1",
                params![id, now_ms],
            )?;
            let next_seq: i64 = tx.query_row(
                "SELECT COALESCE(MAX(seq) + 1, 0) FROM records WHERE session_id = ?1",
                params![id],
                |r| r.get(0),
            )?;
            tx.commit()?;
            let row = row as usize;
            return Ok(SessionAssigned {
                session_id: id,
                condition_order: condition_order(row),
                order_row: row,
                resumed: true,
                completed,
                acked_through: acked,
                next_seq,
            });
        }
    }
    let mut counts = [0i64; 3];
    {
        let mut stmt = tx.prepare_cached(
            "SELECT order_row, COUNT(*) FROM sessions
             WHERE study_id = ?1 AND (completed_ms IS NOT NULL OR last_seen_ms >= ?2)
             GROUP BY order_row",
        )?;
        let rows = stmt.query_map(params![req.study_id, now_ms - abandon_after_ms], |r| {
            Ok((r.get::<_, i64>(0)?, r.get::<_, i64>(1)?))
        })?;
        for row in rows {
            let (row, n) = row?;
            if let Some(c) = counts.get_mut(row as usize) {
                *c = n;
            }
        }
    }
    // The fewest sessions; ties go to the lowest row.
    let row = (0..3).min_by_key(|&r| (counts[r], r)).unwrap_or(0);
    tx.execute(
        "INSERT INTO sessions (id, study_id, platform, participant_id, participant, config_hash,
                               client, order_row, created_ms, last_seen_ms)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?9)",
        params![
            id,
            req.study_id,
            req.platform,
            req.participant_id,
            req.participant_json,
            req.config_hash,
            req.client_json,
            row as i64,
            now_ms
        ],
    )?;
    tx.commit()?;
    Ok(SessionAssigned {
        session_id: id,
        condition_order: condition_order(row),
        order_row: row,
        resumed: false,
        completed: false,
        acked_through: -1,
        next_seq: 0,
    })
}

/// One validated record ready to store.
#[derive(Debug)]
pub struct NewRecord {
    pub seq: i64,
    pub kind: &'static str,
    pub data: String,
    pub extra: Option<String>,
}

/// Stores a batch in one transaction: all or nothing. A repeat of a stored `(session, seq)` with
/// the same kind and data is acknowledged again; with different content the batch is refused
/// (409). Returns `acked_through`: the highest `n` with every seq `0..=n` stored, -1 if seq 0
/// is not.
pub fn add_records(
    conn: &mut Connection,
    session_id: &str,
    records: &[NewRecord],
    now_ms: i64,
) -> Result<i64, ApiError> {
    let tx = conn.transaction()?;
    let acked: i64 = tx
        .query_row(
            "SELECT acked_through FROM sessions WHERE id = ?1",
            params![session_id],
            |r| r.get(0),
        )
        .optional()?
        .ok_or_else(|| ApiError::not_found("session"))?;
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
        "UPDATE sessions SET acked_through = ?2, last_seen_ms = ?3 WHERE id = ?1",
        params![session_id, acked, now_ms],
    )?;
    tx.commit()?;
    Ok(acked)
}

/// Marks a session complete (once; later calls keep the first time). Returns its study id and
/// `acked_through`.
pub fn complete(
    conn: &mut Connection,
    session_id: &str,
    now_ms: i64,
) -> Result<(String, i64), ApiError> {
    let tx = conn.transaction()?;
    let found: Option<(String, i64)> = tx
        .query_row(
            "SELECT study_id, acked_through FROM sessions WHERE id = ?1",
            params![session_id],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .optional()?;
    let found = found.ok_or_else(|| ApiError::not_found("session"))?;
    tx.execute(
        "UPDATE sessions SET completed_ms = COALESCE(completed_ms, ?2), last_seen_ms = ?2 WHERE id = ?1",
        params![session_id, now_ms],
    )?;
    tx.commit()?;
    Ok(found)
}

/// A session as the export reads it.
pub struct SessionRow {
    pub id: String,
    pub study_id: String,
    pub platform: String,
    pub participant_id: String,
    pub participant: String,
    pub config_hash: Option<String>,
    pub client: Option<String>,
    pub order_row: usize,
    pub created_ms: i64,
    pub last_seen_ms: i64,
    pub completed_ms: Option<i64>,
    pub acked_through: i64,
    pub records: Vec<RecordRow>,
}

/// A stored record.
pub struct RecordRow {
    pub seq: i64,
    pub kind: String,
    pub data: String,
    pub extra: Option<String>,
    pub received_ms: i64,
}

/// Every session with its records, in creation order and seq order (the tests' view).
#[cfg(test)]
pub fn load_all(conn: &Connection) -> Result<Vec<SessionRow>, ApiError> {
    let mut sessions = Vec::new();
    for_each_session(conn, |s| {
        sessions.push(s);
        Ok(())
    })?;
    Ok(sessions)
}

/// Hands `f` every session with its records, one at a time, in creation order and seq order,
/// all from one snapshot: memory holds one session, whatever the database's size (the
/// streamed export).
pub fn for_each_session(
    conn: &Connection,
    mut f: impl FnMut(SessionRow) -> Result<(), ApiError>,
) -> Result<(), ApiError> {
    let tx = conn.unchecked_transaction()?; // one snapshot for every query
    let mut stmt = tx.prepare(
        "SELECT id, study_id, platform, participant_id, participant, config_hash, client,
                order_row, created_ms, last_seen_ms, completed_ms, acked_through
         FROM sessions ORDER BY created_ms, id",
    )?;
    let mut records = tx.prepare(
        "SELECT seq, kind, data, extra, received_ms FROM records
         WHERE session_id = ?1 ORDER BY seq",
    )?;
    let mut rows = stmt.query([])?;
    while let Some(r) = rows.next()? {
        let mut s = SessionRow {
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
            records: Vec::new(),
        };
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
        f(s)?;
    }
    Ok(())
}

/// Counts of one Latin square row in one study.
#[derive(Serialize, Default, Clone)]
pub struct RowCounts {
    pub order_row: usize,
    pub condition_order: Vec<&'static str>,
    pub completed: i64,
    pub active: i64,
    pub abandoned: i64,
}

/// Per study, per row: completed, active (seen within `abandon_after_ms`), abandoned.
pub fn status(
    conn: &Connection,
    now_ms: i64,
    abandon_after_ms: i64,
) -> Result<Vec<(String, Vec<RowCounts>)>, ApiError> {
    let mut stmt = conn.prepare(
        "SELECT study_id, order_row,
                SUM(completed_ms IS NOT NULL),
                SUM(completed_ms IS NULL AND last_seen_ms >= ?1),
                SUM(completed_ms IS NULL AND last_seen_ms < ?1)
         FROM sessions GROUP BY study_id, order_row ORDER BY study_id, order_row",
    )?;
    let rows = stmt.query_map(params![now_ms - abandon_after_ms], |r| {
        Ok((
            r.get::<_, String>(0)?,
            r.get::<_, i64>(1)? as usize,
            r.get::<_, i64>(2)?,
            r.get::<_, i64>(3)?,
            r.get::<_, i64>(4)?,
        ))
    })?;
    let mut out: Vec<(String, Vec<RowCounts>)> = Vec::new();
    for row in rows {
        let (study, order_row, completed, active, abandoned) = row?;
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
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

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
            participant_json: format!(r#"{{"id":"{participant}","platform":"prolific"}}"#),
            config_hash: None,
            client_json: None,
            allow_repeats,
        }
    }

    fn rec(seq: i64, data: &str) -> NewRecord {
        NewRecord {
            seq,
            kind: "event",
            data: format!(r#"{{"name":"{data}"}}"#),
            extra: None,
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
    fn the_same_batch_twice_is_stored_once_and_acknowledged_again() {
        let mut conn = conn();
        let s =
            create_session(&mut conn, new_session("s", "p", false), "S".into(), 0, HOUR).unwrap();
        let batch = [rec(0, "a"), rec(1, "b")];
        assert_eq!(
            add_records(&mut conn, &s.session_id, &batch, 10).unwrap(),
            1
        );
        assert_eq!(
            add_records(&mut conn, &s.session_id, &batch, 20).unwrap(),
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
        create_session(&mut conn, new_session("s", "p", false), "S".into(), 0, HOUR).unwrap();
        add_records(&mut conn, "S", &[rec(0, "a")], 1).unwrap();
        let e = add_records(&mut conn, "S", &[rec(1, "new"), rec(0, "changed")], 2).unwrap_err();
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
        create_session(&mut conn, new_session("s", "p", false), "S".into(), 0, HOUR).unwrap();
        assert_eq!(add_records(&mut conn, "S", &[rec(1, "b")], 1).unwrap(), -1);
        assert_eq!(
            add_records(&mut conn, "S", &[rec(0, "a"), rec(5, "f")], 2).unwrap(),
            1
        );
        let resumed =
            create_session(&mut conn, new_session("s", "p", false), "T".into(), 3, HOUR).unwrap();
        assert!(resumed.resumed);
        assert_eq!(resumed.session_id, "S", "the new id is not used on resume");
        assert_eq!(resumed.acked_through, 1);
        assert_eq!(resumed.next_seq, 6);
        // Filling the gap moves the ack over everything stored after it.
        assert_eq!(
            add_records(&mut conn, "S", &[rec(2, "c"), rec(3, "d"), rec(4, "e")], 4).unwrap(),
            5
        );
    }

    #[test]
    fn records_for_an_unknown_session_are_refused() {
        let mut conn = conn();
        let e = add_records(&mut conn, "nope", &[rec(0, "a")], 1).unwrap_err();
        assert_eq!(e.status, StatusCode::NOT_FOUND);
        assert_eq!(e.error, "session not found");
        let e = complete(&mut conn, "nope", 1).unwrap_err();
        assert_eq!(e.status, StatusCode::NOT_FOUND);
    }

    #[test]
    fn completion_reports_the_stored_records_and_keeps_its_first_time() {
        let mut conn = conn();
        create_session(
            &mut conn,
            new_session("st", "p", false),
            "S".into(),
            0,
            HOUR,
        )
        .unwrap();
        add_records(&mut conn, "S", &[rec(0, "a"), rec(1, "b")], 5).unwrap();
        assert_eq!(complete(&mut conn, "S", 10).unwrap(), ("st".to_string(), 1));
        // Records that arrive after /complete (a queue draining late) are still stored.
        add_records(&mut conn, "S", &[rec(2, "c")], 15).unwrap();
        assert_eq!(complete(&mut conn, "S", 20).unwrap(), ("st".to_string(), 2));
        let s = load_all(&conn).unwrap().remove(0);
        assert_eq!(
            s.completed_ms,
            Some(10),
            "the first completion time is kept"
        );
        assert_eq!(s.last_seen_ms, 20);
        let again = create_session(
            &mut conn,
            new_session("st", "p", false),
            "T".into(),
            30,
            HOUR,
        )
        .unwrap();
        assert!(again.resumed && again.completed);
    }

    #[test]
    fn the_latin_square_rows_fill_evenly() {
        let mut conn = conn();
        let mut rows = Vec::new();
        for i in 0..9 {
            let s = create_session(
                &mut conn,
                new_session("s", &format!("p{i}"), false),
                format!("S{i}"),
                i,
                HOUR,
            )
            .unwrap();
            assert!(!s.resumed);
            assert_eq!(s.condition_order, condition_order(s.order_row));
            rows.push(s.order_row);
        }
        assert_eq!(rows, vec![0, 1, 2, 0, 1, 2, 0, 1, 2]);
        // Another study counts on its own.
        let other = create_session(
            &mut conn,
            new_session("t", "p0", false),
            "T".into(),
            9,
            HOUR,
        )
        .unwrap();
        assert_eq!(other.order_row, 0);
        assert!(
            !other.resumed,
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
            create_session(
                conn,
                new_session("s", p, false),
                format!("S-{p}"),
                now,
                HOUR,
            )
            .unwrap()
            .order_row
        };
        assert_eq!(s(&mut conn, "a", 0), 0);
        assert_eq!(s(&mut conn, "b", 0), 1);
        assert_eq!(s(&mut conn, "c", 0), 2);
        complete(&mut conn, "S-b", 0).unwrap();
        add_records(&mut conn, "S-c", &[rec(0, "ping")], HOUR).unwrap();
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
    fn repeats_start_a_new_session_only_when_allowed() {
        let mut conn = conn();
        let first =
            create_session(&mut conn, new_session("s", "p", true), "A".into(), 0, HOUR).unwrap();
        let second =
            create_session(&mut conn, new_session("s", "p", true), "B".into(), 1, HOUR).unwrap();
        assert!(!second.resumed);
        assert_eq!(second.session_id, "B");
        assert_ne!(first.order_row, second.order_row);
        let third =
            create_session(&mut conn, new_session("s", "p", false), "C".into(), 2, HOUR).unwrap();
        assert!(third.resumed);
        assert_eq!(third.session_id, "B", "the latest session is resumed");
    }
}
